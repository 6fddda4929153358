"""Exact frequency response of delayed systems (the loop margins built on
it are in `loop_margin`).

The frequency response of the LFT is evaluated exactly (no Padé):

    G(s) = P11(s) + P12(s) (diag(e^{s tau}) - P22(s))^{-1} P21(s)

with ``P`` the delay-free core and ``s = j omega`` (``z = e^{j omega dt}``
and ``diag(z^tau)`` in discrete time).  Results are python-control
`FrequencyResponseData`, so `control.bode_plot`, `control.nyquist_plot`
and friends take them.
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from dataclasses import replace
from typing import Any

import numpy as np
import control as ct

from .lft import _LFT, _lft_data, _check_kwargs

__all__ = ["frequency_response"]


# ---------------------------------------------------------------------------
# frequency grids
# ---------------------------------------------------------------------------

def _features(lft: _LFT):
    """Characteristic frequencies: core eigenvalue moduli and 1/tau."""
    ev = np.linalg.eigvals(lft.A) if lft.n else np.zeros(0, complex)
    return _feature_values(ev, lft.tau, lft.dt)


def _s_poles(ev, dt):
    """Core eigenvalues `ev` as continuous-time poles: themselves, or
    log z / dt in discrete time (poles at z = 0, delay states, are not
    finite there)."""
    ev = np.asarray(ev).astype(complex)
    if dt and ev.size:
        with np.errstate(divide="ignore", invalid="ignore"):
            ev = np.log(ev) / dt
    return ev


def _feature_values(ev, tau, dt):
    """`_features` from the core eigenvalues ``ev`` and the delays."""
    feats = []
    if ev.size:
        ev = _s_poles(ev, dt)
        feats += [abs(e) for e in ev if np.isfinite(e) and abs(e) > 1e-12]
    tau = tau[tau > 0]
    if tau.size:
        scale = dt if dt else 1.0
        feats += list(1.0 / (tau * scale))
    return np.array(feats)


def _feature_range(ev, tau, dt):
    """The smallest and largest `_feature_values` of each of a stack of
    systems (``ev (P, n)``, ``tau (P, m)``), nan for a system without
    any: the same moduli (``hypot``, as ``abs`` of one complex number;
    numpy's vectorised complex ``abs`` may differ in the last bit)."""
    ev = _s_poles(ev, dt)
    mag = np.hypot(ev.real, ev.imag)
    keep = np.isfinite(ev) & (mag > 1e-12)
    with np.errstate(divide="ignore"):
        inv = 1.0 / (tau * (dt if dt else 1.0))
    f = np.concatenate([np.where(keep, mag, np.nan),
                        np.where(tau > 0, inv, np.nan)], axis=1)
    none = np.isnan(f)
    has = ~np.all(none, axis=1)
    lo = np.min(np.where(none, np.inf, f), axis=1, initial=np.inf)
    hi = np.max(np.where(none, -np.inf, f), axis=1, initial=-np.inf)
    return np.where(has, lo, np.nan), np.where(has, hi, np.nan)


def _check_limits(omega_limits, dt, func):
    try:
        lim = np.asarray(omega_limits, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError(f"{func}: omega_limits must be a pair of "
                        "frequencies (rad/s)") from None
    if lim.size != 2 or not np.all(np.isfinite(lim)) or lim[0] < 0 \
            or lim[1] <= lim[0]:
        raise ValueError(f"{func}: omega_limits must be (wmin, wmax) with "
                         f"0 <= wmin < wmax finite, got {omega_limits!r}")
    if dt and lim[1] > np.pi / dt * (1 + 1e-12):
        raise ValueError(f"{func}: omega_limits[1] = {lim[1]} is above the "
                         f"Nyquist frequency pi/dt = {np.pi / dt}")
    return lim


def _default_limits(lft: _LFT):
    return _limits_from(_features(lft), lft.dt)


def _limits_from(f, dt):
    """The default band from the characteristic frequencies `f`."""
    if f.size:
        lo = 10.0 ** (np.floor(np.log10(f.min())) - 1)
        hi = 10.0 ** (np.ceil(np.log10(f.max())) + 1)
    else:
        lo, hi = 0.1, 10.0
    if dt:
        hi = np.pi / dt
        lo = min(lo, hi / 100)
    return np.array([lo, hi])


def _check_omega(omega, dt, func):
    try:
        w = np.asarray(omega, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError(f"{func}: omega must be an array of frequencies "
                        "(rad/s)") from None
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ValueError(f"{func}: omega must be non-empty, finite and "
                         "non-negative (rad/s)")
    if dt and np.any(w > np.pi / dt * (1 + 1e-12)):
        raise ValueError(f"{func}: omega has frequencies above the Nyquist "
                         f"frequency pi/dt = {np.pi / dt}")
    return w


def _point(lft: _LFT, omega):
    """Evaluation points s = j omega or z = e^{j omega dt}."""
    omega = np.asarray(omega, dtype=float)
    if lft.dt:
        return np.exp(1j * omega * lft.dt)
    return 1j * omega


# ---------------------------------------------------------------------------
# frequency_response
# ---------------------------------------------------------------------------

def frequency_response(sys: Any, omega: ArrayLike | None = None, *,
                       omega_limits: ArrayLike | None = None,
                       omega_num: int | None = None, Hz: bool | None = None,
                       squeeze: bool | None = None,
                       xeq: ArrayLike | None = None,
                       ueq: ArrayLike | None = None,
                       params: dict[str, Any] | None = None,
                       name: str | None = None,
                       **kwargs: Any) -> ct.FrequencyResponseData:
    """Exact frequency response of a delayed (or plain) linear system.

    Parameters
    ----------
    sys : LinearDelaySystem, DelaySystem, python-control LTI, or list
        A `DelaySystem` with a non-linear core needs `xeq` (and `ueq`).
        A list gives a `control.FrequencyResponseList`.
    omega : array_like, optional
        Frequencies in rad/s.  Default: `omega_num` log-spaced points in
        `omega_limits`.
    omega_limits : (float, float), optional
        Range of the default grid (rad/s), used as given.  Default: one
        decade beyond the core's eigenvalue moduli and the inverse delays
        (up to the Nyquist frequency in discrete time).  A lower limit 0
        gives the point omega = 0 followed by ``omega_num - 1`` points
        log-spaced from ``1e-12 * omega_limits[1]``.
    omega_num : int, optional
        Number of default points (default 1000: delays make the phase
        wind quickly).
    Hz : bool, optional
        As in python-control: round the default range to whole decades in
        Hz (frequencies are always in rad/s).
    squeeze : bool, optional
        As in python-control.
    xeq, ueq, params : optional
        Operating point for a non-linear system.
    name : str, optional
        Name of the result.

    Returns
    -------
    control.FrequencyResponseData
        ``response[i, j, k]`` is G_ij at ``omega[k]``; plot with
        ``control.bode_plot(resp)`` or ``resp.plot()``.

    Notes
    -----
    The response is exact up to rounding.  It is not computed as written
    above (that divides by ``sI - A`` of the core, singular at a core
    pole where the delayed system's response is usually finite, and
    inaccurate near one): at each frequency one dense complex solve of
    size ``nstates + nchannels`` gives it from the characteristic matrix
    of the closed channels, ``[[sI - A, -B2], [-C2, diag(e^{s tau}) -
    D22]]`` (rows scaled so that no exponential overflows), which is
    singular only
    at a characteristic root of the delayed system on the imaginary axis;
    there the response is returned as infinite (or very large).  The cost
    is that of a dense solve of that size per frequency (no sparsity is
    used).  Neutral systems (D22 != 0) are handled as any other.
    """
    _check_kwargs(kwargs, "frequency_response")
    if isinstance(sys, (list, tuple)):
        return ct.FrequencyResponseList([
            frequency_response(s, omega, omega_limits=omega_limits,
                               omega_num=omega_num, Hz=Hz, squeeze=squeeze,
                               xeq=xeq, ueq=ueq, params=params)
            for s in sys])
    lft = _lft_data(sys, xeq=xeq, ueq=ueq, params=params)
    if omega is None:
        lim = _default_limits(lft) if omega_limits is None else \
            _check_limits(omega_limits, lft.dt, "frequency_response")
        if Hz and omega_limits is None:
            f = lim / (2 * np.pi)
            lim = 2 * np.pi * 10.0 ** np.array(
                [np.floor(np.log10(f[0])), np.ceil(np.log10(f[1]))])
            if lft.dt:
                lim[1] = min(lim[1], np.pi / lft.dt)
        num = 1000 if omega_num is None else int(omega_num)
        if num < 2:
            raise ValueError("frequency_response: omega_num must be >= 2")
        if lim[0] > 0:
            omega = np.logspace(np.log10(lim[0]), np.log10(lim[1]), num)
        else:           # omega = 0, then a log grid from 1e-12 of the top
            omega = np.concatenate([[0.0], np.logspace(
                np.log10(lim[1] * 1e-12), np.log10(lim[1]), num - 1)])
    else:
        if omega_limits is not None or omega_num is not None:
            raise ValueError("frequency_response: give either omega or "
                             "omega_limits/omega_num, not both")
        omega = np.sort(_check_omega(omega, lft.dt, "frequency_response"))
    G = lft.transfer(_point(lft, omega))           # (nw, ny, nu)
    return _response_data(lft, omega, G, sys, name, squeeze)


def _response_data(lft, omega, G, sys, name=None, squeeze=None):
    """The `FrequencyResponseData` of `sys` (its LFT `lft`) from its
    response ``G (nw, ny, nu)`` at `omega`."""
    resp = np.moveaxis(G, 0, -1)
    sysname = getattr(sys, "name", None) if name is None else name
    return ct.FrequencyResponseData(
        resp, omega, dt=lft.dt if lft.dt else 0,
        inputs=list(lft.inputs) or lft.nu, outputs=list(lft.outputs) or
        lft.ny, name=sysname, sysname=sysname, squeeze=squeeze,
        return_magphase=True, plot_type="bode")


#: the attributes of a `FrequencyResponseData` made by `_response_data`
#: (python-control 0.10); `_Responses` clones only objects with these
_FRD_KEYS = frozenset((
    "frdata", "omega", "sysname", "plot_phase", "title", "plot_type",
    "return_magphase", "_return_singvals", "squeeze", "name", "ninputs",
    "input_index", "noutputs", "output_index", "nstates", "state_index",
    "dt", "_repr_format", "_ifunc"))


class _Responses:
    """`_response_data` of many systems: the first of each kind (signal
    names, sizes, timebase) built by python-control, the others cloned
    from it with their own response, frequencies, name and signal maps
    (the constructor's checks and name processing cost more than the
    response of a small system).  A system without a name of its own
    gets python-control's generic name, built as `_response_data`
    builds it."""

    def __init__(self):
        self.templates: dict = {}

    def __call__(self, lft, omega, G, sys):
        name = getattr(sys, "name", None)
        key = (tuple(lft.inputs), tuple(lft.outputs), lft.nu, lft.ny,
               lft.dt if lft.dt else 0)
        t = self.templates.get(key)
        if t is None or not isinstance(name, str):
            frd = _response_data(lft, omega, G, sys)
            if isinstance(name, str) and set(vars(frd)) == _FRD_KEYS:
                self.templates[key] = frd
            return frd
        new = object.__new__(type(t))
        new.__dict__.update(vars(t))
        new.__dict__.update(
            frdata=np.array(np.moveaxis(G, 0, -1), dtype=complex, ndmin=1),
            omega=np.array(omega, dtype=float, ndmin=1), name=name,
            sysname=name, input_index=dict(t.input_index),
            output_index=dict(t.output_index),
            state_index=dict(t.state_index))
        return new


# ---------------------------------------------------------------------------
# SISO loops (shared by loop_margin and nyquist)
# ---------------------------------------------------------------------------

def _siso_lft(L, func, xeq=None, ueq=None, params=None):
    lft = _lft_data(L, who="L", xeq=xeq, ueq=ueq, params=params)
    if lft.nu != 1 or lft.ny != 1:
        raise ValueError(f"{func}: L must be SISO (the loop transfer "
                         f"function), got {lft.ny} outputs x {lft.nu} "
                         "inputs; close the other loops first")
    return lft


def _feedback_lft(lft: _LFT) -> _LFT:
    """Negative unity feedback u = -y (autonomous closed loop)."""
    M = np.eye(lft.ny) + lft.D11
    if np.linalg.cond(M) > 1e12:
        raise ValueError("the feedback loop is algebraically ill-posed "
                         "(1 + D11 = 0)")
    K = -np.linalg.inv(M)
    return replace(
        lft, A=lft.A + lft.B1 @ K @ lft.C1,
        B2=lft.B2 + lft.B1 @ K @ lft.D12,
        C2=lft.C2 + lft.D21 @ K @ lft.C1,
        D22=lft.D22 + lft.D21 @ K @ lft.D12,
        B1=np.zeros((lft.n, 0)), C1=np.zeros((0, lft.n)),
        D11=np.zeros((0, 0)), D12=np.zeros((0, lft.m)),
        D21=np.zeros((lft.m, 0)), inputs=(), outputs=())
