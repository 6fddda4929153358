"""Step, impulse, initial-condition and forced responses of delayed systems
with python-control's signatures and conventions (`step_response`,
`impulse_response`, `initial_response`, `forced_response`), and the
automatic horizon they use (`default_timepts`; the rule is in
`wavecontrol.sim.horizon`, the runs of the traces in `traces`)."""

from __future__ import annotations

from typing import Any
from numpy.typing import ArrayLike

import warnings

import numpy as np
import control as ct

from ..core import pcontrol
from ..core.delaysys import DelaySystem, _as_iosystem
from .horizon import Run, auto_runs, final_values
from .method import LongRunWarning
from .traces import (_Auto, _impulse_auto, _impulse_on, _is_linear, _run,
                     _sample_time, _step_traces, _tol)

__all__ = ["step_response", "impulse_response", "initial_response",
           "forced_response", "default_timepts"]

#: output counts: warn past this many time points ...
_WARN_POINTS = 1_000_000
#: ... at roughly this cost each (outputs and states evaluated and stored)
_SECONDS_PER_POINT = 2e-5
#: and refuse a count whose outputs, states and inputs exceed this memory
_MAX_BYTES = 2 ** 30


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def _as_delay_system(sys, func):
    if isinstance(sys, DelaySystem):
        return sys
    if isinstance(sys, ct.InputOutputSystem):
        return DelaySystem(_as_iosystem(sys, func), [])
    raise TypeError(f"{func}: sysdata must be a DelaySystem or a "
                    f"python-control system, got {type(sys).__name__}")


def _index(idx, labels, what, func):
    """None, or the integer index of one signal (int, name, [one])."""
    if idx is None:
        return None
    if isinstance(idx, (list, tuple)):
        if len(idx) != 1:
            raise NotImplementedError(
                f"{func}: list of {what} indices not allowed (give one "
                f"{what} or None for all)")
        idx = idx[0]
    if isinstance(idx, str):
        if idx not in labels:
            raise ValueError(f"{func}: unknown {what} {idx!r}; the system's "
                             f"{what}s are {list(labels)}")
        return list(labels).index(idx)
    if isinstance(idx, (bool, np.bool_)) or not isinstance(
            idx, (int, np.integer)):
        raise TypeError(f"{func}: {what}_indices must be an int, a signal "
                        f"name or None, got {type(idx).__name__}")
    if not 0 <= idx < len(labels):
        raise ValueError(f"{func}: {what}_indices={idx} is out of range; the "
                         f"system has {len(labels)} {what}s {list(labels)}")
    return int(idx)


def _resolve(func, kwargs, *params):
    """The values of `params` (``(name, value, default)`` triples), with
    python-control's aliases (``T``, ``X0``, ``U``, ``input``, ...) taken
    from `kwargs`; a keyword left over is refused, naming `func`."""
    aliases = pcontrol.TIMERESP_ALIASES
    pcontrol.process_kwargs(kwargs, aliases)
    out = [pcontrol.process_param(name, value, kwargs, aliases,
                                  sigval=default)
           for name, value, default in params]
    if kwargs:
        raise TypeError(f"{func}: unrecognized keyword(s): "
                        f"{', '.join(sorted(kwargs))}")
    return out


# --------------------------------------------------------------------------
# the automatic horizon
# --------------------------------------------------------------------------


def _check_count(n, sys, ntraces, func, what):
    """Warn before a run with very many output points (the count and an
    estimate), refuse one whose arrays would not fit the memory limit."""
    if sys is None:
        return
    per = (sys.noutputs + sys.nstates + sys.ninputs) * max(ntraces, 1) * 8
    need = float(n) * per
    if what == "timepts_num" and need > _MAX_BYTES:
        raise ValueError(
            f"{func}: {what}={n} output points would need {need / 2**30:.3g} "
            f"GiB for the outputs, states and inputs of '{sys.name}' (limit "
            f"{_MAX_BYTES / 2**30:g} GiB); give fewer points (the automatic "
            "count is at most 5000)")
    if n > _WARN_POINTS:
        warnings.warn(
            f"{func}: {n:.3g} output points ({what}) for '{sys.name}': about "
            f"{n * _SECONDS_PER_POINT * max(ntraces, 1):.3g} s and "
            f"{need / 2**20:.3g} MiB, on top of the integration; give fewer "
            "points for a faster answer", LongRunWarning, stacklevel=4)


def _timepts(sysdata, T, T_num, func, ntraces=1):
    """The time vector: given (an array), or an `_Auto` (a final time and
    a number of points, each given or to be chosen)."""
    if T_num is not None and (
            isinstance(T_num, (bool, np.bool_)) or not isinstance(
                T_num, (int, np.integer)) or T_num < 2):
        raise ValueError(f"{func}: timepts_num must be an integer >= 2, got "
                         f"{T_num!r}")
    one = None if isinstance(sysdata, (list, tuple)) else \
        _as_delay_system(sysdata, func)
    if T is None or np.ndim(T) == 0:
        final = None
        if T is not None:
            if isinstance(T, (bool, np.bool_, str)) or not isinstance(
                    T, (int, float, np.integer, np.floating)):
                raise TypeError(f"{func}: timepts must be an array of times "
                                f"or the final time as a number, got "
                                f"{T!r}")
            final = float(T)
            if not np.isfinite(final) or final <= 0:
                raise ValueError(f"{func}: the final time must be finite "
                                 f"and > 0, got {T!r}")
        if T_num is not None:
            _check_count(int(T_num), one, ntraces, func, "timepts_num")
        return _Auto(final, None if T_num is None else int(T_num))
    T = np.asarray(T, dtype=float).reshape(-1)
    if T.size < 2:
        raise ValueError(f"{func}: timepts needs at least two times")
    _check_count(T.size, one, ntraces, func, "timepts")
    return T


def default_timepts(sys: Any, timepts_num: int | None = None,
                    tfinal: float | None = None) -> np.ndarray:
    """The time vector `step_response` uses when not given one.

    Parameters
    ----------
    sys : DelaySystem or python-control system
        The system.
    timepts_num : int, optional
        Number of points (default: chosen from the response).
    tfinal : float, optional
        Final time (default: when the step response has settled).

    Returns
    -------
    ndarray
        ``linspace(0, tfinal, N)``; in discrete time ``0, dt, ..., tfinal``.

    Notes
    -----
    This runs the step response (one simulation per input); see
    `step_response` for the rule.  A given `tfinal` or `timepts_num` is
    kept as it is.
    """
    func = "default_timepts"
    dsys = _as_delay_system(sys, func)
    spec = _timepts(dsys, tfinal, timepts_num, func, dsys.ninputs)
    if dsys.isdtime(strict=True) and spec.final is not None:
        h = _sample_time(dsys)
        return h * np.arange(int(np.ceil(spec.final / h - 1e-9)) + 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return step_response(dsys, spec.final, timepts_num=spec.num).t


# --------------------------------------------------------------------------
# public functions
# --------------------------------------------------------------------------


def step_response(sysdata: Any, timepts: ArrayLike | None = None,
                  initial_state: ArrayLike = 0., input_indices: Any = None,
                  output_indices: Any = None, timepts_num: int | None = None,
                  transpose: bool = False, return_states: bool | None = False,
                  squeeze: bool | None = None,
                  params: dict[str, Any] | None = None, *, history: Any = None,
                  rtol: float | None = None, atol: float | None = None,
                  **kwargs: Any) -> ct.TimeResponseData:
    """Step response of a delayed system (python-control's conventions).

    Parameters
    ----------
    sysdata : DelaySystem, python-control system, or a list of them
        The system(s); a list gives a `control.TimeResponseList`.
    timepts (or T) : array_like or float, optional
        Times, or the final time as a number; if omitted, the response is
        simulated until it has settled (see Notes).  Never changed.
    initial_state (or X0) : array_like or float, optional
        x(t0) (default 0).
    input_indices (or input) : int or str, optional
        Only the step on this input (default: one trace per input).
    output_indices (or output) : int or str, optional
        Only this output (default: all).
    timepts_num (or T_num) : int, optional
        Number of points of an automatic time vector (default: chosen from
        the response's curvature, 101 to 5001).  Never changed; past
        1,000,000 points a `LongRunWarning` gives the cost, and a count
        whose arrays would pass 1 GiB is refused.
    transpose, return_states (or return_x), squeeze : optional
        As in `control.step_response`.
    params : dict, optional
        Parameter values for a non-linear core.
    history : optional
        The state for t < t0, as `simulate` takes it (default: held at
        `initial_state`).
    rtol, atol : float, optional
        Tolerances of `simulate` (default: its own).

    Returns
    -------
    control.TimeResponseData
        outputs of shape (noutputs, ntraces, len(timepts)) (squeezed for a
        SISO system as python-control does), traces labelled
        ``'From <input>'`` with type ``'step'``; ``.plot()`` works.

    Notes
    -----
    Each trace is one `simulate` run with that input held at 1 from t0 on
    and the others at 0; the response is exact to the integrator's
    tolerance, the delays included.  If an integration stops early (e.g.
    an unstable response exceeding `simulate`'s ``max_abs``), the rest of
    that trace is NaN, with a warning, and ``success`` is False.  Named
    signals are accepted as indices (python-control takes only ints).

    The automatic horizon (no `timepts`, as MATLAB's ``step``) asks no
    root search: each trace is simulated until its response has settled
    and the run stops there (`simulate`'s ``monitor``).  The final value
    is the DC gain of the system with its delays set to zero (exact: a
    delay is 1 at s = 0), from one linear solve; where there is none (a
    characteristic root at 0, a non-linear core, timing laws, more than
    500 states) the response itself says when it has stopped moving (or,
    with a root at 0, moves as a ramp of constant slope).  Settled means:
    within 0.1% of the largest deviation from the final value, for at
    least a quarter of the time it took and the longest delay, and not
    before twice the dead time ``min(sum(delays), 5 max(delays))``.  The
    run also stops, with a warning saying so, when the response has grown
    100-fold over the second half of its run (unstable), when it keeps
    oscillating (10 swings without 10% decay), or after 20,000 steps or
    30 s ("did not settle within T = ..."); all traces share the longest
    horizon.  The output points are equally spaced, as many as linear
    interpolation needs to be within 0.1% of the range (from the
    integrator's dense output: five nodes per step, a quartic), as a round
    number of intervals (1, 2, 2.5 or 5 times a power of ten) from 100 to
    5000; a given final time or count is kept.  Discrete time: every
    sample, simulated in chunks 4 times longer each until settled (at
    least 20 samples).  Heuristic: a
    mode that enters after the response looked settled for that long
    (a very slow mode with a tiny residue) is not seen.  A response that
    never moves (a static gain, an input that does not reach the output)
    has no time scale: it is shown over 5 time units, as python-control
    does for a static system.
    """
    func = "step_response"
    T, X0, inp, outp, return_x, T_num = _resolve(
        func, kwargs,
        ("timepts", timepts, None),
        ("initial_state", initial_state, 0.),
        ("input_indices", input_indices, None),
        ("output_indices", output_indices, None),
        ("return_states", return_states, False),
        ("timepts_num", timepts_num, None))
    if isinstance(sysdata, (list, tuple)):
        return ct.TimeResponseList([step_response(
            s, T, X0, inp, outp, timepts_num=T_num, transpose=transpose,
            return_states=return_x, squeeze=squeeze, params=params,
            history=history, rtol=rtol, atol=atol) for s in sysdata])
    sys = _as_delay_system(sysdata, func)
    inp = _index(inp, sys.input_labels, "input", func)
    outp = _index(outp, sys.output_labels, "output", func)
    T = _timepts(sys, T, T_num, func, 1 if inp is not None else
                 sys.ninputs)
    t, yout, xout, uout, labels, success, message, _ = _step_traces(
        sys, T, X0, inp, outp, params, history, rtol, atol, func)
    issiso = sys.issiso() or (inp is not None and outp is not None)
    return ct.TimeResponseData(
        t, yout, xout, uout, issiso=issiso,
        output_labels=sys.output_labels if outp is None
        else sys.output_labels[outp],
        input_labels=sys.input_labels if inp is None
        else sys.input_labels[inp],
        state_labels=sys.state_labels, title="Step response for "
        + sys.name, transpose=transpose, return_x=return_x,
        squeeze=squeeze, sysname=sys.name, params=params,
        trace_labels=labels, trace_types=["step"] * len(labels),
        plot_inputs=False, success=success, message=message)


def impulse_response(sysdata: Any, timepts: ArrayLike | None = None,
                     input_indices: Any = None, output_indices: Any = None,
                     timepts_num: int | None = None, transpose: bool = False,
                     return_states: bool | None = False,
                     squeeze: bool | None = None, *, rtol: float | None = None,
                     atol: float | None = None,
                     **kwargs: Any) -> ct.TimeResponseData:
    """Impulse response of a linear delayed system.

    Parameters
    ----------
    sysdata : DelaySystem, python-control system, or a list of them
        Linear (StateSpace core).
    timepts (or T) : array_like or float, optional
        Times, or the final time; if omitted, simulated until settled
        (the automatic horizon of `step_response`).  Never changed.
    input_indices (or input) : int or str, optional
        Only the impulse on this input (default: one trace per input).
    output_indices (or output) : int or str, optional
        Only this output (default: all).
    timepts_num (or T_num) : int, optional
        Number of points of an automatic time vector.
    transpose, return_states (or return_x), squeeze : optional
        As in `control.impulse_response`.
    rtol, atol : float, optional
        Tolerances of `simulate` (default: its own).

    Returns
    -------
    control.TimeResponseData
        As `step_response`, traces of type ``'impulse'``.

    Raises
    ------
    ValueError
        For a non-linear core (python-control too takes only LTI systems),
        and for an input whose impulse would enter a delay channel that
        feeds other channels directly (D22 != 0, reflecting channels).

    Notes
    -----
    A unit impulse at t0 = timepts[0] is represented exactly by state
    jumps, as python-control does (x(t0+) = B u-column): the input's
    column of B1 at t0 (zero history before), and, where the input enters
    delay channel k directly (``D21[k, i] != 0``: an input delay), the
    jump ``D21[k, i] B2[:, k]`` when the impulse leaves the line at
    t0 + tau_k.  By linearity and time invariance the response is the sum
    of the initial responses from these jumps, each shifted by its
    arrival time (one `simulate` run each).  An impulse reaching the
    output without a state (D11, or D12 after a channel) cannot be
    represented: as python-control does for ``D != 0``, it is left out with
    a warning.  An impulse entering a channel that feeds other channels
    directly would circulate through the lines: refused, as are timed
    channels (the arrival time of the impulse is then not one number).
    Discrete time: a pulse of height 1/dt in the first sample, as
    python-control.  On the automatic horizon (see `step_response`) each
    part is run until it has settled to 0 (or, with a characteristic
    root at 0, until it stops moving), all on the longest horizon.
    """
    func = "impulse_response"
    T, inp, outp, return_x, T_num = _resolve(
        func, kwargs,
        ("timepts", timepts, None),
        ("input_indices", input_indices, None),
        ("output_indices", output_indices, None),
        ("return_states", return_states, False),
        ("timepts_num", timepts_num, None))
    if isinstance(sysdata, (list, tuple)):
        return ct.TimeResponseList([impulse_response(
            s, T, inp, outp, timepts_num=T_num, transpose=transpose,
            return_states=return_x, squeeze=squeeze, rtol=rtol, atol=atol)
            for s in sysdata])
    sys = _as_delay_system(sysdata, func)
    if not _is_linear(sys):
        raise ValueError(f"{func}: '{sys.name}' has a non-linear core; the "
                         "impulse response needs a linear system (use "
                         "wavecontrol.linearize, or step_response)")
    inp = _index(inp, sys.input_labels, "input", func)
    outp = _index(outp, sys.output_labels, "output", func)
    T = _timepts(sys, T, T_num, func, 1 if inp is not None else
                 sys.ninputs)
    inputs = [i for i in range(sys.ninputs) if inp is None or i == inp]
    if isinstance(T, _Auto):
        T, yout, xout, success, message = _impulse_auto(
            sys, T, inputs, outp, func, rtol, atol)
    else:
        yout, xout, success = _impulse_on(sys, T, inputs, outp, func,
                                          rtol, atol)
        message = None
    nu = len(inputs)
    uout = np.zeros((nu, nu, T.size))
    if sys.isdtime(strict=True):
        for k, i in enumerate(inputs):
            uout[k if inp is None else 0, k, 0] = 1.0 / _sample_time(sys)
    issiso = sys.issiso() or (inp is not None and outp is not None)
    return ct.TimeResponseData(
        T, yout, xout, uout, issiso=issiso,
        output_labels=sys.output_labels if outp is None
        else sys.output_labels[outp],
        input_labels=sys.input_labels if inp is None
        else sys.input_labels[inp],
        state_labels=sys.state_labels,
        trace_labels=[f"From {sys.input_labels[i]}" for i in inputs],
        trace_types=["impulse"] * nu, title="Impulse response for "
        + sys.name, sysname=sys.name, plot_inputs=False,
        transpose=transpose, return_x=return_x, squeeze=squeeze,
        success=success, message=message)


def initial_response(sysdata: Any, timepts: ArrayLike | None = None,
                     initial_state: ArrayLike = 0, output_indices: Any = None,
                     timepts_num: int | None = None,
                     params: dict[str, Any] | None = None,
                     transpose: bool = False,
                     return_states: bool | None = False,
                     squeeze: bool | None = None, *, history: Any = None,
                     rtol: float | None = None, atol: float | None = None,
                     **kwargs: Any) -> ct.TimeResponseData:
    """Initial-condition response of a delayed system (inputs zero).

    Parameters
    ----------
    sysdata : DelaySystem, python-control system, or a list of them
        The system(s).
    timepts (or T) : array_like or float, optional
        Times, or the final time; if omitted, simulated until settled
        (the automatic horizon of `step_response`).  Never changed.
    initial_state (or X0) : array_like or float, optional
        x(t0) (default 0).
    output_indices (or output) : int or str, optional
        Only this output (default: all).
    timepts_num (or T_num) : int, optional
        Number of points of an automatic time vector.
    params : dict, optional
        Parameter values for a non-linear core.
    transpose, return_states (or return_x), squeeze : optional
        As in `control.initial_response`.
    history : optional
        The state for t < t0, as `simulate` takes it (default: held at
        `initial_state`, the usual constant initial function of a DDE).
    rtol, atol : float, optional
        Tolerances of `simulate` (default: its own).

    Returns
    -------
    control.TimeResponseData
        outputs (noutputs, len(timepts)), no inputs, trace type
        ``'initial'``.

    Notes
    -----
    One `simulate` run with the inputs at zero.  For a delayed system the
    initial condition is a function (`history`), not only `initial_state`.
    On the automatic horizon (see `step_response`) the run stops once the
    response has settled to 0 (a linear system without a characteristic
    root at 0), or has stopped moving.
    """
    func = "initial_response"
    T, X0, outp, return_x, T_num = _resolve(
        func, kwargs,
        ("timepts", timepts, None),
        ("initial_state", initial_state, 0.),
        ("output_indices", output_indices, None),
        ("return_states", return_states, False),
        ("timepts_num", timepts_num, None))
    if isinstance(sysdata, (list, tuple)):
        return ct.TimeResponseList([initial_response(
            s, T, X0, outp, timepts_num=T_num, params=params,
            transpose=transpose, return_states=return_x, squeeze=squeeze,
            history=history, rtol=rtol, atol=atol) for s in sysdata])
    sys = _as_delay_system(sysdata, func)
    outp = _index(outp, sys.output_labels, "output", func)
    T = _timepts(sys, T, T_num, func)
    kw = dict(inputs=0, initial_state=X0, history=history, params=params)
    if isinstance(T, _Auto):
        final, root0 = final_values(sys, "initial")
        res = auto_runs(sys, [Run(kw, final, ramp=root0)], T, func, rtol=rtol,
                    atol=atol)
        T, y, x, ok, msg = res.t, res.Y[0], res.X[0], res.success, \
            res.message
    else:
        y, x, _, ok, msg = _run(sys, T, func, **kw, **_tol(rtol, atol))
    return ct.TimeResponseData(
        T, y if outp is None else y[outp], x, None, params=params,
        issiso=sys.issiso() or outp is not None,
        output_labels=sys.output_labels if outp is None
        else sys.output_labels[outp], input_labels=None,
        state_labels=sys.state_labels, sysname=sys.name,
        title="Initial response for " + sys.name, trace_types=["initial"],
        transpose=transpose, return_x=return_x, squeeze=squeeze,
        success=ok, message=msg)


def forced_response(sysdata: Any, timepts: ArrayLike | None = None,
                    inputs: Any = 0., initial_state: ArrayLike = 0.,
                    transpose: bool = False,
                    params: dict[str, Any] | None = None,
                    interpolate: bool = False,
                    return_states: bool | None = None,
                    squeeze: bool | None = None, *, history: Any = None,
                    rtol: float | None = None, atol: float | None = None,
                    input_breakpoints: ArrayLike | None = None,
                    **kwargs: Any) -> ct.TimeResponseData:
    """Response of a delayed system to given inputs.

    Parameters
    ----------
    sysdata : DelaySystem, python-control system, or a list of them
        The system(s).
    timepts (or T) : array_like
        Times (required, except in discrete time with an input array: then
        ``len(inputs)`` samples).
    inputs (or U) : array_like, float or callable, optional
        Inputs, as `simulate` takes them (an array (ninputs, len(timepts))
        is interpolated linearly; a callable ``u(t)`` too).
    initial_state (or X0) : array_like or float, optional
        x(t0) (default 0).
    transpose, return_states (or return_x), squeeze : optional
        As in `control.forced_response`.
    params : dict, optional
        Parameter values for a non-linear core.
    interpolate : bool, optional
        python-control's option for discrete time; no effect in continuous
        time (as there), not supported in discrete time (an error).
    history : optional
        The state for t < t0, as `simulate` takes it.
    rtol, atol : float, optional
        Tolerances of `simulate` (default: its own).
    input_breakpoints : array_like, optional
        Times in [t0, t_end] where the inputs jump, as `simulate` takes
        them: steps land on them instead of finding them (cheaper, and
        sure for a pulse shorter than a step).

    Returns
    -------
    control.TimeResponseData
        outputs, states and inputs, trace type ``'forced'``, inputs plotted.

    Notes
    -----
    One `simulate` run.  Unlike python-control, the times need not be
    equally spaced in continuous time.  No horizon is chosen here (the
    inputs are the user's): `timepts` is required, as in python-control;
    past a million times a `LongRunWarning` gives the cost.
    """
    func = "forced_response"
    T, U, X0, return_x = _resolve(
        func, kwargs,
        ("timepts", timepts, None),
        ("inputs", inputs, 0.),
        ("initial_state", initial_state, 0.),
        ("return_states", return_states, None))
    if isinstance(sysdata, (list, tuple)):
        return ct.TimeResponseList([forced_response(
            s, T, U, X0, transpose=transpose, params=params,
            interpolate=interpolate, return_states=return_x, squeeze=squeeze,
            history=history, rtol=rtol, atol=atol,
            input_breakpoints=input_breakpoints) for s in sysdata])
    sys = _as_delay_system(sysdata, func)
    discrete = sys.isdtime(strict=True)
    if interpolate and discrete:
        raise NotImplementedError(f"{func}: interpolate=True is not "
                                  "supported for delayed discrete-time "
                                  "systems; give the inputs at the samples")
    if T is None:
        if not discrete or callable(U) or np.ndim(U) == 0:
            raise ValueError(f"{func}: timepts is required (continuous "
                             "time, or no input array to count samples)")
        n = np.asarray(U).shape[-1]
        T = _sample_time(sys) * np.arange(n)
    T = np.asarray(T, dtype=float).reshape(-1)
    if T.size < 2:
        raise ValueError(f"{func}: timepts needs at least two times")
    _check_count(T.size, sys, 1, func, "timepts")
    if return_x is None:
        return_x = ct.config.defaults["forced_response.return_x"]
    y, x, u, ok, msg = _run(sys, T, func, inputs=U, initial_state=X0,
                            history=history, params=params,
                            input_breakpoints=input_breakpoints,
                            **_tol(rtol, atol))
    return ct.TimeResponseData(
        T, y, x, u, issiso=sys.issiso(), output_labels=sys.output_labels,
        input_labels=sys.input_labels, state_labels=sys.state_labels,
        sysname=sys.name, plot_inputs=True, title="Forced response for "
        + sys.name, trace_types=["forced"], return_x=return_x,
        squeeze=squeeze, transpose=transpose, params=params, success=ok,
        message=msg)
