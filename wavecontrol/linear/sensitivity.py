"""Loop sensitivities of delayed loops: the gang of four
(`gangof4_response`, `gangof4_plot`, python-control's) and the
sensitivity peaks Ms and Mt (`sensitivity`, with `Sensitivity`).

Everything is exact in the delays: the gang of four is evaluated from the
exact responses of the process and the controller at each frequency, and
S and T are the closed loops built by the exact block algebra, whose
peaks come from `norms.linfnorm` (with a bracket).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
import control as ct
from numpy.typing import ArrayLike

from ..core.delaysys import feedback
from .lft import _LFTSystem, _lft_data, _check_kwargs, _timebase
from .frequency import (_check_limits, _check_omega, _default_limits,
                        frequency_response)
from .norms import (SystemNorm, _TIMEOUT, _MAX_POINTS, _check_norm_args,
                    linfnorm)
from .count import count_roots
from ..core.arrays import positive_int
from .system import LinearDelaySystem

__all__ = ["gangof4_response", "gangof4_plot", "sensitivity",
           "Sensitivity"]


#: the most points of gangof4_response's default grid (each costs one
#: evaluation of both systems, and 4 complex entries of the result)
MAX_OMEGA_NUM = 10 ** 6


def _linear_lft(sys, what, func):
    """`_lft_data` of a linear system; a non-linear one is refused naming
    `wavecontrol.linearize` (these functions take no operating point)."""
    try:
        return _lft_data(sys, who=what)
    except ValueError as err:
        if "operating point" not in str(err):
            raise
        raise ValueError(
            f"{func}: {what} is non-linear; linearise it first, "
            "wavecontrol.linearize(sys, xeq, ueq), and pass the "
            "linearisation") from None


def _siso(sys, what, func):
    lft = _linear_lft(sys, what, func)
    if lft.nu != 1 or lft.ny != 1:
        raise ct.ControlMIMONotImplemented(
            f"{func}: {what} must be SISO, got {lft.ny} outputs x {lft.nu} "
            "inputs (the gang of four is defined for SISO loops here, as "
            "in python-control); select a channel, e.g. sys[0, 0]")
    return lft


def _gangof4_omega(lP, lC, omega, omega_limits, omega_num, Hz, dt):
    func = "gangof4_response"
    if omega is not None and np.ndim(omega) == 1 and len(omega) == 2 \
            and omega_limits is None:
        omega_limits, omega = omega, None      # python-control's reading
    if omega is not None:
        if omega_limits is not None or omega_num is not None:
            raise ValueError(f"{func}: give either omega or omega_limits/"
                             "omega_num, not both")
        return np.sort(_check_omega(omega, dt, func))
    if omega_limits is None:
        lims = np.array([_default_limits(x) for x in (lP, lC)])
        lim = np.array([lims[:, 0].min(), lims[:, 1].max()])
        if dt:
            lim[1] = min(lim[1], np.pi / dt)
    else:
        lim = _check_limits(omega_limits, dt, func)
        if Hz:
            lim = 2 * np.pi * lim
    num = 1000 if omega_num is None else positive_int(
        omega_num, f"{func}: omega_num", minimum=2)
    if num > MAX_OMEGA_NUM:
        raise ValueError(f"{func}: omega_num={num} points is more than "
                         f"{MAX_OMEGA_NUM:.0e}; give fewer (the default is "
                         "1000) or the frequencies themselves, omega=")
    lo = lim[0] if lim[0] > 0 else lim[1] * 1e-12
    return np.logspace(np.log10(lo), np.log10(lim[1]), num)


def gangof4_response(P: Any, C: Any, omega: ArrayLike | None = None,
                     omega_limits: ArrayLike | None = None,
                     omega_num: int | None = None,
                     Hz: bool = False) -> ct.FrequencyResponseData:
    """Exact frequency response of the gang of four of a delayed loop.

    The 2x2 response ``[[T, PS], [CS, S]]`` of the negative unity
    feedback loop of the process `P` and the controller `C`, with
    ``L = P C``, ``S = 1 / (1 + L)``, ``T = L S``: python-control's
    `control.gangof4_response`, exact in the delays.

    Parameters
    ----------
    P, C : LinearDelaySystem, DelaySystem or python-control LTI
        SISO process and controller (same timebase); a non-linear system
        must be linearised first (`wavecontrol.linearize`).
    omega : array_like, optional
        Frequencies (rad/s).  Two values are read as `omega_limits`, as
        python-control does.
    omega_limits : (float, float), optional
        Range of the default grid (rad/s; Hz if `Hz`).
    omega_num : int, optional
        Number of points of the default grid (default 1000).
    Hz : bool, optional
        `omega_limits` in Hz (frequencies are returned in rad/s).

    Returns
    -------
    control.FrequencyResponseData
        Inputs ``'r', 'd'``, outputs ``'y', 'u'``; ``response[0, 0]`` is
        T, ``[0, 1]`` PS, ``[1, 0]`` CS, ``[1, 1]`` S.  ``.plot()``
        draws the four magnitudes.

    Raises
    ------
    control.ControlMIMONotImplemented
        `P` or `C` not SISO.
    ValueError
        Different timebases, bad frequencies.

    Notes
    -----
    Where ``1 + L(j w) = 0`` (a closed-loop root on the axis) the
    entries are infinite.  The default grid spans the characteristic
    frequencies of P and C (core eigenvalues, inverse delays) by a
    decade; it does not follow the delay phase, so sharp peaks of S
    between its points can be missed: `sensitivity` gives the exact
    peaks.  The response says nothing of stability: check
    ``wavecontrol.sensitivity(P * C).stable``.
    """
    if not isinstance(Hz, (bool, np.bool_)):
        raise TypeError(f"gangof4_response: Hz must be True or False; got "
                        f"{Hz!r}")
    lP = _siso(P, "P", "gangof4_response")
    lC = _siso(C, "C", "gangof4_response")
    if _timebase(lP.dt) != _timebase(lC.dt):
        raise ValueError(f"gangof4_response: P (dt={lP.dt}) and C "
                         f"(dt={lC.dt}) have different timebases; "
                         "discretise one of them")
    dt = _timebase(lP.dt)
    w = _gangof4_omega(lP, lC, omega, omega_limits, omega_num, Hz, dt)
    Pw = frequency_response(P, w).complex.reshape(-1)
    Cw = frequency_response(C, w).complex.reshape(-1)
    with np.errstate(all="ignore"):
        S = 1.0 / (1.0 + Pw * Cw)
        data = np.empty((2, 2, w.size), dtype=complex)
        data[0, 0] = Pw * Cw * S
        data[0, 1] = Pw * S
        data[1, 0] = Cw * S
        data[1, 1] = S
    data[~np.isfinite(data)] = np.inf
    pname, cname = getattr(P, "name", "P"), getattr(C, "name", "C")
    return ct.FrequencyResponseData(
        data, w, dt=dt if dt else 0, outputs=["y", "u"],
        inputs=["r", "d"], title=f"Gang of Four for P={pname}, C={cname}",
        sysname=f"P={pname}, C={cname}", plot_phase=False)


def gangof4_plot(P: Any, C: Any, omega: ArrayLike | None = None,
                 omega_limits: ArrayLike | None = None,
                 omega_num: int | None = None, Hz: bool = False,
                 **kwargs: Any) -> Any:
    """Plot the exact gang of four of a delayed loop.

    Parameters
    ----------
    P, C, omega, omega_limits, omega_num, Hz
        As `gangof4_response`.
    **kwargs
        Passed to the plot of the response
        (`control.FrequencyResponseData.plot`).

    Returns
    -------
    control.ControlPlot
    """
    return gangof4_response(P, C, omega, omega_limits, omega_num,
                            Hz).plot(**kwargs)


@dataclass(repr=False)
class Sensitivity:
    """Sensitivity and complementary sensitivity of a loop, with peaks.

    Attributes
    ----------
    S, T : LinearDelaySystem
        ``S = 1 / (1 + L)`` and ``T = L / (1 + L)``, exact.
    Ms, Mt : float
        Peaks over frequency of ``|S(j w)|`` and ``|T(j w)|`` (the
        attained values of `Ms_norm`, `Mt_norm`).
    wMs, wMt : float
        Their frequencies (rad/s).
    Ms_norm, Mt_norm : SystemNorm
        The norms with their brackets.
    stable : bool or None
        Whether the closed loop is stable (`wavecontrol.count_roots` on
        its realisation); None if the count did not finish.  For an
        unstable loop Ms and Mt are still the peaks of the responses,
        not robustness margins (the H-infinity norms are inf).
    complete : bool
        Both brackets met their tolerance and stability was decided.
    reason : str
        Why `complete` is False; empty otherwise.
    """
    S: Any
    T: Any
    Ms: float
    wMs: float
    Mt: float
    wMt: float
    Ms_norm: SystemNorm
    Mt_norm: SystemNorm
    stable: Optional[bool]
    complete: bool = True
    reason: str = ""

    @property
    def stability_margin(self) -> float:
        """``1 / Ms``: the smallest distance of the Nyquist curve to -1."""
        return 1.0 / self.Ms if self.Ms > 0 else math.inf

    def __repr__(self) -> str:
        st = "unknown" if self.stable is None else str(self.stable)
        out = (f"Sensitivity(\n"
               f"  Ms = {self.Ms:.8g} at omega = {self.wMs:.6g} rad/s "
               f"(bracket [{self.Ms_norm.lower:.10g}, "
               f"{self.Ms_norm.upper:.10g}])\n"
               f"  Mt = {self.Mt:.8g} at omega = {self.wMt:.6g} rad/s "
               f"(bracket [{self.Mt_norm.lower:.10g}, "
               f"{self.Mt_norm.upper:.10g}])\n"
               f"  1/Ms = {self.stability_margin:.6g} (distance to -1)\n"
               f"  closed loop stable = {st}")
        if self.stable is False:
            out += ("\n  (unstable: Ms, Mt are response peaks, not "
                    "margins)")
        if not self.complete:
            out += f"\n  INCOMPLETE: {self.reason}"
        return out + ")"


def sensitivity(L: Any, *, tol: float = 1e-8,
                timeout: Optional[float] = _TIMEOUT,
                max_points: int = _MAX_POINTS, **kwargs: Any) -> Sensitivity:
    """Sensitivity functions of a SISO loop and their peaks Ms and Mt.

    Parameters
    ----------
    L : LinearDelaySystem, DelaySystem or python-control LTI
        The SISO loop transfer function (negative unity feedback), e.g.
        ``P * C``; a linear core is needed (`wavecontrol.linearize`).
    tol : float, optional
        Relative width of the brackets of Ms and Mt (default 1e-8).
    timeout : float or None, optional
        Time budget (s) of each of the two norms and of the stability
        count (default 10; None: no limit).
    max_points : int, optional
        Largest number of evaluations per norm (default 200000).

    Returns
    -------
    Sensitivity
        `S`, `T`, `Ms`, `wMs`, `Mt`, `wMt`, `stable`, the brackets.

    Raises
    ------
    ValueError
        `L` not SISO, an ill-posed loop (``1 + L(inf) = 0``), bad
        budgets.

    Notes
    -----
    S and T are built by `wavecontrol.feedback` (exact, delays kept as
    channels); their peaks are `wavecontrol.linfnorm` (see its Notes for
    what the bracket rests on).  The peaks are taken over all
    frequencies; whether the loop is stable is a separate verdict
    (`stable`), as the peak of an unstable loop's response is finite.
    """
    _check_kwargs(kwargs, "sensitivity")
    tol, timeout, max_points = _check_norm_args(tol, timeout, max_points,
                                                "sensitivity")
    lft = _linear_lft(L, "L", "sensitivity")
    if lft.nu != 1 or lft.ny != 1:
        raise ValueError(f"sensitivity: L must be SISO (the loop transfer "
                         f"function), got {lft.ny} outputs x {lft.nu} "
                         "inputs; close the other loops first")
    if not isinstance(L, _LFTSystem):
        if isinstance(L, (ct.StateSpace, ct.TransferFunction)):
            L = LinearDelaySystem.from_lti(L)
        elif not isinstance(getattr(L, "core", None), ct.StateSpace):
            raise ValueError("sensitivity: L has a non-linear core; "
                             "linearise it first (wavecontrol.linearize)")
    if abs(1 + lft.D11[0, 0]) < 1e-12:
        raise ValueError("sensitivity: the loop is ill-posed (1 + L(inf) "
                         "= 0: its feedthrough is -1)")
    S = feedback(1, L)
    T = feedback(L, 1)
    nS = linfnorm(S, tol, timeout=timeout, max_points=max_points)
    nT = linfnorm(T, tol, timeout=timeout, max_points=max_points)
    rc = count_roots(S, timeout=timeout, progress=False)
    stable = {"stable": True, "unstable": False, "marginal": False}.get(
        rc.verdict)
    reasons = [f"Ms: {nS.reason}" if not nS.complete else "",
               f"Mt: {nT.reason}" if not nT.complete else "",
               "stability undecided: " + rc.reason if stable is None
               else ""]
    reason = "; ".join(r for r in reasons if r)
    return Sensitivity(S=S, T=T, Ms=nS.peak, wMs=nS.frequency, Mt=nT.peak,
                       wMt=nT.frequency, Ms_norm=nS, Mt_norm=nT,
                       stable=stable, complete=not reason, reason=reason)
