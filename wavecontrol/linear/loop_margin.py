"""Loop margins of SISO delayed loops: `allmargin` (MATLAB's) and
`stability_margins` (python-control's tuple), with `AllMargins`.

The crossovers are found by `crossover` (a delay-factor search for loops
``L = R(s) e^{-sT}``, whose -180 deg crossovers are counted rather than
enumerated, and a grid search for the others), the stability verdict by
`loop_verdict` (the classical delay argument, or the closed loop's
characteristic roots within a time budget).
"""

from __future__ import annotations

from numpy.typing import ArrayLike

import functools
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np
import control as ct

from ..core.arrays import positive_float
from . import display as _display
from .lft import _check_kwargs
from .frequency import _siso_lft
from .bracket import _bounded_minima
from .crossover import _search
from .loop_verdict import _verdict

__all__ = ["allmargin", "stability_margins", "AllMargins"]

_TIMEOUT = 10.0        # default time budget of the stability verdict (s)


def _fmt(a, prec=4):
    a = np.asarray(a)
    if a.size == 0:
        return "[]"
    return np.array2string(a, precision=prec, separator=", ",
                           max_line_width=10**6)


@dataclass(repr=False)
class AllMargins:
    """All loop margins of a SISO loop (MATLAB ``allmargin``).

    Attributes
    ----------
    gain_margins : ndarray
        ``1/|L|`` at the -180 deg crossovers listed (absolute units): all
        of them in the band, or, when there are more than can be listed
        (`n_gain_margins`, a long delay), the first ones, those where
        ``|L|`` is largest (the smallest gain margin, `min_gain_margin`),
        those where ``|L|`` is nearest 1 and those around each gain
        crossover.
    gm_frequencies : ndarray
        The -180 deg crossover frequencies (rad/s) of `gain_margins`.
    phase_margins : ndarray
        180 + angle L at every 0 dB crossover, in degrees in [-180, 180).
    pm_frequencies : ndarray
        The 0 dB crossover frequencies (rad/s).
    delay_margins : ndarray
        Extra loop delay that brings each 0 dB crossover to -180 deg:
        ``(PM mod 360) / omega`` in seconds (in samples when discrete).
    dm_frequencies : ndarray
        Frequencies of the delay margins (the 0 dB crossovers).
    stable : bool or None
        Whether the nominal negative unity-feedback loop is stable: from
        the count of the delay argument when ``L = R(s) e^{-sT}``, else
        from the closed loop's characteristic roots (`stability_method`
        says which); None when neither could decide within the budget
        (`reason` says why).
    closed_loop_abscissa : float
        Spectral abscissa of the closed loop (spectral radius - 1 in
        discrete time) when the roots were computed; nan otherwise (the
        count gives no abscissa, and an unfinished root search none that
        can be trusted).
    omega_limits : ndarray
        The band (rad/s) in which crossovers were searched (omega = 0 is
        checked besides when the band is the default or starts at 0).
    dt : float
        Timebase (0: continuous).
    n_gain_margins : int
        Number of -180 deg crossovers in the band (omega = 0 included),
        counted without listing them all; `gain_margins` lists all of
        them when it has this size.
    n_unstable : int or None
        Closed-loop characteristic roots in the open right half-plane
        (outside the unit circle) when known.
    stability_method : str
        How `stable` was decided.
    complete : bool
        False when a budget cut the search (part of the default band not
        searched, or the root search unfinished); `reason` says what is
        missing and what to pass.
    reason : str
        Why `complete` is False or `stable` is None; empty otherwise.
    """
    gain_margins: np.ndarray
    gm_frequencies: np.ndarray
    phase_margins: np.ndarray
    pm_frequencies: np.ndarray
    delay_margins: np.ndarray
    dm_frequencies: np.ndarray
    stable: Optional[bool]
    closed_loop_abscissa: float
    omega_limits: np.ndarray
    dt: float = 0
    n_gain_margins: int = 0
    n_unstable: Optional[int] = None
    stability_method: str = ""
    complete: bool = True
    reason: str = ""
    _response: Optional[object] = field(default=None, repr=False)

    @property
    def min_gain_margin(self) -> float:
        """The smallest gain margin (where ``|L|`` is largest over the
        -180 deg crossovers of the band), or inf."""
        gm = self.gain_margins[np.isfinite(self.gain_margins)
                               & (self.gain_margins > 0)]
        return float(gm.min()) if gm.size else float("inf")

    @property
    def gain_margin(self) -> float:
        """The gain margin closest to 1 (python-control's choice), or inf."""
        gm = self.gain_margins[np.isfinite(self.gain_margins)
                               & (self.gain_margins > 0)]
        if gm.size == 0:
            return float("inf")
        return float(gm[np.argmin(np.abs(np.log(gm)))])

    @property
    def phase_margin(self) -> float:
        """The phase margin smallest in modulus (deg), or inf."""
        if self.phase_margins.size == 0:
            return float("inf")
        return float(self.phase_margins[np.argmin(
            np.abs(self.phase_margins))])

    @property
    def delay_margin(self) -> float:
        """The minimum delay margin over all 0 dB crossovers, or inf."""
        if self.delay_margins.size == 0:
            return float("inf")
        return float(np.min(self.delay_margins))

    def __repr__(self):
        unit = "samples" if self.dt else "s"
        return (
            "AllMargins(\n"
            f"  gain_margins   = {_fmt(self.gain_margins)}\n"
            f"  gm_frequencies = {_fmt(self.gm_frequencies)} rad/s\n"
            f"  phase_margins  = {_fmt(self.phase_margins)} deg\n"
            f"  pm_frequencies = {_fmt(self.pm_frequencies)} rad/s\n"
            f"  delay_margins  = {_fmt(self.delay_margins)} {unit}\n"
            f"  dm_frequencies = {_fmt(self.dm_frequencies)} rad/s\n"
            + (f"  ({self.gain_margins.size} of {self.n_gain_margins} "
               "-180 deg crossovers listed)\n"
               if self.n_gain_margins > self.gain_margins.size else "")
            + f"  stable         = {self._stable_text()}\n"
            f"  searched omega in [{self.omega_limits[0]:.4g}, "
            f"{self.omega_limits[1]:.4g}] rad/s"
            + ("" if self.complete else f"\n  INCOMPLETE: {self.reason}")
            + ")")

    def _stable_text(self):
        st = "unknown" if self.stable is None else str(self.stable)
        how = [self.stability_method] if self.stability_method else []
        if self.n_unstable is not None:
            how.append(f"{self.n_unstable} closed-loop root(s) unstable")
        if np.isfinite(self.closed_loop_abscissa):
            how.append(f"abscissa {self.closed_loop_abscissa:.4g}")
        if self.stable is None and self.reason:
            how.append(self.reason)
        return st + (f" ({'; '.join(how)})" if how else "")

    def _columns(self):
        unit = "samples" if self.dt else "s"
        pairs = [("gain", self.gain_margins, self.gm_frequencies, "abs"),
                 ("phase", self.phase_margins, self.pm_frequencies, "deg"),
                 ("delay", self.delay_margins, self.dm_frequencies, unit)]
        kind = [k for k, v, _, _ in pairs for _ in range(np.size(v))]
        return (kind, np.concatenate([np.asarray(v, float).ravel()
                                      for _, v, _, _ in pairs]),
                np.concatenate([np.asarray(w, float).ravel()
                                for _, _, w, _ in pairs]),
                [u for _, v, _, u in pairs for _ in range(np.size(v))])

    def to_pandas(self):
        """The margins as a pandas DataFrame, one row per margin.

        Columns ``kind`` ('gain', 'phase' or 'delay'), ``value`` (the
        entry of `gain_margins`, `phase_margins` or `delay_margins`),
        ``frequency`` (rad/s: the matching `gm_frequencies`,
        `pm_frequencies` or `dm_frequencies` entry) and ``unit`` ('abs',
        'deg', 's' or 'samples').  `stable` and the searched band are not
        in the table (see the attributes)."""
        return _display.dataframe(("kind", "value", "frequency", "unit"),
                                  self._columns())

    def _repr_html_(self):
        rows = list(zip(*self._columns()))
        return _display.html_table(
            ("kind", "value", "frequency (rad/s)", "unit"), rows,
            caption="AllMargins", notes=(
                f"stable: {self._stable_text()}; searched omega in "
                f"[{self.omega_limits[0]:.4g}, {self.omega_limits[1]:.4g}]"
                " rad/s",), limit=60)

    def plot(self, **kwargs):
        """Bode plot of the loop with the crossovers marked.

        Keyword arguments go to `control.bode_plot`; returns its
        `control.ControlPlot`."""
        if callable(self._response):
            self._response = self._response()
        cplt = ct.bode_plot(self._response, **kwargs)
        axes = np.asarray(cplt.axes).reshape(-1)
        for ax in axes:
            for w in self.gm_frequencies:
                ax.axvline(w, color="C3", ls=":", lw=1)
            for w in self.pm_frequencies:
                ax.axvline(w, color="C2", ls="--", lw=1)
        return cplt


def _check_timeout(timeout, func):
    if timeout is None:
        return None
    return positive_float(timeout, f"{func}: timeout (seconds, or None for "
                          "no limit)", allow_inf=True)


def _margins_at(cr, dt):
    """Gain, phase and delay margins at the listed crossovers."""
    wpc, wgc = cr.wpc, cr.wgc
    Lpc = cr.L_of_w(wpc) if wpc.size else np.zeros(0, complex)
    Lgc = cr.L_of_w(wgc) if wgc.size else np.zeros(0, complex)
    return _margins_from(Lpc, Lgc, wgc, dt)


def _margins_from(Lpc, Lgc, wgc, dt):
    """Gain, phase and delay margins from L at the -180 deg crossovers
    (``Lpc``) and at the 0 dB crossovers `wgc` (``Lgc``)."""
    with np.errstate(divide="ignore"):
        gm = 1.0 / np.abs(Lpc)
    pm = np.remainder(np.angle(Lgc, deg=True), 360.0) - 180.0
    with np.errstate(divide="ignore"):
        dm = np.remainder(np.deg2rad(pm), 2 * np.pi) / wgc
    if dt:
        dm = dm / dt
    return gm, pm, dm


def allmargin(L: Any, *, omega_limits: ArrayLike | None = None,
              xeq: ArrayLike | None = None, ueq: ArrayLike | None = None,
              params: dict[str, Any] | None = None,
              timeout: Optional[float] = _TIMEOUT,
              **kwargs: Any) -> AllMargins:
    """All gain, phase and delay margins of a SISO loop with delays.

    Same meaning as MATLAB's ``allmargin``: every -180 deg crossover with
    its gain margin, every 0 dB crossover with its phase margin and delay
    margin, and whether the negative unity-feedback loop is stable.

    Parameters
    ----------
    L : LinearDelaySystem, DelaySystem or python-control LTI
        The SISO loop transfer function (negative feedback assumed).
    omega_limits : (float, float), optional
        Band (rad/s) searched, as given (MATLAB's ``Focus``); one a general
        loop cannot resolve (over 100000 linear points) raises ValueError.
        A lower limit 0: omega = 0 is checked, and the log grid starts at
        the default lower limit or 1e-8 times the upper one, whichever is
        lower (see the result's `omega_limits`).  Default: 1/100 of the
        smallest to 10 times the largest characteristic frequency (core
        eigenvalue moduli, 1/tau), raised by decades while ``|L| >= 1`` at
        its top (for ``R(s) e^{-sT}``: ``|L| = |R|``, the delay cannot
        hide a gain crossover); up to pi/dt in discrete time; omega = 0
        checked.
    xeq, ueq, params : optional
        Operating point when `L` is non-linear.
    timeout : float or None, optional
        Time budget (seconds) of the stability verdict when it needs a
        root search (default 10; None: no limit).  Past it `stable` is
        None and the result says so.

    Returns
    -------
    AllMargins
        Arrays of margins and frequencies, `stable`, `n_gain_margins`,
        `complete`, and the properties `gain_margin`, `phase_margin`,
        `min_gain_margin` and `delay_margin` (minimum over all gain
        crossovers).

    Raises
    ------
    ValueError
        `L` not SISO, a bad `omega_limits` (or one a general loop cannot
        resolve), an ill-posed feedback loop, unknown keywords.
    TypeError
        `timeout` or `omega_limits` of the wrong type.

    Notes
    -----
    **Loops L = R(s) e^{-sT}** (continuous; every path from input to
    output carries the same total delay T, as the channel graph shows):
    ``|L| = |R|`` is searched on a log grid of R (200 points per decade,
    dense points around lightly damped poles; R evaluated through the
    complex Schur form of the delay-free core for up to 8 states), so a
    gain crossover is found whatever T.  The -180 deg crossovers, where ``arg R(j w) - w T``
    crosses an odd multiple of pi, are counted per grid cell
    (`n_gain_margins`, about ``w T / 2 pi`` below w) and listed in part
    -- the first ten, the ends of the cells where ``|L|`` is largest and
    nearest 1, those next to each gain crossover -- all refined together
    (Illinois steps with bisections, to a few ulps); the count takes the phase monotone inside a cell
    (true where ``d arg R / dw < T``).  `stable` is the exact count of the
    delay argument (module `loop_verdict`): the delay-free closed loop's
    unstable roots plus two per crossing of the axis at each gain
    crossover, with its direction.  It needs every gain crossover in the
    band (the default top is raised while ``|L| >= 1``) and ``|R(j inf)|
    < 1``; otherwise the roots are searched.

    **Other loops** (delays inside the loop's own loops, several path
    delays, discrete time): a grid over the band -- the log grid plus
    linear points where the delay phase would turn by more than 0.05 rad
    per step -- refined (gain crossovers as above, -180 deg crossovers
    by Brent's method); every crossover of the band is listed.  A default band needing more than 100000 linear points is
    searched up to what fits and the result is incomplete (`reason` gives
    the `omega_limits` to pass for the rest).  `stable` comes from the
    closed loop's characteristic roots right of a small negative bound,
    within `timeout` (None if undecided); no argument-principle count is
    used yet.

    Only crossovers inside the band are found; two closer than the local
    grid step can be missed (a resonance sharper than the grid, of a root
    that is not a core pole).  A -180 deg crossover at omega = 0 (L(0)
    real and negative) is reported, with frequency 0, as by
    python-control and ControlSystems.jl, when the band starts at 0 or is
    the default; the Nyquist frequency of a discrete loop is not checked
    separately.  Delay margins are meaningful when the loop is stable; a
    negative phase margin gives the delay (PM + 360)/omega.  The margins
    alone do not tell whether the loop is stable: see `stable`.

    Examples
    --------
    The loop 0.2 e^{-3s}/s has closed forms: gain margin pi/1.2 at pi/6
    rad/s, phase margin 90 deg - 0.6 rad at 0.2 rad/s, delay margin
    (pi/2 - 0.6)/0.2 s:

    >>> import numpy as np, wavecontrol as wc
    >>> s = wc.tf("s")
    >>> m = wc.allmargin(0.2 * np.exp(-3 * s) / s)
    >>> print(f"{m.gain_margin:.4f} {m.phase_margin:.3f} {m.delay_margin:.4f}")
    2.6180 55.623 4.8540
    """
    _check_kwargs(kwargs, "allmargin")
    timeout = _check_timeout(timeout, "allmargin")
    lft = _siso_lft(L, "allmargin", xeq, ueq, params)
    cr = _search(lft, omega_limits, "allmargin")
    gm, pm, dm = _margins_at(cr, lft.dt)
    try:
        v = _verdict(lft, cr, timeout)
    except ValueError as err:
        raise ValueError(f"allmargin: {err}") from None
    return _all_margins(L, lft, cr, (gm, pm, dm), v)


def _all_margins(L, lft, cr, margins, v, L_grid=None) -> AllMargins:
    """The `AllMargins` of loop `L` from its crossovers, margins and
    verdict; `L_grid`, when the caller has it, is a picklable function
    giving L on ``cr.grid`` (called when the response is first needed:
    a batch of loops need not evaluate it for every member)."""
    gm, pm, dm = margins
    if cr.grid.size <= 20000:
        grid = cr.grid
        L_on = functools.partial(np.asarray, cr.L_of_w(grid)) \
            if L_grid is None else L_grid
    else:
        grid = np.unique(np.concatenate([cr.grid[::cr.grid.size // 20000 + 1],
                                         cr.wpc[cr.wpc > 0], cr.wgc]))
        L_on = functools.partial(np.asarray, cr.L_of_w(grid))
    # built when plotted (a python-control object costs more than the
    # margins of a small loop)
    resp = functools.partial(_loop_response, L_on, grid,
                             lft.dt if lft.dt else 0, getattr(L, "name", None))
    reason = "; ".join(r for r in (cr.reason, v.reason) if r)
    return AllMargins(
        gain_margins=gm, gm_frequencies=cr.wpc, phase_margins=pm,
        pm_frequencies=cr.wgc, delay_margins=dm,
        dm_frequencies=cr.wgc.copy(), stable=v.stable,
        closed_loop_abscissa=float(v.abscissa), omega_limits=cr.lim,
        dt=lft.dt if lft.dt else 0, n_gain_margins=cr.n_pc,
        n_unstable=v.n_unstable, stability_method=v.method,
        complete=cr.complete and v.stable is not None, reason=reason,
        _response=resp)


def _loop_response(L_on, grid, dt, name):
    """The `FrequencyResponseData` of a loop from ``L_on()``, L on
    `grid` (the response `AllMargins.plot` draws)."""
    return ct.FrequencyResponseData(np.array(L_on())[None, None, :], grid,
                                    dt=dt, name=name)


def _sensitivity_minima(cr):
    """Candidates (omega, |1 + L|) for the stability margin: the grid's
    local minima (where the phase is resolved) and its smallest point (a
    band edge included), refined; near each listed -180 deg crossover of
    a delay-factor loop (where the minima lie when the phase turns fast);
    and omega = 0."""
    def f(x, sel):
        return np.abs(1 + cr.L_of_w(x))
    d = np.abs(1 + cr.L_of_w(cr.grid))
    d[~np.isfinite(d)] = np.inf
    near = np.asarray(cr.sm_points, dtype=float)
    calm = None if cr.calm is None else (lambda rows, i: cr.calm[i])
    (_, pw, pv), (_, a, b) = _sensitivity_brackets(
        cr.grid[None], np.array([cr.grid.size]), d[None], calm,
        np.zeros(near.size, dtype=int), near, np.array([float(cr.T)]))
    w, v = _bounded_minima(f, a, b)
    out = [(float(x), float(y)) for x, y in zip(pw, pv)] + \
        [(float(x), float(y)) for x, y in zip(w, v)]
    if cr.at_zero:
        d0 = float(f(np.zeros(1), None)[0])
        if np.isfinite(d0):
            out.append((0.0, d0))
    return out


def _sensitivity_brackets(grid, size, d, calm, near_rows, near, T):
    """The candidates of `_sensitivity_minima` before refinement, of P
    loops at once: their grids (rows of ``grid (P, G)``, each padded past
    its ``size`` with its last point) and ``d = |1 + L|`` there
    (non-finite as inf); ``calm(rows, i)``, whether the phase is resolved
    at grid points i of loops `rows` (None: everywhere); the -180 deg
    crossovers `near` of loops `near_rows` whose neighbourhoods are
    searched, and the loops' delays ``T (P,)`` (0: no delay factor).

    Returns ``(rows, w, |1 + L|)`` of the grid points kept as they are
    (each loop's smallest point) and ``(rows, a, b)`` of the brackets to
    minimise over: the local minima, the smallest point, the crossovers'
    neighbourhoods, in this order (a loop's own in grid order)."""
    P, G = d.shape
    loc = np.zeros((P, G), dtype=bool)
    loc[:, 1:-1] = (d[:, 1:-1] < d[:, :-2]) & (d[:, 1:-1] <= d[:, 2:])
    loc &= np.arange(G)[None, :] <= (size - 2)[:, None]
    lr, li = np.nonzero(loc)
    if calm is not None:
        keep = calm(lr, li)
        lr, li = lr[keep], li[keep]
    k = np.argmin(d, axis=1)
    kr = np.flatnonzero(np.isfinite(d[np.arange(P), k]))
    kk = k[kr]
    with np.errstate(divide="ignore"):
        h = np.minimum(np.pi / T[near_rows], 0.5 * near)
    rows = np.concatenate([lr, kr, near_rows])
    a = np.concatenate([grid[lr, li - 1], grid[kr, np.maximum(kk - 1, 0)],
                        np.maximum(near - h, grid[near_rows, 0])])
    b = np.concatenate([grid[lr, li + 1],
                        grid[kr, np.minimum(kk + 1, size[kr] - 1)],
                        np.minimum(near + h,
                                   grid[near_rows, size[near_rows] - 1])])
    return (kr, grid[kr, kk], d[kr, kk]), (rows, a, b)


def stability_margins(
        L: Any, returnall: bool = False, *,
        omega_limits: ArrayLike | None = None, xeq: ArrayLike | None = None,
        ueq: ArrayLike | None = None, params: dict[str, Any] | None = None,
        **kwargs: Any) -> tuple[float, ...] | tuple[np.ndarray, ...]:
    """Stability margins of a SISO loop with delays (python-control tuple).

    Parameters
    ----------
    L : LinearDelaySystem, DelaySystem or python-control LTI
        SISO loop transfer function.
    returnall : bool, optional
        If True return all margins found (arrays), else the python-control
        choice: gain margin closest to 1, phase margin smallest in modulus,
        minimum of ``|1 + L|``.
    omega_limits : (float, float), optional
        Search band, as in `allmargin`.
    xeq, ueq, params : optional
        Operating point and parameters at which a nonlinear loop is
        linearised, as in `allmargin`.

    Returns
    -------
    gm, pm, sm, wpc, wgc, wms : float or ndarray
        Gain margin, phase margin (deg), stability margin (min ``|1 + L|``),
        and the phase crossover, gain crossover and stability-margin
        frequencies -- as `control.stability_margins`.

    Raises
    ------
    ValueError
        As `allmargin`; `returnall` not a bool.

    Notes
    -----
    Uses the exact response of the delayed loop and the crossover search
    of `allmargin` (see its Notes: for a loop ``R(s) e^{-sT}`` the -180
    deg crossovers are listed only in part, always including the one
    whose gain margin is closest to 1).  The stability margin is the
    global minimum of ``|1 + L(j omega)|`` over the search band (its
    edges included, and omega = 0 where `allmargin` checks it): the
    grid's local minima and smallest point refined by golden sections
    (all brackets at once, to 3e-13 of the bracket), and, for a loop ``R(s) e^{-sT}``, the minima next to
    the listed -180 deg crossovers (there ``|1 + L| = |1 - |R||``, and
    the phase turns fast elsewhere).  Where ``|1 + L|`` still decreases
    past the band's edge the edge is returned (e.g. ``|1 + L| -> 1`` as
    omega -> inf for a strictly proper L); python-control returns inf
    there.  With `returnall`, `sm` and `wms` hold every candidate.

    The margins say nothing about stability by themselves.  Like MATLAB's
    ``margin``, this function returns a positive phase margin (and gain
    margins) for a loop whose closed loop is unstable, e.g. one with
    several -180 deg crossings at which ``|L| > 1`` (with a delay: a high
    gain, whose gain crossover lies past such crossings).  Check
    ``allmargin(L).stable`` or `wavecontrol.is_stable` on the closed loop.
    """
    _check_kwargs(kwargs, "stability_margins")
    if not isinstance(returnall, (bool, np.bool_)):
        raise ValueError(f"stability_margins: returnall must be True or "
                         f"False, got {returnall!r}")
    lft = _siso_lft(L, "stability_margins", xeq, ueq, params)
    cr = _search(lft, omega_limits, "stability_margins")
    gm, pm, _ = _margins_at(cr, lft.dt)
    cand = sorted(_sensitivity_minima(cr))
    wms = np.array([c[0] for c in cand])
    sm = np.array([c[1] for c in cand])
    if returnall:
        return gm, pm, sm, cr.wpc, cr.wgc, wms
    return _python_control_choice(gm, pm, sm, cr.wpc, cr.wgc, wms)


def _python_control_choice(gm, pm, sm, wpc, wgc, wms):
    """python-control's single margins: the gain margin closest to 1, the
    phase margin smallest in modulus, the smallest ``|1 + L|``."""
    if gm.size and np.isfinite(gm).any():
        g = np.where(np.isfinite(gm) & (gm > 0), gm, np.nan)
        i = int(np.nanargmin(np.abs(np.log(g))))
        gm1, wpc1 = float(gm[i]), float(wpc[i])
    else:
        gm1, wpc1 = float("inf"), float("nan")
    if pm.size:
        i = int(np.argmin(np.abs(pm)))
        pm1, wgc1 = float(pm[i]), float(wgc[i])
    else:
        pm1, wgc1 = float("inf"), float("nan")
    if sm.size:
        i = int(np.argmin(sm))
        sm1, wms1 = float(sm[i]), float(wms[i])
    else:
        sm1, wms1 = float("inf"), float("nan")
    return gm1, pm1, sm1, wpc1, wgc1, wms1
