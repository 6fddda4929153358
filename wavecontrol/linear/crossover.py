"""The crossover search behind `allmargin` and `stability_margins`.

Two searches, chosen by the structure of the loop:

* **Delay factor** (`_factor_search`): a continuous loop whose every path
  from input to output carries the same total delay T (the channel graph
  has no cycle; `channel_graph._path_delays`) is ``L(s) = R(s) e^{-sT}``
  with R rational.  Then ``|L| = |R|`` does not depend on T, the gain
  crossovers are found on a log grid of R alone, and the -180 deg
  crossovers are the level crossings of the continuous phase
  ``arg R(j w) - w T``: counted per grid cell without enumerating them
  (there are ~ w T / 2 pi below w), and only the first ones and those
  that matter (largest ``|L|``, ``|L|`` nearest 1) are refined.
* **General** (`_general_search`): the exact response on a grid that
  follows the delay phase (log points plus linear points of step
  0.05 / tau_max), at most `_MAX_LINEAR` linear points; a default band
  whose top cannot be resolved is searched up to what fits and reported
  incomplete (never silently narrowed).

Both return a `_Crossovers`.  The steps are functions of arrays (sign
changes along the last axis, roots on many brackets, band extensions of
many loops) so that `batch_margins` runs the same steps over many
members at once.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import scipy.optimize as opt

from .channel_graph import _path_delays
from .delay_free import _delay_free_R
from .bracket import _bracketed_roots
from .frequency import _check_limits, _features, _point, _s_poles

__all__: list[str] = []

_PER_DECADE = 200          # log-grid density of the crossover search
_DELAY_STEP = 0.05         # largest delay phase (rad) per grid step
_MAX_LINEAR = 100_000      # most points of the linear (delay) grid
_FIRST = 10                # -180 deg crossovers listed from the bottom
_TOP_CELLS = 3             # cells refined per criterion (largest |L|, ...)
_CHUNK_POINTS = 16384      # entries per piece of the work over many loops


@dataclass
class _Crossovers:
    """What a crossover search found on the band `lim`."""
    lim: np.ndarray
    grid: np.ndarray
    L_of_w: Callable
    wpc: np.ndarray                 # listed -180 deg crossovers, sorted
    n_pc: int                       # all of them in the band (omega=0 too)
    wgc: np.ndarray                 # 0 dB crossovers, sorted
    at_zero: bool
    complete: bool = True
    reason: str = ""
    R_of_w: Optional[Callable] = None   # delay-factor form: L = R e^{-sT}
    T: float = 0.0
    sm_points: list = field(default_factory=list)   # extra |1+L| minima
    wgc_all: Optional[np.ndarray] = None  # delay-factor form: every gain
    #                                       crossover (default band too)
    calm: Optional[np.ndarray] = None   # grid points where the phase is
    #                                     resolved (None: all)


def _brent(f, a, b):
    try:
        return opt.brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps,
                          maxiter=200)
    except ValueError:
        return None


def _core_poles(lft):
    """Eigenvalues of the core as continuous-time poles (log z / dt)."""
    return _s_poles(np.linalg.eigvals(lft.A) if lft.n else
                    np.zeros(0, complex), lft.dt)


def _resonance_points(ev, lo, hi):
    """Dense points around lightly damped poles `ev` within [lo, hi]."""
    pts = []
    if ev.size:
        for e in ev[np.isfinite(ev)]:
            d, w0 = abs(e.real), abs(e.imag)
            if 0 < d < 0.05 * w0:               # lightly damped pole
                p = w0 + d * np.linspace(-20, 20, 161)
                pts.append(p[(p >= lo) & (p <= hi)])
    return pts


def _log_rows(lo, hi):
    """The plain log grids on the bands ``[lo[p], hi[p]]`` (`_PER_DECADE`
    points a decade), as the rows of one array, each padded with its last
    point, and their sizes.  The operations of `numpy.logspace` row by
    row, so that a row equals the grid of its band alone."""
    lo, hi = np.atleast_1d(lo), np.atleast_1d(hi)
    num = np.ceil(np.log10(hi / lo) * _PER_DECADE).astype(int) + 2
    a, b = np.log10(lo), np.log10(hi)
    k = np.arange(int(num.max()), dtype=float)
    delta = b - a
    step = delta / (num - 1)
    out = np.empty((lo.size, k.size))
    for r in _row_chunks(lo.size, k.size):
        with np.errstate(invalid="ignore"):
            y = np.where((step[r] == 0)[:, None],
                         (k / (num[r] - 1)[:, None]) * delta[r, None],
                         k * step[r, None])
        y += a[r, None]
        last = k >= (num[r] - 1)[:, None]
        y[last] = np.broadcast_to(b[r, None], y.shape)[last]
        out[r] = np.power(10.0, y)
    return out, num


def _log_grid(lft, lo, hi, poles=None, plain=None):
    """Log grid on [lo, hi] with dense points around lightly damped core
    poles (`poles`: those of `_core_poles`, computed if not given;
    `plain`: the grid of `_log_rows` when already computed)."""
    ev = _core_poles(lft) if poles is None else poles
    grid = _log_rows(lo, hi)[0][0] if plain is None else plain
    extra = _resonance_points(ev, lo, hi)
    if not extra and np.all(grid[1:] > grid[:-1]):
        return grid                    # already sorted and distinct
    return np.unique(np.concatenate([grid] + extra))


def _log_grids(lims, poles):
    """`_log_grid` of many bands ``lims (P, 2)`` with the poles ``(P, n)``
    of each: rows padded with their last point, and the sizes.  Rows
    that need the resonance points (or hold repeated points) are made
    one by one, the rest at once."""
    rows, size = _log_rows(lims[:, 0], lims[:, 1])
    G = rows.shape[1]
    k = np.arange(G - 1)
    rising = (rows[:, 1:] > rows[:, :-1]) | (k >= (size - 1)[:, None])
    d, w0 = np.abs(poles.real), np.abs(poles.imag)
    light = np.any((0 < d) & (d < 0.05 * w0) & np.isfinite(poles), axis=1)
    odd = np.flatnonzero(light | ~np.all(rising, axis=1))
    if not odd.size:
        return rows, size
    own = {p: _log_grid(None, lims[p, 0], lims[p, 1], poles=poles[p],
                        plain=rows[p, :size[p]]) for p in odd}
    size = size.copy()
    for p, g in own.items():
        size[p] = g.size
    out = np.empty((rows.shape[0], int(size.max())))
    out[:, :G] = rows
    out[:, G:] = rows[:, -1:]
    for p, g in own.items():
        out[p, :g.size] = g
        out[p, g.size:] = g[-1]
    return out, size


def _sign_cells(v):
    """Mask of the grid cells (i, i + 1), along the last axis, where `v`
    changes sign between finite ends; a zero at i whose cell i - 1
    already holds the change is not counted again."""
    sg = np.sign(v)
    change = sg[..., :-1] != sg[..., 1:]
    fin = np.isfinite(v)
    mask = fin[..., :-1] & fin[..., 1:] & change
    zero = v[..., 1:-1] == 0
    if zero.any():
        mask[..., 1:] &= ~(zero & change[..., :-1])
    return mask


def _cell_roots(f, v, grid, cells):
    """Roots in the grid cells `cells` (indices of `v`, `grid` flattened
    alike): the grid point where v is 0, else `_bracketed_roots` of f
    (``f(w, sel)``, `sel` indexing `cells`)."""
    v, grid = v.reshape(-1), grid.reshape(-1)
    exact = v[cells] == 0
    out = np.where(exact, grid[cells], np.nan)
    todo = np.flatnonzero(~exact)
    if todo.size:
        out[todo] = _bracketed_roots(lambda w, sel: f(w, todo[sel]),
                                     grid[cells[todo]],
                                     grid[cells[todo] + 1])
    return out


def _log_magnitude(mag_of_w):
    def f(w, sel):
        with np.errstate(divide="ignore"):
            return np.log(mag_of_w(w))
    return f


def _gain_crossovers(absL, grid, mag_of_w):
    """Sign changes of log|L| on the grid, refined by `_bracketed_roots`
    (``mag_of_w`` takes an array of frequencies)."""
    with np.errstate(divide="ignore"):
        lg = np.log(absL)
    cells = np.flatnonzero(_sign_cells(lg))
    w = _cell_roots(_log_magnitude(mag_of_w), lg, grid, cells)
    return w[np.isfinite(w)]


def _zero_crossover(L_of_w, wpc, grid):
    """Add the -180 deg crossover at omega = 0 when L(0) < 0 (reported by
    python-control and ControlSystems.jl); returns (wpc, added)."""
    L0 = L_of_w(np.zeros(1))[0]
    if np.isfinite(L0) and L0.real < 0 and abs(L0.imag) <= 1e-12 * abs(L0):
        return np.concatenate([[0.0], wpc[wpc > grid[0] * (1 + 1e-9)]]), True
    return wpc, False


# ---------------------------------------------------------------------------
# general loops: a grid that follows the delay phase
# ---------------------------------------------------------------------------

def _delay_grid_need(lft, lo, hi):
    """Where the log grid no longer resolves the delay phase: returns
    ``(w_lin, step)``, the frequency from which a linear grid of step
    `step` is needed up to `hi` (w_lin >= hi: none needed)."""
    if not lft.m:
        return np.inf, np.inf
    tmax = lft.tau.max() * (lft.dt if lft.dt else 1.0)
    step = _DELAY_STEP / tmax
    r = 10.0 ** (1.0 / _PER_DECADE) - 1.0     # relative log step
    return max(lo, _DELAY_STEP / (tmax * r)), step


def _search_grid(lft, lim):
    """The general search grid over ``lim = (lo, hi)``, lo > 0: log
    points, linear points of step `_DELAY_STEP` / tau_max where the log
    grid would let the delay phase turn more, dense points around lightly
    damped core poles.  Raises ValueError beyond `_MAX_LINEAR` linear
    points."""
    lo, hi = float(lim[0]), float(lim[1])
    grid = [_log_grid(lft, lo, hi)]
    w_lin, step = _delay_grid_need(lft, lo, hi)
    if w_lin < hi:
        nlin = int(np.ceil((hi - w_lin) / step)) + 1
        if nlin > _MAX_LINEAR:
            raise ValueError(
                f"omega_limits = ({lo:.6g}, {hi:.6g}) rad/s needs {nlin} "
                "grid points to follow the delay phase (largest delay "
                f"{lft.tau.max() * (lft.dt if lft.dt else 1.0):.6g} s), more "
                f"than {_MAX_LINEAR}; give a narrower omega_limits")
        grid.append(np.linspace(w_lin, hi, nlin))
    return np.unique(np.concatenate(grid))


def _default_band(lft, features=None):
    f = _features(lft) if features is None else features
    if lft.dt:
        nyq = np.pi / lft.dt
        return np.array([min(f.min() / 100, nyq / 1e4) if f.size else
                         nyq / 1e4, nyq])
    hi = 10 * f.max() if f.size else 100.0
    lo = f.min() / 100 if f.size else 1e-3
    return np.array([lo, hi])


def _extend_top(lim, mag):
    """Raise the top of a continuous default band by decades while |L| >= 1
    near it (loops with large gain cross over above their dynamics)."""
    return _extend_tops(np.asarray(lim, float)[None],
                        lambda rows, w: mag(w[0])[None])[0]


def _extend_tops(lims, mag):
    """`_extend_top` of many bands ``lims (P, 2)`` at once: ``mag(rows,
    w)`` gives ``|L|`` of the members `rows` at ``w (len(rows), 20)``."""
    lims = np.array(lims, dtype=float)
    rows = np.arange(lims.shape[0])
    for _ in range(6):
        if rows.size == 0:
            break
        lg = np.log10(lims[rows, 1])
        top = np.logspace(lg - 0.1, lg, 20, axis=1)
        m = mag(rows, top)
        up = ~(np.all(m < 1, axis=1) | ~np.all(np.isfinite(m), axis=1))
        rows = rows[up]
        lims[rows, 1] = lims[rows, 1] * 10
    return lims


def _user_band(lft, omega_limits, func, default):
    lim = _check_limits(omega_limits, lft.dt, func)
    at_zero = lim[0] == 0
    if at_zero:
        # a log grid needs a positive start: the default one, or 1e-8 of
        # the top if that is lower (reported in `lim`)
        lim = np.array([min(default[0], lim[1] * 1e-8), lim[1]])
    return lim, at_zero


def _phase_crossovers(L_of_w, Lw, grid):
    """-180 deg crossovers: sign changes of Im L with Re L < 0."""
    fin = np.isfinite(Lw)
    im = np.imag(Lw)
    idx = np.flatnonzero(fin[:-1] & fin[1:] & (np.sign(im[:-1]) !=
                                               np.sign(im[1:])))
    out = []
    for i in idx:
        if im[i] == 0 and i > 0 and np.sign(im[i - 1]) != np.sign(im[i]):
            continue                      # counted in the previous interval
        w = grid[i] if im[i] == 0 else _brent(
            lambda x: np.imag(L_of_w(np.array([x]))[0]), grid[i],
            grid[i + 1])
        if w is None:
            continue
        v = L_of_w(np.array([w]))[0]
        if np.isfinite(v) and v.real < 0 and abs(v.imag) <= 1e-8 * abs(v):
            out.append(w)
    return np.array(out)


def _general_search(lft, omega_limits, func):
    def L_of_w(w):
        with np.errstate(all="ignore"):
            return lft.transfer(_point(lft, np.atleast_1d(w)))[:, 0, 0]

    complete, reason = True, ""
    if omega_limits is None:
        lim = _default_band(lft)
        at_zero = True
        if not lft.dt:
            lim = _extend_top(lim, lambda w: np.abs(L_of_w(w)))
        w_lin, step = _delay_grid_need(lft, lim[0], lim[1])
        if w_lin < lim[1] and (lim[1] - w_lin) / step + 1 > _MAX_LINEAR:
            top = w_lin + (_MAX_LINEAR - 2) * step
            complete = False
            reason = (f"the default band [{lim[0]:.4g}, {lim[1]:.4g}] rad/s "
                      f"needs more than {_MAX_LINEAR} points to follow the "
                      f"delay phase; crossovers were searched up to "
                      f"{top:.4g} rad/s only: pass omega_limits=({top:.4g},"
                      f" {lim[1]:.4g}) (or narrower pieces) for the rest")
            lim = np.array([lim[0], top])
    else:
        lim, at_zero = _user_band(lft, omega_limits, func,
                                  _default_band(lft))
    try:
        grid = _search_grid(lft, lim)
    except ValueError as err:
        raise ValueError(f"{func}: {err}") from None
    Lw = L_of_w(grid)
    wpc = _phase_crossovers(L_of_w, Lw, grid)
    wgc = _gain_crossovers(np.abs(Lw), grid,
                           lambda x: np.abs(L_of_w(x)))
    if at_zero:
        wpc, _ = _zero_crossover(L_of_w, wpc, grid)
    return _Crossovers(lim=lim, grid=grid, L_of_w=L_of_w, wpc=wpc,
                       n_pc=int(wpc.size), wgc=wgc, at_zero=at_zero,
                       complete=complete, reason=reason)


# ---------------------------------------------------------------------------
# L = R e^{-sT}: level crossings of the phase, counted per cell
# ---------------------------------------------------------------------------

class _Levels:
    """The continuous phase ``phi(w) = arg R(j w) - w T`` on the grid, as
    ``psi = (phi + pi) / 2 pi``: -180 deg crossovers are where psi is an
    integer.  psi is taken monotone inside each cell (the grid resolves
    arg R; -w T is linear)."""

    def __init__(self, R_of_w, T, grid, Rg):
        self.R_of_w, self.T, self.grid = R_of_w, T, grid
        self.Rg = Rg
        if Rg.ndim == 2:            # many loops (T a column): row by row
            parts = [_phase_levels(T[r], grid[r], Rg[r])
                     for r in _row_chunks(*Rg.shape)]
            self.argR, self.psi, self.per_cell = (
                np.concatenate(x) for x in zip(*parts))
        else:
            self.argR, self.psi, self.per_cell = _phase_levels(T, grid, Rg)

    @property
    def count(self) -> int:
        return int(self.per_cell.sum())

    def level(self, i, k):
        """The k-th integer level crossed in cell i, in order of frequency
        (0 <= k < per_cell[i])."""
        a, b = np.floor(self.psi[i]), np.floor(self.psi[i + 1])
        return a - k if b < a else a + 1 + k

    def nearest(self, i, psi):
        """Index k of the level of cell i nearest to `psi`."""
        a, b = np.floor(self.psi[i]), np.floor(self.psi[i + 1])
        k = (a - psi) if b < a else (psi - a - 1)
        return int(np.clip(np.round(k), 0, self.per_cell[i] - 1))

    def levels_at(self, cells, n):
        """The frequencies in the cells `cells` where psi = `n` (one
        level per cell given; nan where the cell holds none)."""
        cells, n = np.asarray(cells, int), np.asarray(n, float)

        def g(w, sel):
            return _level_residual(self.argR[cells[sel]], self.Rg[cells[sel]],
                                   self.R_of_w(w), w, self.T, n[sel])
        return _bracketed_roots(g, self.grid[cells], self.grid[cells + 1])


def _unwrap(p):
    """`numpy.unwrap` along the last axis (period 2 pi), bit for bit, with
    the wrapping remainder taken only at the steps of at least pi (the
    others are not corrected: on a grid that resolves the phase, nearly
    all of them)."""
    dd = np.diff(p, axis=-1)
    big = np.flatnonzero(~(np.abs(dd) < np.pi))     # NaN steps included
    ph_correct = np.zeros_like(dd)
    if big.size:
        d = dd.reshape(-1)[big]
        ddmod = np.mod(d + np.pi, 2 * np.pi) - np.pi
        ddmod[(ddmod == -np.pi) & (d > 0)] = np.pi
        ph_correct.reshape(-1)[big] = ddmod - d
    up = np.array(p, dtype=float, copy=True)
    up[..., 1:] = p[..., 1:] + ph_correct.cumsum(axis=-1)
    return up


def _phase_levels(T, grid, Rg):
    """`_Levels`' continuous phase ``arg R``, its ``psi`` and the number
    of integer levels psi crosses per cell (along the last axis)."""
    argR = _unwrap(np.angle(Rg))
    psi = (argR - grid * T + np.pi) / (2 * np.pi)
    return argR, psi, np.abs(np.diff(np.floor(psi))).astype(np.int64)


def _row_chunks(rows, cols):
    """Slices of consecutive rows of a ``(rows, cols)`` array holding
    about `_CHUNK_POINTS` entries each: elementwise work over many loops'
    grids done piece by piece stays in cache (two to three times faster
    than over the whole stack; the same operations on every entry)."""
    step = max(1, _CHUNK_POINTS // max(cols, 1))
    return [slice(r0, r0 + step) for r0 in range(0, rows, step)]


def _level_residual(argRa, Ra, Rw, w, T, n):
    """``phi(w) + pi - 2 pi n`` with the continuous phase ``phi = arg R -
    w T`` carried from a grid point where R is Ra and arg R is argRa."""
    return argRa + np.angle(Rw / Ra) - w * T + np.pi - 2 * np.pi * n


def _cells_by(key, cells, k=_TOP_CELLS):
    order = np.argsort(key[cells], kind="stable")
    return cells[order[:k]]


def _pick_crossings(lv, absR, wgc):
    """The -180 deg crossovers worth refining: the first `_FIRST`, the
    ends of the cells of largest |L| and of |L| nearest 1, and the two
    around each gain crossover."""
    cells = np.flatnonzero(lv.per_cell > 0)
    picks: dict = {}
    for i in cells:                                   # the first ones
        for k in range(min(int(lv.per_cell[i]), _FIRST - len(picks))):
            picks[(i, lv.level(i, k))] = None
        if len(picks) >= _FIRST:
            break
    if cells.size:
        ends = np.maximum(absR[:-1], absR[1:])
        with np.errstate(divide="ignore"):
            lg = np.log(absR)
        near1 = np.where(np.sign(lg[:-1]) != np.sign(lg[1:]), 0.0,
                         np.minimum(np.abs(lg[:-1]), np.abs(lg[1:])))
        for i in np.concatenate([_cells_by(-ends, cells),
                                 _cells_by(near1, cells)]):
            picks[(i, lv.level(i, 0))] = None
            picks[(i, lv.level(i, int(lv.per_cell[i]) - 1))] = None
    for w in wgc:                                     # around each w_c
        i = int(np.clip(np.searchsorted(lv.grid, w) - 1, 0,
                        lv.grid.size - 2))
        psi_c = np.interp(w, lv.grid, lv.psi)
        for j in (i - 1, i, i + 1):
            if 0 <= j < lv.per_cell.size and lv.per_cell[j]:
                k = lv.nearest(j, psi_c)
                for kk in (k - 1, k, k + 1):
                    if 0 <= kk < lv.per_cell[j]:
                        picks[(j, lv.level(j, kk))] = None
    if not picks:
        return np.zeros(0)
    cells, levels = np.array(list(picks), dtype=float).T
    out = lv.levels_at(cells.astype(int), levels)
    return np.unique(out[np.isfinite(out)])


def _factor_form(lft):
    """(R_of_w, T) when L = R(s) e^{-sT} with T > 0 (continuous), else
    None."""
    if lft.dt or lft.m == 0:
        return None
    T = _single_delay(_path_delays(lft))
    if T is None:
        return None
    lft0 = lft.with_delays(np.zeros(lft.m))
    schur = _delay_free_R(lft.stack_mats())
    if schur is not None and schur.ok[0]:
        def R_of_w(w):
            w = np.atleast_1d(np.asarray(w, dtype=float))
            return schur(np.zeros(1, int), 1j * w[None])[0]
        return R_of_w, T

    def R_of_w(w):
        w = np.atleast_1d(np.asarray(w, dtype=float))
        with np.errstate(all="ignore"):
            return lft0.transfer(1j * w)[:, 0, 0]
    return R_of_w, T


def _single_delay(totals):
    """T when the path delays `totals` (`_path_delays`) are one total
    T > 0 (then L = R e^{-sT}), else None."""
    if totals is None or len(totals) != 1 or not totals[0] > 0:
        return None
    return float(totals[0])


def _delay_factor_L(R, w, T):
    """``L = R e^{-j w T}`` at `w` (R at w = 0)."""
    wT = w * T
    # the remainder mod 2 pi; `numpy.fmod` is the same for w T >= 0 (bit
    # for bit) and costs half as much
    x = np.fmod(wT, 2 * np.pi)
    if np.any(np.signbit(x)):
        x = np.remainder(wT, 2 * np.pi)
    e = np.empty(np.broadcast_shapes(np.shape(R), np.shape(x)), complex)
    e.real = np.cos(x)
    e.imag = -np.sin(x)
    with np.errstate(invalid="ignore"):
        out = R * e
    zero = np.broadcast_to(np.asarray(w) == 0, out.shape)
    if zero.any():
        out[zero] = np.broadcast_to(R, out.shape)[zero]
    return out


def _factor_default(core, T):
    """Default band of a loop R e^{-sT} from the poles' moduli `core`."""
    return _factor_defaults(np.array([core.min() if core.size else np.nan]),
                            np.array([core.max() if core.size else np.nan]),
                            np.array([T]))[0]


def _factor_defaults(cmin, cmax, T):
    """`_factor_default` of many loops: the smallest and largest pole
    moduli ``cmin``, ``cmax`` of each (nan: no pole) and the delays
    ``T``; rows ``(lo, hi)``."""
    lo = np.minimum(np.where(np.isnan(cmin), 1.0, cmin), 1.0 / T) / 100
    hi = 10 * np.maximum(np.where(np.isnan(cmax), 10.0, cmax), 1.0 / T)
    return np.stack([lo, np.maximum(hi, 10 * lo)], axis=1)


def _factor_band(lft, T, R_of_w, omega_limits, func):
    core = _features(lft.with_delays(np.zeros(lft.m)))    # poles of R
    default = _factor_default(core, T)
    if omega_limits is None:
        return _extend_top(default, lambda w: np.abs(R_of_w(w))), True
    return _user_band(lft, omega_limits, func, default)


def _factor_search(lft, form, omega_limits, func):
    R_of_w, T = form

    def L_of_w(w):
        w = np.atleast_1d(np.asarray(w, dtype=float))
        return _delay_factor_L(R_of_w(w), w, T)

    lim, at_zero = _factor_band(lft, T, R_of_w, omega_limits, func)
    grid = _log_grid(lft, lim[0], lim[1])
    Rg = R_of_w(grid)
    absR = np.abs(Rg)
    mag = (lambda x: np.abs(R_of_w(x)))
    wgc = _gain_crossovers(absR, grid, mag)
    wgc_all = wgc
    if omega_limits is not None:
        # the verdict needs every gain crossover, not only the band's
        full, _ = _factor_band(lft, T, R_of_w, None, func)
        full = np.array([min(full[0], lim[0]), max(full[1], lim[1])])
        g2 = _log_grid(lft, full[0], full[1])
        wgc_all = _gain_crossovers(np.abs(R_of_w(g2)), g2, mag)
    lv = _Levels(R_of_w, T, grid, Rg)
    wpc = _pick_crossings(lv, absR, wgc)
    n_pc = lv.count
    if at_zero:
        wpc, added = _zero_crossover(L_of_w, wpc, grid)
        n_pc += int(added)
    pos = wpc[wpc > 0]
    near = _near_one(pos, R_of_w(pos) if pos.size else pos)
    return _Crossovers(lim=lim, grid=grid, L_of_w=L_of_w, wpc=wpc,
                       n_pc=n_pc, wgc=wgc, at_zero=at_zero, R_of_w=R_of_w,
                       T=T, sm_points=near, calm=_calm(lv.psi),
                       wgc_all=wgc_all)


def _near_one(pos, Rpos):
    """The minima of |1 + L| next to crossovers are ~ |1 - |R||: the (at
    most 6) positive -180 deg crossovers `pos` where |R| (``Rpos``) is
    nearest 1 (the others cannot hold the minimum)."""
    with np.errstate(divide="ignore"):
        dist = np.abs(np.log(np.abs(Rpos))) if pos.size else pos
    return list(pos[np.argsort(dist)[:6]])


def _calm(psi):
    """Grid points (last axis) where the phase turns less than 0.5 rad per
    cell on both sides: there the grid resolves |1 + L|; elsewhere its
    minima are next to the -180 deg crossovers."""
    slow = np.abs(np.diff(psi)) * 2 * np.pi < 0.5
    edge = np.ones(psi.shape[:-1] + (1,), dtype=bool)
    return np.concatenate([edge, slow], axis=-1) & \
        np.concatenate([slow, edge], axis=-1)


def _search(lft, omega_limits, func):
    """The crossovers of the SISO loop `lft` on its band."""
    form = _factor_form(lft)
    if form is not None:
        return _factor_search(lft, form, omega_limits, func)
    return _general_search(lft, omega_limits, func)
