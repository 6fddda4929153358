"""Step response figures of delayed systems (`step_info`, python-control's
signature): on the dense output of the automatic horizon, or on given
samples, with its arguments checked."""

from __future__ import annotations

from typing import Any
from numpy.typing import ArrayLike

import numpy as np
import control as ct

from ..core.delaysys import DelaySystem
from .horizon import REL_BAND, zero_delay_gain
from .responses import _resolve, _timepts
from .traces import _step_traces

__all__ = ["step_info"]


def _info_options(thr, limits, func="step_info"):
    """SettlingTimeThreshold and RiseTimeLimits checked: a fraction in
    (0, 1), and two fractions 0 <= low < high <= 1."""
    if isinstance(thr, (bool, np.bool_)) or not isinstance(
            thr, (int, float, np.integer, np.floating)):
        raise TypeError(f"{func}: SettlingTimeThreshold must be a number "
                        f"(a fraction such as 0.02 for a 2% band), got "
                        f"{thr!r}")
    thr = float(thr)
    if not (0.0 < thr < 1.0):
        raise ValueError(f"{func}: SettlingTimeThreshold must be a fraction "
                         f"strictly between 0 and 1 (0.02 is a 2% band), got "
                         f"{thr!r}")
    try:
        lim = np.asarray(limits, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{func}: RiseTimeLimits must be two numbers (low, "
                        f"high), e.g. (0.1, 0.9); got {limits!r}") from None
    if lim.shape != (2,):
        raise ValueError(f"{func}: RiseTimeLimits must be two numbers (low, "
                         f"high), e.g. (0.1, 0.9); got {lim.size} values "
                         f"{limits!r}")
    lo, hi = float(lim[0]), float(lim[1])
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo <= 1.0
            and 0.0 <= hi <= 1.0):
        raise ValueError(f"{func}: RiseTimeLimits must be fractions in "
                         f"[0, 1], e.g. (0.1, 0.9); got {limits!r}")
    if lo >= hi:
        raise ValueError(f"{func}: RiseTimeLimits must be (low, high) with "
                         f"low < high; got {limits!r} (reversed? give "
                         f"({hi:g}, {lo:g}))" if lo > hi else
                         f"{func}: RiseTimeLimits must be (low, high) with "
                         f"low < high; got {limits!r}")
    return thr, (lo, hi)


class DCGains:
    """Exact DC gains (ny, nu) given as step_info's final_output by the
    layers above (an ensemble's members' own): unlike a user's
    final_output, zeros are taken (their figures are those of a zero
    final value, as for the gains step_info finds itself)."""

    def __init__(self, G) -> None:
        self.G = np.asarray(G, dtype=float)

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        return self.G if dtype is None else self.G.astype(dtype)


def _final_given(yfinal, ny, nu):
    """final_output as (ny, nu), finite and non-zero, or None."""
    if yfinal is None:
        return None
    if isinstance(yfinal, DCGains):
        if yfinal.G.shape != (ny, nu):
            raise ValueError(f"step_info: {yfinal.G.shape} DC gains for "
                             f"{ny} outputs and {nu} traces")
        return yfinal.G
    try:
        Yf = None if isinstance(yfinal, str) else np.asarray(yfinal,
                                                             dtype=float)
    except (TypeError, ValueError):
        Yf = None
    if Yf is None:
        raise TypeError(f"step_info: final_output must be a number or an "
                        f"array of numbers; got {yfinal!r}")
    if ny is None:                      # any shape (python-control's data)
        ny, nu = np.atleast_2d(Yf).shape
        Yf = np.atleast_2d(Yf)
    Yf = np.full((ny, nu), float(Yf)) if Yf.ndim == 0 else Yf
    if Yf.shape != (ny, nu):
        raise ValueError(f"step_info: final_output has shape "
                         f"{Yf.shape}; the response has {ny} outputs "
                         f"and {nu} traces, so it needs ({ny}, {nu})")
    if not np.all(np.isfinite(Yf)):
        raise ValueError(f"step_info: final_output must be finite; got "
                         f"{yfinal!r} (omit it to use the DC gain, or the "
                         "last value of response data)")
    if np.any(Yf == 0):
        raise ValueError("step_info: final_output must be non-zero (the "
                         "figures are fractions of it); omit it to use the "
                         "DC gain, or the last value of response data")
    return Yf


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
        A delayed system (its `step_response` is computed), a linear
        python-control system (taken as a delayed system without delays,
        so that adding a delay only shifts its figures), the result of
        `step_response`, or what else `control.step_info` takes (a
        non-linear system, an array: delegated).
    timepts (or T) : array_like or float, optional
        For a system, as in `step_response` (default: its automatic
        horizon); required with an array.
    timepts_num (or T_num) : int, optional
        Number of points of an automatic time vector.
    final_output (or yfinal) : scalar or array_like, optional
        Steady-state value(s), (noutputs, ninputs), finite and non-zero.
        Default: for a linear delayed system its DC gain (delays set to
        zero, exact); otherwise the response's settled value (response
        data: its last value).
    params : dict, optional
        Parameter values for a non-linear core.
    SettlingTimeThreshold : float, optional
        Settling band, a fraction in (0, 1) (default 0.02).
    RiseTimeLimits : tuple, optional
        Lower and upper fractions for the rise time, 0 <= low < high <= 1
        (default (0.1, 0.9)).

    Returns
    -------
    dict or list of list of dict
        As `control.step_info`: keys 'RiseTime', 'SettlingTime',
        'SettlingMin', 'SettlingMax', 'Overshoot', 'Undershoot', 'Peak',
        'PeakTime', 'SteadyStateValue'; ``S[i][j]`` from input j to output
        i for a MIMO system.

    Raises
    ------
    ValueError, TypeError
        For a threshold outside (0, 1) or NaN, rise-time limits that are
        not two increasing fractions, and a final value that is NaN,
        infinite, zero or of the wrong shape (python-control returns NaN,
        0 or negative times for these).

    Notes
    -----
    For a system on the automatic horizon or a final time, the figures
    are those of `control.step_info` computed on the integrator's dense
    output (32 points per step), with the rise and settling crossings
    interpolated between them: accurate to the integration tolerance,
    not to an output grid.  With a time vector (or response data) they
    are `control.step_info`'s own on those samples.  A response that did
    not settle has the settling figures of what was computed (and a
    warning from `step_response`); an unknown final value (no DC gain,
    not settled) gives NaN figures, as python-control for an infinite
    one.  A final value of zero (a derivative action, a washout) leaves
    only the peak defined: 'Peak' and 'PeakTime', the others NaN.  The
    peak is the first sample within 1e-12 of the maximum (a flat top is
    reached where it starts: a pure delay peaks when the step arrives),
    refined on a smooth top by the parabola through three samples; an
    overshoot within 1e-12 of the final value is 0.
    """
    T, T_num, yfinal = _resolve(
        "step_info", kwargs,
        ("timepts", timepts, None),
        ("timepts_num", timepts_num, None),
        ("final_output", final_output, None))
    thr, limits = _info_options(SettlingTimeThreshold, RiseTimeLimits)
    opts = dict(SettlingTimeThreshold=thr, RiseTimeLimits=limits)
    if isinstance(sysdata, ct.TimeResponseData):
        if T is not None:
            raise ValueError("step_info: timepts cannot be given with "
                             "response data (it has its own times)")
        T, Y = sysdata.t, np.asarray(sysdata.y, float)
        Y = Y[:, None, :] if Y.ndim == 2 else Y
        siso = bool(sysdata.issiso)
        Yf = _final_given(yfinal, *Y.shape[:2])
        Yf = Y[:, :, -1] if Yf is None else Yf
        out = [[ct.step_info(Y[i, j], T, final_output=float(Yf[i, j]),
                             **opts) for j in range(Y.shape[1])]
               for i in range(Y.shape[0])]
    elif isinstance(sysdata, DelaySystem):
        out = _system_info(sysdata, T, T_num, yfinal, params, thr, limits)
        siso = sysdata.issiso()
    elif isinstance(sysdata, ct.LTI) and _delay_free(sysdata) is not None:
        # a delay-free linear system takes the same path as a delayed one
        # (the automatic horizon and the dense output), so that adding a
        # delay only shifts the figures
        dsys = _delay_free(sysdata)
        out = _system_info(dsys, T, T_num, yfinal, params, thr, limits)
        siso = dsys.issiso()
    elif isinstance(sysdata, ct.InputOutputSystem):
        if yfinal is not None:
            _final_given(yfinal, sysdata.noutputs, sysdata.ninputs)
        return ct.step_info(sysdata, T, timepts_num=T_num,
                            final_output=yfinal, params=params, **opts)
    else:
        if yfinal is not None:
            _final_given(yfinal, None, None)
        return ct.step_info(sysdata, T, final_output=yfinal, **opts)
    return out[0][0] if siso and len(out) == len(out[0]) == 1 else out


def _delay_free(sys):
    """A linear python-control system as a DelaySystem without channels
    (None where it has no state-space form, e.g. a MIMO transfer function
    without slycot)."""
    try:
        return DelaySystem(ct.ss(sys), [])
    except (ValueError, TypeError, ct.ControlMIMONotImplemented,
            ImportError):           # python-control's conversion errors
        return None


def _zero_final_info(t, y):
    """The figures of a response whose final value is 0: only the peak is
    defined (the others are relative to the final value)."""
    nan = float("nan")
    peak, when = _peak(t, y)
    return dict(RiseTime=nan, SettlingTime=nan, SettlingMin=nan,
                SettlingMax=nan, Overshoot=nan, Undershoot=nan,
                Peak=peak, PeakTime=when, SteadyStateValue=0.0)


def _peak(t, y):
    """(max |y|, its time) of a finely sampled response: the first sample
    within rounding (1e-12 relative) of the maximum, so that a flat top is
    reached where it starts; on a smooth top (both neighbours within 1 %
    and the samples distinct) refined by the parabola through the three
    samples."""
    a = np.abs(np.asarray(y, float))
    top = a.max()
    k = int(np.argmax(a >= top * (1 - 1e-12)))
    if 0 < k < a.size - 1 and t[k - 1] < t[k] < t[k + 1] and \
            min(a[k - 1], a[k + 1]) >= 0.99 * a[k]:
        t0, t1, t2 = t[k - 1], t[k], t[k + 1]
        a0, a1, a2 = a[k - 1], a[k], a[k + 1]
        # the vertex of the interpolating parabola (divided differences)
        d1, d2 = (a1 - a0) / (t1 - t0), (a2 - a1) / (t2 - t1)
        c = (d2 - d1) / (t2 - t0)
        if c < 0:
            tv = 0.5 * (t0 + t1) - d1 / (2 * c)
            if t0 <= tv <= t2:
                av = a0 + d1 * (tv - t0) + c * (tv - t0) * (tv - t1)
                if av >= a1:
                    return float(av), float(tv)
    return float(a[k]), float(t[k])


def _system_info(sys, T, T_num, yfinal, params, thr, limits):
    """step_info of a DelaySystem: on the dense output of the automatic
    horizon (or a final time), or on the samples of a given T."""
    func = "step_info"
    spec = _timepts(sys, T, T_num, func, sys.ninputs)
    rel = min(REL_BAND, thr / 10)
    t, Y, _, _, _, _, _, runs = _step_traces(sys, spec, 0.0, None, None,
                                             params, None, None, None, func,
                                             rel=rel)
    return traces_info(sys, Y, runs, spec, yfinal, thr, limits, t)


def traces_info(sys, Y, runs, spec, yfinal, thr, limits, t):
    """`_system_info`'s figures of step traces Y (ny, nu, len t): on the
    records of the `runs` (the automatic horizon or a final time `spec`),
    or (`runs` None) on the samples t."""
    ny, nu = Y.shape[:2]
    Yf = _final_given(yfinal, ny, nu)
    if Yf is None:
        G0, _ = zero_delay_gain(sys)
        Yf = G0.copy()
        for j in range(nu):
            unknown = ~np.isfinite(Yf[:, j])
            last = Y[:, j, -1].copy()
            if runs is not None and spec.final is None:
                kinds = runs[j].kinds or ["pending"] * ny
                last[[k != "settled" for k in kinds]] = np.nan
            Yf[unknown, j] = last[unknown]
    out = []
    for i in range(ny):
        row = []
        for j in range(nu):
            if runs is None or runs[j].record is None:
                # given times, or a discrete-time run: the samples
                if Yf[i, j] == 0:
                    row.append(_zero_final_info(t, Y[i, j]))
                    continue
                row.append(ct.step_info(Y[i, j], t, final_output=float(
                    Yf[i, j]), SettlingTimeThreshold=thr,
                    RiseTimeLimits=limits))
                continue
            tf, yf = runs[j].record.fine()
            row.append(dense_step_info(tf, yf[i], float(Yf[i, j]), thr,
                                       limits))
        out.append(row)
    return out


def dense_step_info(t: np.ndarray, y: np.ndarray, yfinal: float,
                    threshold: float, limits) -> dict[str, float]:
    """`control.step_info`'s figures of one response (t, y) sampled
    finely (times may repeat at jumps), with the rise and settling
    crossings interpolated linearly between the samples."""
    nan = float("nan")
    out = dict(RiseTime=nan, SettlingTime=nan, SettlingMin=nan,
               SettlingMax=nan, Overshoot=nan, Undershoot=nan, Peak=np.inf,
               PeakTime=np.inf, SteadyStateValue=nan)
    if yfinal == 0:
        return _zero_final_info(t, y)
    if not np.isfinite(yfinal):
        return out
    sg = np.sign(yfinal)

    def crossing(level):
        f = sg * (y - level * yfinal)
        j = int(np.argmax(f >= 0))
        if f[j] < 0:
            return None, nan
        if j == 0 or t[j] == t[j - 1]:
            return j, float(t[j])
        return j, float(t[j - 1] + (t[j] - t[j - 1]) * (-f[j - 1]) /
                        (f[j] - f[j - 1]))
    jl, tl = crossing(limits[0])
    ju, tu = crossing(limits[1])
    if jl is not None and ju is not None:
        out["RiseTime"] = tu - tl
    g = np.abs(y / yfinal - 1) - threshold
    outside = np.flatnonzero(g >= 0)
    if outside.size == 0:
        out["SettlingTime"] = float(t[0])
    elif outside[-1] + 1 < t.size:
        j = outside[-1] + 1
        ta, tb = t[j - 1], t[j]
        out["SettlingTime"] = float(tb if tb == ta else ta + (tb - ta) * g[
            j - 1] / (g[j - 1] - g[j]))
    if ju is not None:
        # after the upper crossing, which is itself at limits[1] * yfinal
        at = limits[1] * yfinal
        out["SettlingMin"] = float(min(y[ju:].min(), yfinal, at))
        out["SettlingMax"] = float(max(y[ju:].max(), yfinal, at))
    y_os = (sg * y).max()
    dy = abs(y_os) - abs(yfinal)
    # (a flat top within rounding of the final value is no overshoot)
    out["Overshoot"] = float(abs(100 * dy / yfinal)) \
        if dy > 1e-12 * abs(yfinal) else 0.0
    y_us = y[np.argmin(sg * y)]
    out["Undershoot"] = float(-100 * y_us / yfinal) if sg * y_us < 0 \
        else 0.0
    out["Peak"], out["PeakTime"] = _peak(t, y)
    out["SteadyStateValue"] = float(yfinal)
    return out
