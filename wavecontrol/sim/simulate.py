"""Time responses of delayed block diagrams (`simulate`)."""

from __future__ import annotations

import inspect
from typing import Any, Callable
from numpy.typing import ArrayLike

import numpy as np
import control as ct

from ..core.arrays import positive_float, positive_int, real_array
from ..core.delaysys import DelaySystem, _as_iosystem
from .evaluator import check_sizes, core_evaluator
from .history import ChannelHistory
from .discrete import history_reads, step_discrete
from .integrator import integrate, propagate_breakpoints
from .jumps import input_breakpoints as _input_breakpoints, input_kinks
from .timed import SystemTiming, propagate_timed, warn_many_events
from .method import METHOD_NAMES
from .problem import (_checked, _fit_pieces, _process_history,
                      _process_inputs, _process_timepts, resolve_aliases)
from .rest import rest_history

__all__ = ["simulate"]


def _detect_neutral(sys, out, t0, x0, nu):
    """Whether the channel entries z depend directly on the delayed w."""
    nd, ny = sys.nchannels, sys.noutputs
    core = sys.core
    if nd == 0:
        return False
    if isinstance(core, ct.StateSpace):
        return bool(np.any(np.asarray(core.D)[ny:, nu:] != 0))
    # probe: z at zero and at random w, at x0 and at two random states
    rng = np.random.default_rng(12345)
    u0 = np.zeros(nu)
    for x in (x0, x0 + rng.standard_normal(x0.size),
              rng.standard_normal(x0.size) * (1 + np.abs(x0))):
        z0 = out(t0, x, u0, np.zeros(nd))[ny:]
        z1 = out(t0, x, u0, rng.standard_normal(nd))[ny:]
        if np.any(np.abs(z1 - z0) > 1e-12 * (1 + np.abs(z0))):
            return True
    return False


def _initial_pieces(hist, z_pre, z_const, start, t0, span, tol):
    """The delay lines' content before t0 into `hist`: z_pre on [start,
    t0], the values the channels read (`start`: the earliest read time of
    any channel; the history is called nowhere else, so a history defined
    only where it is read works); a constant for a constant history, a
    piecewise quartic fit otherwise (reads a rounding error below `start`
    extrapolate its first piece).  With no read before t0 (a sampled link
    without delay): the value at t0, held over `span`."""
    nd = hist.nchannels
    if start >= t0 or z_const:
        z0 = np.asarray(z_pre(min(start, t0)), dtype=float)
        if not np.all(np.isfinite(z0)):
            raise ValueError(f"the channel history is not finite at t = "
                             f"{min(start, t0):.6g}: {z0}")
        cf = np.zeros((nd, 5))
        cf[:, 0] = z0
        hist.append(min(start, t0 - span), t0, cf)
        return
    edges, coefs = _fit_pieces(z_pre, start, t0, nd, tol=tol)
    for j, cf in enumerate(coefs):
        if not np.all(np.isfinite(cf)):
            raise ValueError(f"the channel history is not finite on "
                             f"[{edges[j]:.6g}, {edges[j + 1]:.6g}]")
        hist.append(edges[j], edges[j + 1], cf)


def _zero_delay_loop(sys, out, t0, x0, nu, zero):
    """A pair (j, k) of channels with no least delay (`zero`: sampled links
    with delay 0) where z_j depends directly on w_k (an algebraic loop
    closed through the links), or None.  Exact for linear cores; probed at
    three states with random w otherwise (as `_detect_neutral`)."""
    ny, nd = sys.noutputs, sys.nchannels
    core = sys.core
    if isinstance(core, ct.StateSpace):
        D = np.asarray(core.D)[ny:, nu:][np.ix_(zero, zero)]
        hit = np.argwhere(D != 0)
        return (int(zero[hit[0, 0]]), int(zero[hit[0, 1]])) if hit.size \
            else None
    rng = np.random.default_rng(54321)
    u0 = np.zeros(nu)
    for x in (x0, x0 + rng.standard_normal(x0.size)):
        z0 = out(t0, x, u0, np.zeros(nd))[ny:]
        for k in zero:
            w = np.zeros(nd)
            w[k] = rng.standard_normal() + 1.0
            dz = np.abs(out(t0, x, u0, w)[ny:] - z0)[zero]
            bad = np.flatnonzero(dz > 1e-12 * (1 + np.abs(z0[zero])))
            if bad.size:
                return int(zero[bad[0]]), int(k)
    return None


def _refuse_zero_delay_loop(sys, timing, out, t0, x0, nu):
    """A sampled link with zero delay in a neutral system is refused,
    naming the channels (of the algebraic loop through the link, if there
    is one) and the fix."""
    zero = timing.zero_delay()
    if not zero.size:
        return
    fix = ("Give the link a delay > 0 (wc.sampled(..., delay=...), e.g. a "
           "small fraction of the period), or remove the direct feedthrough "
           "around it")
    pair = _zero_delay_loop(sys, out, t0, x0, nu, zero)
    if pair is None:
        raise ValueError(
            f"{_channel_name(sys, int(zero[0]))} is a sampled link with zero "
            "delay in a neutral system (channel entries that depend directly "
            "on delayed values), whose steps are kept within the smallest "
            f"delay: here 0, so no step can be taken.  {fix}")
    j, k = pair
    via = "its own entry" if j == k else f"the entry of {_channel_name(sys, j)}"
    raise ValueError(
        f"{_channel_name(sys, k)} is a sampled link with zero delay, and "
        f"{via} depends directly on the value it delivers: an algebraic "
        "loop closed through the link, where every sample would have to be "
        f"its own solution (simulate does not solve it).  {fix}")


# --------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------
#: up to this many channels, neutral systems get `rest_history`'s default
_REST_MAX_CHANNELS = 200

def simulate(sys: Any, timepts: ArrayLike | None = None, inputs: Any = 0,
             initial_state: ArrayLike | None = None, history: Any = None,
             params: dict[str, Any] | None = None, *,
             channel_history: Any = None, rtol: float = 1e-6,
             atol: float = 1e-9, max_step: float = np.inf,
             fixed_step: float | None = None, first_step: float | None = None,
             error_norm: str = "max", breakpoints: str = "auto",
             input_breakpoints: ArrayLike | None = None,
             max_breakpoints: int = 500, max_steps: int = 1_000_000,
             max_abs: float = 1e12, method: str = "auto",
             jacobian: Callable[..., Any] | None = None,
             progress: bool = False,
             monitor: Callable[..., str | None] | None = None,
             return_x: bool = False,
             squeeze: bool | None = None,
             transpose: bool = False, **kwargs: Any) -> ct.TimeResponseData:
    """Time response of a delayed block diagram (or any python-control system).

    Parameters
    ----------
    sys : DelaySystem, python-control system or Network
        A plain python-control system (no delays) is simulated with the same
        integrator; its result agrees with `control.input_output_response`.
        Any object with a method ``__delay_system__(initial_state,
        history)`` returning ``(DelaySystem, initial_state, history)`` is
        taken too: a `Network` (the result is that of `Network.simulate`).
    timepts : array_like
        Increasing times at which the response is returned; the
        integration runs from ``timepts[0]`` (t0) to ``timepts[-1]``.
        Discrete time: spaced by the sampling time.
    inputs : scalar, array_like or callable, optional
        External inputs u: a scalar or one value per input (constant), an
        array of shape (ninputs, len(timepts)) interpolated linearly between
        time points as python-control does, a list with one scalar or array
        per input, or a callable ``u(t)`` returning ninputs values.
    initial_state : scalar or array_like, optional
        x(t0).  Default: ``history(t0)`` when a history is given, else 0.
    history : scalar, array_like or callable, optional
        The state for t <= t0: a constant for all states, one value per
        state, or a callable ``phi(t)`` (absolute time, t <= t0) returning
        the state.  Default: the state held at `initial_state` for t <= t0.
        A callable is called at t0 and where a channel reads before t0
        only: from the earliest read of any channel (t0 - tau_k for a
        constant delay; for a timing law its least read time over the run,
        e.g. exp(1 - 1/t0) for a read time exp(1 - 1/t)) to t0, so it
        needs no values before (DDETST B1's log t works).
    params : dict, optional
        Parameter values passed to the core (a copy of it is used).
    channel_history : scalar, array_like or callable, optional
        What the delay lines hold before t0: the channel entries z_k(t) for
        t < t0, as a constant, one value per channel or a callable ``psi(t)``
        returning `nchannels` values (called where a channel reads, as
        `history`).  Default: the core's channel outputs
        computed from the state history with zero external inputs (the
        system at rest, no excitation, before t0).  For channels without
        direct feedthrough from w to z (D22 = 0) this is the usual DDE
        initial function z = g(phi(t)).  For channels whose entry depends on
        the incoming value (wave reflections) with a held state history,
        it is `rest_history`'s line content consistent with the channel
        algebra (no jump of the waves at t0; at most 200 channels, beyond
        which, or with a callable history, each side emits from its state
        into an empty line).
    rtol, atol : float, optional
        Relative and absolute tolerances of the adaptive step control.
    error_norm : {'max', 'rms'}, optional
        How the scaled error estimates of the states and channel pieces are
        combined: 'max' (default) holds every state to the tolerance, also
        across the derivative jumps that each of many distinct delays puts
        in its own state; 'rms' (scipy's norm) averages them, which takes
        far fewer steps for networks with thousands of distinct delays at
        the price of a global error several times the tolerance.
    max_step : float, optional
        Largest step.  Steps may be longer than the delays: the delayed
        values inside a step then come from the step's own continuous
        extension, iterated to convergence (a step whose iteration does not
        converge is rejected and shortened).  Neutral systems (channel
        entries that depend on delayed values) keep steps within the
        smallest delay, as do blocks taking kink sub-steps (below) until
        their last kink.
    fixed_step : float, optional
        Fixed-step mode: steps of this length (shortened only to land on
        breakpoints and the final time), no error control.  Longer than
        the smallest delay only for retarded systems.
    first_step : float, optional
        Initial step of the adaptive mode (default: estimated).
    breakpoints : {'auto', 'none'}, optional
        'auto' lands steps on t0 + sums of delays (the propagated derivative
        jumps) up to order 5, as long as there are at most
        `max_breakpoints` in the horizon (whole levels only); for neutral
        systems (z depending directly on w) it also finds the jumps of the
        channel entries on the way and lands on every time they arrive
        through a delay, however many.  'none' relies on the step control
        alone (it still lands on `input_breakpoints`, not on their
        arrivals).
    input_breakpoints : array_like, optional
        Times where the inputs jump (a square wave's switches, a delayed
        step's start), in any order, each in [t0, t_end] (a time outside
        is refused).  Steps land on them exactly, taking the inputs' left
        limit at the end of the step landing there and their right limit
        after it (the outputs there are right limits), and, with
        breakpoints='auto', on their arrivals through the delays as for
        t0 (propagated up to order 5, within `max_breakpoints` together
        with t0's).  A jump at t0 needs none (the run starts from
        u(t0)) unless u(t0) is its left value (u = 1 for t > 0): t0
        given, the run starts from the right limit there.  Without them, the jumps of a callable input are found
        where a step is rejected twice with an error that hardly shrinks
        with the step, located by bisection to an ulp and landed on (with
        their arrivals) from then on; giving them is cheaper and sure, and
        needed with `fixed_step` (no error control, so nothing is found:
        a jump inside a fixed step is smeared over it).  An
        array input is interpolated linearly: it has no jumps, but kinks
        at its time points, which breakpoints='auto' lands steps on (with
        their arrivals) while there are at most `max_breakpoints`.
    max_steps : int, optional
        Stop (success False) after this many steps.
    max_abs : float, optional
        Stop (success False, clear message) when a state exceeds it.
    method : {'auto', 'dopri5', 'radau5'}, optional
        The integration method (in the spirit of python-control's
        ``solve_ivp_method``).  'dopri5': explicit Dormand-Prince 5(4), the
        fastest for non-stiff cores; it warns (`StiffnessWarning`) when its
        stiffness test fires.  'radau5': implicit Radau IIA of order 5,
        for stiff cores (fast actuators, contact models), with the core's
        Jacobian reused across steps.  'auto' (default): dopri5, going on
        with radau5 from the time the stiffness test fires (the result's
        message says when).
    jacobian : callable, optional
        ``jacobian(t, x, u, w)`` returning d f / d x of the core (nstates x
        nstates, an array or a scipy.sparse matrix) at inputs u and delayed
        values w, for radau5.  Default: the state matrix of a linear core,
        else forward differences (block by block when the system declares
        ``state_blocks``; sparse LU for large networks).
    progress : bool, optional
        Show a progress bar of the simulated time (in a terminal, a log or
        a notebook).
    monitor : callable, optional
        ``monitor(t, t_new, values)``, called after every accepted step
        [t, t_new] of a continuous-time run; ``values(tp)`` returns the
        states (nstates, m) and outputs (noutputs, m) at times tp in
        [t, t_new] from the step's dense output.  Returning a string ends
        the run there, with success and that string as its message (how
        `step_response` stops once the response has settled).
    return_x, squeeze, transpose : optional
        As in `control.input_output_response`.
    **kwargs
        python-control's aliases: ``T`` for `timepts`, ``U`` for `inputs`,
        ``X0`` for `initial_state`, ``return_states`` for `return_x` (and
        the legacy ``u`` and ``x0``, with python-control's
        PendingDeprecationWarning).  An argument given both by name and
        by alias is refused, as is any other keyword.

    Returns
    -------
    control.TimeResponseData
        time, outputs, states and inputs on `timepts` (up to the last time
        reached when the integration stopped early), ``success`` and
        ``message``; plots with ``.plot()``, exports with ``.to_pandas()``.

    Notes
    -----
    Outputs at a breakpoint are right limits, as python-control's and
    MATLAB's step responses are right-continuous: a step delayed by tau is
    1 from t0 + tau on, and an output that jumps there (a delayed input,
    a neutral system's waves) is returned with its value after the jump.

    The delay lines are held as dense piecewise quartics, read vectorised
    at every stage, so the error control sees the delayed values, and each
    piece is checked at an extra node.  Whether the channel entries z
    depend directly on w is found by probing the core at three states with
    random w (exact for linear cores); a core whose z depends on w only in
    some region of the state space could be misjudged.  A step longer than
    a delay reads the values inside it from its own continuous extension,
    iterated until the reads change by less than 5% of the tolerance (the
    change is added to the error estimate); steps up to twice the smallest
    delay are kept within it, where the iteration would cost more than it
    saves; when the iteration fails again at a length the step control
    grew back to, later steps stay below 3/4 of that length (a bound
    relaxed by 1% per accepted step).  With steps longer than a delay,
    'radau5' reads from its collocation polynomial, whose order is 3
    ('dopri5' keeps order 5).
    Stiff cores need the implicit 'radau5' (or 'auto').  Discrete-time
    systems are stepped exactly with integer sample delays.  A run whose
    step limits alone (max_step, fixed_step, a tiny delay in a neutral
    loop) make more than 200,000 steps warns first (`LongRunWarning`), as
    does one whose timing laws make more than 50,000 event times to land
    on (the packet arrivals of sampled channels, switch times), with the
    count and a time estimate; after 20,000 steps, a run whose pace so
    far projects more than 200,000 steps (or more than max_steps) to its
    end warns then, with the projection and where max_steps will stop it
    (steps held short by the error control or by the iteration on values
    inside a step, as over a very long horizon).

    The derivative jump at t0 reaches t0 + tau_k, t0 + tau_i + tau_j, ...:
    steps land on these breakpoints while they are few (``breakpoints``);
    with many distinct delays they fall inside steps, where a
    Runge-Kutta step has a local error O(h^2) that its estimate
    underrates.  Blocks of states that interact only through the delay
    lines (declared ``state_blocks``) take sub-steps at their first-level
    kinks t0 + tau_k instead (see `wavecontrol.sim.kinks`), and at the second
    level t0 + tau_j + tau_k too when the history jumps at t0 (the first
    level then being jumps); the higher levels, smoother, are left to the
    step control.

    The delay lines are read by a compiled loop (a C extension built at
    install, with a numpy fallback; threads for very many channels, see
    `wavecontrol.sim.kernels`).  A core built for a large network can declare
    facts on its `DelaySystem`:
    channels that carry one signal (``shared_entries``: one history row per
    signal), entries and outputs that are linear maps of the states
    (``entry_map``: the channel pieces come from the states' dense output;
    ``state_output_map``: the outputs at the requested times too), and
    blocks of states (``state_blocks``).  `Network`'s vectorised path
    declares them where they hold.

    Examples
    --------
    x'(t) = -x(t - 1) with x = 1 before 0: by the method of steps x = 1 - t
    on [0, 1], 1 - t + (t - 1)^2/2 on [1, 2], so x(2) = -1/2 and x(3) =
    -1/6.

    >>> import numpy as np, control as ct, wavecontrol as wc
    >>> core = ct.nlsys(lambda t, x, w, p: -w, lambda t, x, w, p: x,
    ...                 inputs=1, outputs=1, states=1)
    >>> r = wc.simulate(wc.DelaySystem(core, [1.0]), [0, 1, 2, 3],
    ...                 history=1.0)
    >>> print(np.round(r.states[0], 6).tolist())
    [1.0, 0.0, -0.5, -0.166667]
    """
    if kwargs:
        a = resolve_aliases("simulate", dict(
            timepts=timepts, inputs=inputs, initial_state=initial_state,
            return_x=return_x), _DEFAULTS, kwargs)
        timepts, inputs, initial_state, return_x = (
            a["timepts"], a["inputs"], a["initial_state"], a["return_x"])
    if not isinstance(sys, ct.InputOutputSystem) and \
            hasattr(sys, "__delay_system__"):
        # an object that gives its DelaySystem (e.g. a Network)
        sys, initial_state, history = sys.__delay_system__(initial_state,
                                                           history)
    if not isinstance(sys, DelaySystem):
        sys = DelaySystem(_as_iosystem(sys, "simulate"), [])
    rtol, atol, max_step, max_abs, first_step, max_steps, max_breakpoints = \
        _checked_options(error_norm, method, jacobian, progress, return_x,
                         transpose, squeeze, breakpoints, rtol, atol,
                         max_step, max_abs, first_step, max_steps,
                         max_breakpoints, params)
    T = _process_timepts(timepts, sys)
    nu, ny, nx, nd = sys.ninputs, sys.noutputs, sys.nstates, sys.nchannels
    tau = np.asarray(sys.delays, dtype=float)
    timing = None
    if getattr(sys, "timing", None) is not None:
        timing = SystemTiming(tau, sys.timing, float(T[0]), float(T[-1]),
                              names=lambda k: _channel_name(sys, k))
        warn_many_events(timing, max_steps)     # before any costly work
    u_of_t, U = _process_inputs(inputs, T, nu, sys.name)
    phi, hconst, x0 = _process_history(history, initial_state, T[0], nx)
    rhs_out, out = core_evaluator(sys.core, params)
    t0 = float(T[0])
    discrete = sys.isdtime(strict=True)
    zero_w = np.zeros(nd)

    # the sizes of what the user's functions return, named if wrong (the
    # probes below evaluate the core with w = 0 too)
    check_sizes(sys.core, rhs_out, t0, x0, u_of_t(t0), zero_w)
    neutral, channel_history = _neutral_start(
        sys, timing, out, t0, x0, phi, hconst, channel_history, params)
    z_pre, z_const = _channel_start(sys, channel_history, phi, hconst,
                                    out, zero_w)
    if monitor is not None and (discrete or not callable(monitor)):
        raise ValueError("monitor must be a callable, and is for "
                         "continuous-time systems only")
    if input_breakpoints is not None and discrete:
        raise ValueError("input_breakpoints is for continuous-time systems "
                         "only (a discrete-time system's inputs are its "
                         "samples): drop it")
    ib = np.empty(0) if input_breakpoints is None else _input_breakpoints(
        input_breakpoints, t0, float(T[-1]))
    if discrete:
        X, Y, success, message, Tout = _run_discrete(
            sys, rhs_out, tau, z_pre, U, x0, T, max_abs)
    else:
        fixed_step, hist, bps, arrivals = _continuous_problem(
            sys, timing, tau, neutral, z_pre, z_const, T, rtol, fixed_step,
            breakpoints, max_breakpoints, ib, () if callable(inputs)
            or breakpoints != "auto" else input_kinks(T, U, max_breakpoints))
        res = integrate(rhs_out, out, nx, ny, tau, hist, u_of_t, x0, T,
                        rtol=rtol, atol=atol, max_step=max_step,
                        fixed_step=fixed_step, breakpoints=bps,
                        max_steps=max_steps, max_abs=max_abs,
                        first_step=first_step, neutral=neutral,
                        track_jumps=neutral and breakpoints == "auto",
                        timing=timing,
                        error_norm=error_norm, entry_map=sys.entry_map,
                        state_output_map=sys.state_output_map,
                        state_blocks=sys.state_blocks,
                        delayed_input_map=sys.delayed_input_map,
                        method=method,
                        jacobian=jacobian, linear_jacobian=(
                            _linear_jacobian(sys, jacobian)),
                        progress=bool(progress), monitor=monitor,
                        input_jumps=ib, find_jumps=callable(inputs),
                        jump_arrivals=arrivals)
        X, Y, success, message = res.states, res.outputs, res.success, \
            res.message
        Tout = res.time
    return _response(sys, Tout, Y, X, U, params, success, message,
                     return_x, squeeze, transpose)


#: the defaults of simulate's arguments (an alias may replace only these)
_DEFAULTS = {n: p.default for n, p in
             inspect.signature(simulate).parameters.items()}


def _checked_options(error_norm, method, jacobian, progress, return_x,
                     transpose, squeeze, breakpoints, rtol, atol, max_step,
                     max_abs, first_step, max_steps, max_breakpoints,
                     params):
    """simulate's options checked (errors naming the argument), the numbers
    as floats and ints: (rtol, atol, max_step, max_abs, first_step,
    max_steps, max_breakpoints)."""
    if error_norm not in ("max", "rms"):
        raise ValueError(f"error_norm must be 'max' or 'rms'; got "
                         f"{error_norm!r}")
    if method not in METHOD_NAMES:
        raise ValueError(f"method must be one of "
                         f"{', '.join(repr(m) for m in METHOD_NAMES)}; got "
                         f"{method!r}")
    if jacobian is not None and not callable(jacobian):
        raise TypeError("jacobian must be a callable jacobian(t, x, u, w) "
                        "returning d f / d x (nstates x nstates); got "
                        f"{type(jacobian).__name__}")
    if jacobian is not None and method == "dopri5":
        raise ValueError("jacobian is used by the implicit method only: "
                         "give method='radau5' or 'auto', or drop jacobian")
    if not isinstance(progress, (bool, np.bool_)):
        raise TypeError(f"progress must be True or False; got {progress!r}")
    for flag, v in (("return_x", return_x), ("transpose", transpose)):
        if not isinstance(v, (bool, np.bool_)):
            raise TypeError(f"{flag} must be True or False; got {v!r}")
    if squeeze is not None and not isinstance(squeeze, (bool, np.bool_)):
        raise TypeError(f"squeeze must be True, False or None; got "
                        f"{squeeze!r}")
    if breakpoints not in ("auto", "none"):
        raise ValueError(f"breakpoints must be 'auto' or 'none'; got "
                         f"{breakpoints!r}")
    rtol, atol = positive_float(rtol, "rtol"), positive_float(atol, "atol")
    max_step = positive_float(max_step, "max_step", allow_inf=True)
    max_abs = positive_float(max_abs, "max_abs", allow_inf=True)
    if first_step is not None:
        first_step = positive_float(first_step, "first_step")
    max_steps = positive_int(max_steps, "max_steps")
    max_breakpoints = positive_int(max_breakpoints, "max_breakpoints",
                                   minimum=0)
    if params is not None and not isinstance(params, dict):
        raise TypeError("params must be a dict of parameter values")
    return (rtol, atol, max_step, max_abs, first_step, max_steps,
            max_breakpoints)


def _channel_start(sys, channel_history, phi, hconst, out, zero_w):
    """The channels' values before the start, z_pre(s), and whether they
    are constant: from `channel_history` (None: the core's entries along
    the state history, with zero input and zero channel values)."""
    nd, ny = sys.nchannels, sys.noutputs
    if channel_history is None:
        zero_u = np.zeros(sys.ninputs)

        def z_default(s):
            xs = hconst if phi is None else phi(s)
            return out(s, xs, zero_u, zero_w)[ny:]
        return z_default, phi is None
    if callable(channel_history):
        return _checked(channel_history, nd, "channel_history",
                        f"'{sys.name}' has {nd} channels"), False
    zc = real_array(channel_history, "channel_history")
    zc = np.full(nd, float(zc)) if zc.ndim == 0 else zc.reshape(-1)
    if zc.size != nd:
        raise ValueError(f"channel_history has {zc.size} values; "
                         f"'{sys.name}' has {nd} channels")
    return (lambda s: zc), True


def _run_discrete(sys, rhs_out, tau, z_pre, U, x0, T, max_abs):
    """A discrete-time system stepped over T: (X, Y, success, message,
    the times reached)."""
    nd, t0 = sys.nchannels, float(T[0])
    dt = 1.0 if sys.dt is True else float(sys.dt)
    zh = history_reads(z_pre, tau, t0, dt, len(T)) if nd else \
        np.empty((0, 0))
    if not np.all(np.isfinite(zh)):
        raise ValueError("the channel history is not finite")

    def u_seq(n):
        return U[:, n]
    X, Y, success, message = step_discrete(
        rhs_out, sys.nstates, sys.noutputs, tau.astype(int), zh, u_seq, x0,
        T, max_abs)
    return X, Y, success, message, T[:X.shape[1]]


def _state_order(entry_map):
    """Per channel, the first state its declared entry reads (the states'
    count where it reads none), or None: the order of the history rows of
    shared entries, so that entries that are states are stored as the
    states are (`ChannelHistory`'s ``row_key``)."""
    if entry_map is None:
        return None
    nnz = np.diff(entry_map.indptr)
    key = np.full(entry_map.shape[0], entry_map.shape[1], dtype=np.int64)
    has = nnz > 0
    key[has] = entry_map.indices[entry_map.indptr[:-1][has]]
    return key


def _continuous_problem(sys, timing, tau, neutral, z_pre, z_const, T, rtol,
                        fixed_step, breakpoints, max_breakpoints, ib,
                        kinks):
    """What a continuous-time run needs besides the system: the checked
    fixed step, the channels' history filled before the start, the
    breakpoints to land on (with the kinks of an array input `kinks` and
    the arrivals of those and of the inputs' jumps `ib`) and the arrivals
    of a jump found on the way (None: not landed on; all found jumps'
    within what `max_breakpoints` leaves, `_shared_budget`).
    Returns (fixed_step, hist, bps, arrivals)."""
    nd, t0 = sys.nchannels, float(T[0])
    tmin = timing.min_delay if timing is not None else (
        float(tau.min()) if nd else np.inf)
    if fixed_step is not None:
        fixed_step = positive_float(fixed_step, "fixed_step")
        if nd and fixed_step > tmin * (1 + 1e-12) and (
                neutral or sys.state_blocks is not None):
            why = "a neutral system (channel entries that depend on " \
                "delayed values)" if neutral else "a system with " \
                "state_blocks (kink sub-steps)"
            raise ValueError(
                f"fixed_step = {fixed_step:g} exceeds the smallest delay "
                f"{tmin:g}: {why} needs steps no longer than every "
                "delay")
    tmax = timing.max_delay if timing is not None else (
        float(tau.max()) if nd else 0.0)
    hist = ChannelHistory(nd, 4, capacity=128, keep=tmax * (1 + 1e-9),
                          shared=sys.shared_entries,
                          row_key=_state_order(sys.entry_map))
    if nd:
        earliest = timing.earliest_reads() if timing is not None else \
            t0 - tau
        _initial_pieces(hist, z_pre, z_const, float(earliest.min()), t0,
                        max(tmax, 1.0), tol=min(rtol, 1e-8) * 1e-2)
    arrivals = None
    bps = np.empty(0)
    if breakpoints == "auto" and nd:
        t_end = float(T[-1])
        parts = getattr(sys, "channel_parts", None)

        def arrivals(sources, count=max_breakpoints):
            """The propagated jumps from `sources` (at most `count`); the
            independent parts of an ensemble each through their own
            delays (a jump travels within its part only)."""
            if timing is not None:
                return propagate_timed(t0, t_end, timing, max_level=5,
                                       max_count=count, sources=sources)
            if parts is not None:
                return _part_breakpoints(parts, sources, t0, t_end, tau,
                                         count)
            return propagate_breakpoints(t0, t_end, tau, neutral=False,
                                         max_level=5, max_count=count,
                                         sources=sources)
        bps = arrivals(t0)
        for src in (ib, kinks):
            if len(src):
                bps = np.union1d(bps, arrivals(src, max_breakpoints
                                               - bps.size))
    if len(kinks):
        bps = np.union1d(bps, kinks)
    if timing is not None and timing.events.size:
        # the laws' jumps (samples, switches) are always landed on
        bps = np.union1d(bps, timing.events)
    return fixed_step, hist, bps, (None if arrivals is None else
                                   _shared_budget(arrivals, max_breakpoints
                                                  - bps.size))


def _shared_budget(arrivals, budget: int):
    """`arrivals` for the jumps found on the way, all of them within one
    budget of `budget` arrivals (what `max_breakpoints` leaves after the
    static breakpoints), as the given jumps' arrivals share theirs: a
    square wave found switch by switch adds at most that many
    breakpoints, not that many per switch."""
    left = [budget]

    def found_arrivals(tb):
        if left[0] <= 0:
            return np.empty(0)
        a = arrivals(tb, left[0])
        left[0] -= len(a)
        return a
    return found_arrivals


def _part_breakpoints(parts, sources, t0, t_end, tau, max_breakpoints):
    """The union of the breakpoint schedules of independent parts
    (`parts[k]`: the part of channel k), each as its own run computes it
    from the jumps at `sources`."""
    order = np.argsort(parts, kind="stable")
    cuts = np.flatnonzero(np.diff(parts[order])) + 1
    sets = [propagate_breakpoints(t0, t_end, tau[idx], neutral=False,
                                  max_level=5, max_count=max_breakpoints,
                                  sources=sources)
            for idx in np.split(order, cuts)]
    return np.unique(np.concatenate(sets)) if sets else np.empty(0)


def _neutral_start(sys, timing, out, t0, x0, phi, hconst, channel_history,
                   params):
    """Whether `sys` is neutral (refused with timed channels on a
    zero-delay loop), and the channel history to start from: for a neutral
    system with no history given, the lines at rest with the held state."""
    nd = sys.nchannels
    neutral = bool(nd) and not sys.isdtime(strict=True) and _detect_neutral(
        sys, out, t0, x0, sys.ninputs)
    if neutral and timing is not None:
        _refuse_zero_delay_loop(sys, timing, out, t0, x0, sys.ninputs)
    if channel_history is None and neutral and phi is None and \
            nd <= _REST_MAX_CHANNELS:
        # reflecting channels: line contents consistent with the held state
        channel_history = rest_history(sys, hconst, 0.0, t0=t0,
                                       params=params)
    return neutral, channel_history


def _linear_jacobian(sys, jacobian):
    """The core's A matrix for the implicit method's Newton iterations (a
    state-space core and no `jacobian` given), else None."""
    return (np.asarray(sys.core.A, dtype=float)
            if isinstance(sys.core, ct.StateSpace) and jacobian is None
            else None)


def _response(sys, Tout, Y, X, U, params, success, message, return_x,
              squeeze, transpose):
    """The python-control TimeResponseData of a run over Tout."""
    nu, ny = sys.ninputs, sys.noutputs
    return ct.TimeResponseData(
        Tout, Y, X, U[:, :Tout.size], issiso=(nu == 1 and ny == 1),
        output_labels=sys.output_labels, state_labels=sys.state_labels,
        input_labels=sys.input_labels, title="Delayed response of "
        + sys.name, sysname=sys.name, params=params, success=success,
        message=message, return_x=return_x, squeeze=squeeze,
        transpose=transpose, plot_inputs=nu > 0)


def _channel_name(sys, k: int) -> str:
    """Channel k of `sys` for messages: its number and entry signal."""
    return f"channel {k} of '{sys.name}'"
