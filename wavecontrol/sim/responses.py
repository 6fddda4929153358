"""Step, impulse, initial-condition and forced responses of delayed systems
with python-control's signatures and conventions (`step_response`,
`impulse_response`, `initial_response`, `forced_response`, `step_info`),
and the automatic horizon they use (`default_timepts`)."""

from __future__ import annotations

from typing import Any
from numpy.typing import ArrayLike

import warnings

import numpy as np
import control as ct
from ..core import pcontrol
from ..core.delaysys import DelaySystem, _as_iosystem
from ..linear.lft import _lft_data
from ..linear.spectrum import characteristic_roots
from .simulate import simulate

__all__ = ["step_response", "impulse_response", "initial_response",
           "forced_response", "step_info", "default_timepts"]

#: rightmost characteristic roots used by the horizon rule
_NUM_ROOTS = 8
#: decay of the dominant mode shown: e^-7 (about 1e-3, as python-control)
_DECAY = 7.0
#: lower and upper numbers of time points of an automatic time vector
_N_MIN, _N_MAX, _N_MIN_DT = 100, 5000, 20
#: the horizon is capped at this many smallest delays (integration cost)
_MAX_DELAYS = 1e5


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


def _is_linear(dsys):
    return isinstance(dsys.core, ct.StateSpace)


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


def _run(dsys, T, func, **kw):
    """simulate on T; outputs (ny, nt), states (nx, nt), inputs (nu, nt),
    padded with NaN (and a warning) if the integration stopped early."""
    res = simulate(dsys, T, squeeze=False, **kw)
    y, x, u = (np.asarray(res.y, float), np.asarray(res.x, float),
               np.asarray(res.u, float))
    if not res.success or y.shape[-1] < T.size:
        warnings.warn(f"{func}: the simulation of '{dsys.name}' stopped at "
                      f"t = {res.time[-1]:g} ({res.message}); the rest of "
                      "the response is NaN (give a shorter timepts)",
                      RuntimeWarning, stacklevel=3)

        def pad(a):
            out = np.full(a.shape[:-1] + (T.size,), np.nan)
            out[..., :a.shape[-1]] = a
            return out
        y, x, u = pad(y), pad(x), pad(u)
    return y, x, u, bool(res.success), res.message


def _tol(rtol, atol):
    kw = {}
    if rtol is not None:
        kw["rtol"] = rtol
    if atol is not None:
        kw["atol"] = atol
    return kw


def _sample_time(dsys):
    return 1.0 if dsys.dt is True else float(dsys.dt)


# --------------------------------------------------------------------------
# the automatic horizon
# --------------------------------------------------------------------------
def _ideal_tfinal_and_dt(dsys, func):
    """(tfinal, dt, capped) from the rightmost roots and the delays."""
    if not _is_linear(dsys):
        raise ValueError(
            f"{func}: cannot choose timepts automatically for '{dsys.name}', "
            "whose core is non-linear (the rule uses the characteristic "
            "roots of a linear system); give timepts (an array, or the "
            "final time as a number)")
    if getattr(dsys, "timing", None) is not None:
        # time-varying / sampled channels: the horizon of the diagram at
        # the laws' bounds (a rule of thumb, as for constant delays)
        dsys = dsys.with_delays(dsys.delays)
    discrete = dsys.isdtime(strict=True)
    h = _sample_time(dsys) if discrete else 0.0
    tau = np.asarray(dsys.delays, float) * (h if discrete else 1.0)
    dead = float(min(tau.sum(), 5 * tau.max())) if tau.size else 0.0
    if dsys.nstates == 0 and tau.size == 0:
        return 5.0, (h if discrete else 0.1), False
    with np.errstate(divide="ignore", invalid="ignore"):
        # (a core with A = 0 gives 0/0 in a root's backward error)
        lam = np.asarray(characteristic_roots(dsys, num=_NUM_ROOTS).roots,
                         complex)
    if discrete:
        lam = lam[np.abs(lam) > 1e-12]      # deadbeat modes: no duration
        lam = np.log(lam) / h
    lam = lam[np.isfinite(lam)]
    band = 1e-9 * (1 + np.abs(lam))
    marginal = np.abs(lam.real) <= band
    origin = marginal & (np.abs(lam) <= 1e-8)
    t_mode, dts = 0.0, []
    rest = lam[~marginal]
    if rest.size:
        dom = rest[np.argmax(rest.real)]
        t_mode = _DECAY / abs(dom.real)
        if abs(dom.imag) > 1e-12:
            t_mode = max(t_mode, 3 * 2 * np.pi / abs(dom.imag))
            dts.append(2 * np.pi / 25 / abs(dom.imag))
    osc = lam[marginal & ~origin]
    if osc.size:
        w = np.abs(osc.imag).min()
        t_mode = max(t_mode, 5 * 2 * np.pi / w)
        dts.append(2 * np.pi / 25 / np.abs(osc.imag).max())
    if np.any(origin):
        t_mode = 2 * t_mode if t_mode else 25.0
    if t_mode == 0.0:
        t_mode = 5.0
    tfinal = max(dead + t_mode, 2 * dead)
    capped = False
    if tau.size and tfinal > _MAX_DELAYS * tau.min():
        tfinal, capped = _MAX_DELAYS * tau.min(), True
    dts.append(t_mode / 100)
    if tau.size:
        dts.append(tau.min() / 10)
    return tfinal, (h if discrete else min(dts)), capped


def default_timepts(sys: Any, timepts_num: int | None = None,
                    tfinal: float | None = None) -> np.ndarray:
    """The time vector `step_response` and friends use when not given one.

    Parameters
    ----------
    sys : DelaySystem or python-control system
        A linear system (StateSpace core) unless `tfinal` is given.
    timepts_num : int, optional
        Number of points (continuous time; default: from the rule below).
    tfinal : float, optional
        Final time (default: from the rule below).

    Returns
    -------
    ndarray
        ``linspace(0, tfinal, N)``; in discrete time ``0, dt, ..., tfinal``.

    Notes
    -----
    The rule, from the 8 rightmost characteristic roots
    lambda (`characteristic_roots`; in discrete time ``log(z) / dt``) and
    the delays:

    - dead time ``T_d = min(sum(delays), 5 max(delays))``: the longest
      chain of delays a signal may cross before it acts;
    - the rightmost root not on the imaginary axis (the dominant mode of a
      stable system, the fastest growth of an unstable one) gives
      ``t_m = 7 / |Re lambda|`` (decay or growth by e^7, about 1000, as
      python-control's ``log(1000)``), and at least three periods
      ``3 * 2 pi / |Im lambda|`` when it oscillates;
    - roots on the imaginary axis (within 1e-9 relative): five periods of
      the slowest one; a root at 0 (integrator) doubles t_m (25 s if it is
      the only kind);
    - ``tfinal = max(T_d + t_m, 2 T_d)``, capped at 1e5 smallest delays (the
      integrator's steps are no longer than the smallest delay), with a
      warning when the cap applies; a static system gets 5 s.

    The step is the smallest of t_m / 100, a 25th of the period of the
    dominant or marginal oscillation and a tenth of the smallest delay, and
    the number of points is clipped to [100, 5000] (discrete time: every
    sample, at least 20 and at most 5000).  Unlike python-control's rule,
    the modes are not weighted by their residues: a dominant mode that the
    inputs hardly excite still sets the horizon.  A non-linear system needs
    `tfinal` (then `timepts_num`, default 100, points).
    """
    if timepts_num is not None and (
            isinstance(timepts_num, (bool, np.bool_)) or not isinstance(
                timepts_num, (int, np.integer)) or timepts_num < 2):
        raise ValueError(f"timepts_num must be an integer >= 2, got "
                         f"{timepts_num!r}")
    dsys = _as_delay_system(sys, "default_timepts")
    discrete = dsys.isdtime(strict=True)
    if tfinal is not None:
        tfinal = float(tfinal)
        if not np.isfinite(tfinal) or tfinal <= 0:
            raise ValueError(f"the final time must be finite and > 0, got "
                             f"{tfinal!r}")
        if discrete:
            h = _sample_time(dsys)
            return h * np.arange(int(np.ceil(tfinal / h - 1e-9)) + 1)
        if timepts_num is None and not _is_linear(dsys):
            return np.linspace(0, tfinal, _N_MIN)
    ideal, dt, capped = _ideal_tfinal_and_dt(dsys, "default_timepts")
    if tfinal is None:
        tfinal = ideal
        if capped:
            warnings.warn(f"the automatic horizon of '{dsys.name}' is capped "
                          f"at {tfinal:g} (1e5 smallest delays); give "
                          "timepts for a longer one", UserWarning,
                          stacklevel=3)
    if discrete:
        n = int(np.clip(np.ceil(tfinal / dt) + 1, _N_MIN_DT, _N_MAX))
        return dt * np.arange(n)
    if timepts_num is None:
        timepts_num = int(np.clip(np.ceil(tfinal / dt) + 1, _N_MIN, _N_MAX))
    return np.linspace(0, tfinal, int(timepts_num))


def _timepts(sysdata, T, T_num, func):
    """The time vector: given, or from the final time, or automatic."""
    if T is None or np.ndim(T) == 0:
        if isinstance(sysdata, (list, tuple)):
            # one vector for all: the longest horizon, the most points
            vecs = [default_timepts(sy, T_num, T) for sy in sysdata]
            if all(_as_delay_system(sy, func).isdtime(strict=True)
                   for sy in sysdata):
                return max(vecs, key=lambda v: (v[-1], v.size))
            return np.linspace(0, max(v[-1] for v in vecs),
                               max(v.size for v in vecs))
        return default_timepts(sysdata, T_num, T)
    T = np.asarray(T, dtype=float).reshape(-1)
    if T.size < 2:
        raise ValueError(f"{func}: timepts needs at least two times")
    return T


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
        Times, or the final time as a number; if omitted, chosen by
        `default_timepts` (linear systems only).
    initial_state (or X0) : array_like or float, optional
        x(t0) (default 0).
    input_indices (or input) : int or str, optional
        Only the step on this input (default: one trace per input).
    output_indices (or output) : int or str, optional
        Only this output (default: all).
    timepts_num (or T_num) : int, optional
        Number of points of an automatic time vector.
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
    T = _timepts(sysdata, T, T_num, func)
    if isinstance(sysdata, (list, tuple)):
        return ct.TimeResponseList([step_response(
            s, T, X0, inp, outp, transpose=transpose, return_states=return_x,
            squeeze=squeeze, params=params, history=history, rtol=rtol,
            atol=atol) for s in sysdata])
    sys = _as_delay_system(sysdata, func)
    inp = _index(inp, sys.input_labels, "input", func)
    outp = _index(outp, sys.output_labels, "output", func)
    nu = sys.ninputs if inp is None else 1
    ny = sys.noutputs if outp is None else 1
    yout = np.empty((ny, nu, T.size))
    xout = np.empty((sys.nstates, nu, T.size))
    uout = np.empty((nu, nu, T.size))
    labels, types, success, messages = [], [], True, []
    for i in range(sys.ninputs):
        if inp is not None and i != inp:
            continue
        labels.append(f"From {sys.input_labels[i]}")
        types.append("step")
        U = np.zeros(sys.ninputs)
        U[i] = 1.0
        y, x, u, ok, msg = _run(sys, T, func, inputs=U, initial_state=X0,
                                history=history, params=params,
                                **_tol(rtol, atol))
        success, k = success and ok, (i if inp is None else 0)
        messages.append(msg)
        yout[:, k, :] = y if outp is None else y[outp]
        xout[:, k, :] = x
        uout[:, k, :] = u if inp is None else u[i]
    issiso = sys.issiso() or (inp is not None and outp is not None)
    return ct.TimeResponseData(
        T, yout, xout, uout, issiso=issiso,
        output_labels=sys.output_labels if outp is None
        else sys.output_labels[outp],
        input_labels=sys.input_labels if inp is None
        else sys.input_labels[inp],
        state_labels=sys.state_labels, title="Step response for "
        + sys.name, transpose=transpose, return_x=return_x,
        squeeze=squeeze, sysname=sys.name, params=params,
        trace_labels=labels, trace_types=types, plot_inputs=False,
        success=success, message="; ".join(m for m in messages if m) or None)


def _impulse_parts(sys, i, func):
    """[(shift, x(shift+))]: the impulse on input i as state jumps."""
    lft = _lft_data(sys, who=func)
    name = sys.input_labels[i]
    if np.any(lft.D11[:, i] != 0):
        warnings.warn(f"{func}: '{sys.name}' has direct feedthrough from "
                      f"input '{name}' (D != 0): the infinite impulse at "
                      "t = 0 does not appear in the output.\nResults may be "
                      "meaningless!", UserWarning, stacklevel=3)
    parts = [(0.0, lft.B1[:, i])]
    a = lft.D21[:, i]
    for k in np.flatnonzero(a):
        if np.any(lft.D22[:, k] != 0):
            raise ValueError(
                f"{func}: input '{name}' of '{sys.name}' enters delay "
                f"channel {k}, whose value feeds other channels directly "
                "(D22 != 0): the impulse would circulate through the delay "
                "lines, which impulse_response does not follow; use "
                "step_response and differentiate, or feed the input "
                "through a state")
        if np.any(lft.D12[:, k] != 0):
            warnings.warn(f"{func}: input '{name}' of '{sys.name}' reaches "
                          f"the output through delay channel {k} without a "
                          "state: the impulse at t = "
                          f"{lft.tau[k]:g} does not appear in the output.\n"
                          "Results may be meaningless!", UserWarning,
                          stacklevel=3)
        parts.append((float(lft.tau[k]), a[k] * lft.B2[:, k]))
    return parts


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
        Times, or the final time; if omitted, see `default_timepts`.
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
    directly would circulate through the lines: refused.  Discrete time:
    a pulse of height 1/dt in the first sample, as python-control.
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
        T = _timepts(sysdata, T, T_num, func)
        return ct.TimeResponseList([impulse_response(
            s, T, inp, outp, transpose=transpose, return_states=return_x,
            squeeze=squeeze, rtol=rtol, atol=atol) for s in sysdata])
    sys = _as_delay_system(sysdata, func)
    if not _is_linear(sys):
        raise ValueError(f"{func}: '{sys.name}' has a non-linear core; the "
                         "impulse response needs a linear system (use "
                         "wavecontrol.linearize, or step_response)")
    T = _timepts(sys, T, T_num, func)
    inp = _index(inp, sys.input_labels, "input", func)
    outp = _index(outp, sys.output_labels, "output", func)
    nu = sys.ninputs if inp is None else 1
    ny = sys.noutputs if outp is None else 1
    yout = np.zeros((ny, nu, T.size))
    xout = np.zeros((sys.nstates, nu, T.size))
    uout = np.full((nu, nu, T.size), None)
    discrete = sys.isdtime(strict=True)
    labels, types, success = [], [], True
    tol = _tol(rtol, atol)
    for i in range(sys.ninputs):
        if inp is not None and i != inp:
            continue
        labels.append(f"From {sys.input_labels[i]}")
        types.append("impulse")
        k = i if inp is None else 0
        U = np.zeros((sys.ninputs, T.size))
        if discrete:
            U[i, 0] = 1.0 / _sample_time(sys)
            y, x, _, ok, _ = _run(sys, T, func, inputs=U, **tol)
            success = success and ok
            yout[:, k, :] = y if outp is None else y[outp]
            xout[:, k, :] = x
        else:
            eps = 1e-12 * max(1.0, abs(T[-1] - T[0]))
            for shift, x0 in _impulse_parts(sys, i, func):
                # the jump x0 at t0 + shift, zero state before it
                s = T - T[0] - shift
                on = np.flatnonzero(s >= -eps)
                if on.size == 0:
                    continue
                s_on = np.maximum(s[on], 0.0)
                grid = np.unique(np.concatenate([[0.0], s_on]))
                if grid.size < 2:
                    grid = np.array([0.0, 1.0])
                y, x, _, ok, _ = _run(sys, grid, func, inputs=0,
                                      initial_state=x0, history=0.0, **tol)
                success = success and ok
                idx = np.searchsorted(grid, s_on)
                y = y if outp is None else y[outp:outp + 1]
                yout[:, k, on] += y[:, idx]
                xout[:, k, on] += x[:, idx]
        uout[:, k, :] = U if inp is None else U[i]
    issiso = sys.issiso() or (inp is not None and outp is not None)
    return ct.TimeResponseData(
        T, yout, xout, uout, issiso=issiso,
        output_labels=sys.output_labels if outp is None
        else sys.output_labels[outp],
        input_labels=sys.input_labels if inp is None
        else sys.input_labels[inp],
        state_labels=sys.state_labels, trace_labels=labels,
        trace_types=types, title="Impulse response for " + sys.name,
        sysname=sys.name, plot_inputs=False, transpose=transpose,
        return_x=return_x, squeeze=squeeze, success=success)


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
        Times, or the final time; if omitted, see `default_timepts`.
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
    """
    func = "initial_response"
    T, X0, outp, return_x, T_num = _resolve(
        func, kwargs,
        ("timepts", timepts, None),
        ("initial_state", initial_state, 0.),
        ("output_indices", output_indices, None),
        ("return_states", return_states, False),
        ("timepts_num", timepts_num, None))
    T = _timepts(sysdata, T, T_num, func)
    if isinstance(sysdata, (list, tuple)):
        return ct.TimeResponseList([initial_response(
            s, T, X0, outp, params=params, transpose=transpose,
            return_states=return_x, squeeze=squeeze, history=history,
            rtol=rtol, atol=atol) for s in sysdata])
    sys = _as_delay_system(sysdata, func)
    outp = _index(outp, sys.output_labels, "output", func)
    y, x, _, ok, msg = _run(sys, T, func, inputs=0, initial_state=X0,
                            history=history, params=params,
                            **_tol(rtol, atol))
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

    Returns
    -------
    control.TimeResponseData
        outputs, states and inputs, trace type ``'forced'``, inputs plotted.

    Notes
    -----
    One `simulate` run.  Unlike python-control, the times need not be
    equally spaced in continuous time.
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
            history=history, rtol=rtol, atol=atol) for s in sysdata])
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
    if return_x is None:
        return_x = ct.config.defaults["forced_response.return_x"]
    y, x, u, ok, msg = _run(sys, T, func, inputs=U, initial_state=X0,
                            history=history, params=params,
                            **_tol(rtol, atol))
    return ct.TimeResponseData(
        T, y, x, u, issiso=sys.issiso(), output_labels=sys.output_labels,
        input_labels=sys.input_labels, state_labels=sys.state_labels,
        sysname=sys.name, plot_inputs=True, title="Forced response for "
        + sys.name, trace_types=["forced"], return_x=return_x,
        squeeze=squeeze, transpose=transpose, params=params, success=ok,
        message=msg)


def _dc_gain(sys):
    lft = _lft_data(sys, who="step_info")
    pt = np.array([1.0 if sys.isdtime(strict=True) else 0.0])
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        G = np.asarray(lft.transfer(pt))
    G = G.reshape(sys.noutputs, sys.ninputs)
    out = np.where(np.abs(G.imag) <= 1e-9 * (1 + np.abs(G.real)), G.real,
                   np.nan)
    return np.where(np.isfinite(out), out, np.nan)


def step_info(
        sysdata: Any, timepts: ArrayLike | None = None,
        timepts_num: int | None = None, final_output: ArrayLike | None = None,
        params: dict[str, Any] | None = None,
        SettlingTimeThreshold: float = 0.02,
        RiseTimeLimits: ArrayLike = (0.1, 0.9),
        **kwargs: Any) -> dict[str, float] | list[list[dict[str, float]]]:
    """Step response characteristics (rise time, settling time, overshoot,
    peak, ...) of a delayed system or of step response data.

    Parameters
    ----------
    sysdata : DelaySystem, TimeResponseData, python-control system or array
        A delayed system (its `step_response` is computed), the result of
        `step_response`, or what `control.step_info` takes (delegated).
    timepts (or T) : array_like or float, optional
        For a system, as in `step_response`; required with an array.
    timepts_num (or T_num) : int, optional
        Number of points of an automatic time vector.
    final_output (or yfinal) : scalar or array_like, optional
        Steady-state value(s), (noutputs, ninputs).  Default: for a linear
        delayed system its DC gain G(0); for response data or a non-linear
        system the last value.
    params : dict, optional
        Parameter values for a non-linear core.
    SettlingTimeThreshold : float, optional
        Settling band (default 0.02).
    RiseTimeLimits : tuple, optional
        Lower and upper fractions for the rise time (default (0.1, 0.9)).

    Returns
    -------
    dict or list of list of dict
        As `control.step_info`: keys 'RiseTime', 'SettlingTime',
        'SettlingMin', 'SettlingMax', 'Overshoot', 'Undershoot', 'Peak',
        'PeakTime', 'SteadyStateValue'; ``S[i][j]`` from input j to output
        i for a MIMO system.

    Notes
    -----
    The figures are `control.step_info`'s own, computed pair by pair on the
    sampled response, so they are as fine as `timepts` (no interpolation
    between the samples).  With the automatic horizon an unstable or
    unsettled response gives NaN settling figures, as python-control.
    A final value of exactly 0 cannot be given (python-control then takes
    the last value).
    """
    T, T_num, yfinal = _resolve(
        "step_info", kwargs,
        ("timepts", timepts, None),
        ("timepts_num", timepts_num, None),
        ("final_output", final_output, None))
    opts = dict(SettlingTimeThreshold=SettlingTimeThreshold,
                RiseTimeLimits=RiseTimeLimits)
    if isinstance(sysdata, ct.TimeResponseData):
        if T is not None:
            raise ValueError("step_info: timepts cannot be given with "
                             "response data (it has its own times)")
        T, Y = sysdata.t, np.asarray(sysdata.y, float)
        Y = Y[:, None, :] if Y.ndim == 2 else Y
        siso = bool(sysdata.issiso)
        last = Y[:, :, -1]
    elif isinstance(sysdata, DelaySystem):
        resp = step_response(sysdata, T, timepts_num=T_num, squeeze=False,
                             params=params)
        T, Y = resp.t, resp.y
        siso = sysdata.issiso()
        # (timed channels: no DC gain; the last value, as for a
        # non-linear core)
        last = _dc_gain(sysdata) if _is_linear(sysdata) and getattr(
            sysdata, "timing", None) is None else Y[:, :, -1]
    elif isinstance(sysdata, ct.InputOutputSystem):
        return ct.step_info(sysdata, T, timepts_num=T_num,
                            final_output=yfinal, params=params, **opts)
    else:
        return ct.step_info(sysdata, T, final_output=yfinal, **opts)
    ny, nu = Y.shape[:2]
    if yfinal is None:
        Yf = last
    else:
        Yf = np.asarray(yfinal, dtype=float)
        Yf = np.full((ny, nu), float(Yf)) if Yf.ndim == 0 else Yf
        if Yf.shape != (ny, nu):
            raise ValueError(f"step_info: final_output has shape "
                             f"{Yf.shape}; the response has {ny} outputs "
                             f"and {nu} traces, so it needs ({ny}, {nu})")
    out = [[ct.step_info(Y[i, j], T, final_output=float(Yf[i, j]), **opts)
            for j in range(nu)] for i in range(ny)]
    return out[0][0] if siso and ny == nu == 1 else out
