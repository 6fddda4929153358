"""Root locus of SISO loops with delays: `root_locus_map`, `root_locus_plot`.

The closed loop ``1 + k L(s) = 0`` of a delayed loop has infinitely many
characteristic roots for every gain ``k > 0``; its root locus follows the
`num` rightmost.  They are followed by continuation in the gain: from the
roots at the previous gain (linearly extrapolated), Newton's method on
``det Delta_k(s)`` of the closed loop (`newton._CharFun`), the gain step
halved where Newton fails or a root jumps.  Each gain is checked by the
argument principle (`count._count_lft`): the number of roots right of a
line just left of the `num`-th root followed must equal the number
followed there.  Where it does not (a root came in from the left, two
branches fell onto one root) the roots are computed afresh
(`spectrum.characteristic_roots`) and matched to the branches.

The gains at which a root crosses the imaginary axis are the phase
crossovers of ``L`` (``k L(j w) = -1``: ``angle L(j w) = -180`` deg and ``k
= 1 / |L(j w)|``), found by the crossover search of `allmargin`: they are
its gain margins.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import replace
from typing import Any, Optional

import numpy as np
import control as ct
from scipy.optimize import linear_sum_assignment
from control.pzmap import PoleZeroData, PoleZeroList
from numpy.typing import ArrayLike

from ..core.arrays import positive_float, positive_int, real_array
from .count import _count_lft
from .crossover import _search
from .frequency import _feedback_lft, _siso_lft
from .lft import _check_kwargs
from .loop_margin import _margins_at
from .newton import _CharFun
from .spectrum import _check_search, _search_continuous

__all__ = ["root_locus_map", "root_locus_plot", "RootLocusData"]

_TIMEOUT = 30.0         # default budget (s) of one root locus
_N_GAINS = 61           # default number of gains (plus the crossings)
_MAX_HALVINGS = 6       # gain-step halvings before a restart


class RootLocusData(PoleZeroData):
    """Root locus of a loop with delays (a `control.PoleZeroData`).

    Attributes
    ----------
    poles : ndarray
        The open loop's rightmost characteristic roots (its poles when it
        has no delay inside its own loops: then all of them).
    zeros : ndarray
        Empty: the zeros of a delayed loop are not computed.
    gains : ndarray
        The gains, increasing.
    loci : ndarray, shape (len(gains), n_branches)
        ``loci[i, j]`` is branch j at ``gains[i]``; NaN where the branch
        is not followed (it had not entered the `num` rightmost roots yet,
        the budget ran out, or the closed loop is ill-posed at that gain).
    crossing_gains, crossing_frequencies : ndarray
        The gains ``k > 0`` at which a root crosses the imaginary axis
        and the frequencies (rad/s) of the crossing (the root is ``+-j
        w``): the gain margins of the loop and their phase crossovers
        (`allmargin`), as far as that search lists them.
    num : int
        The number of rightmost roots followed at every gain.
    verified : ndarray of bool
        Per gain: the count by the argument principle confirmed that the
        branches hold every root right of the `num`-th one.
    restarts : int
        The gains at which the roots were computed afresh.
    complete : bool
        False when a gain was not verified or the budget ran out;
        `reason` says which and what to pass.
    reason : str
    dt : float
        Timebase (0).
    sysname : str
    sys : None
        Not kept (python-control's interactive gain picking needs a
        rational system).
    """

    def __init__(self, poles: ArrayLike, gains: ArrayLike, loci: ArrayLike,
                 *, sysname: Optional[str] = None, num: int = 0,
                 crossing_gains: ArrayLike | None = None,
                 crossing_frequencies: ArrayLike | None = None,
                 verified: ArrayLike | None = None, restarts: int = 0,
                 complete: bool = True, reason: str = "") -> None:
        gains = np.asarray(gains, float)
        loci = np.asarray(loci, complex)
        super().__init__(poles, np.zeros(0, complex), gains, loci, dt=0,
                         sysname=sysname, sys=None, sort_loci=False)
        self.crossing_gains = np.asarray(
            [] if crossing_gains is None else crossing_gains, float)
        self.crossing_frequencies = np.asarray(
            [] if crossing_frequencies is None else crossing_frequencies,
            float)
        self.num = int(num)
        self.verified = np.ones(len(gains), bool) if verified is None \
            else np.asarray(verified, bool)
        self.restarts = int(restarts)
        self.complete = bool(complete)
        self.reason = str(reason)

    def __repr__(self):
        return (f"RootLocusData({self.sysname!r}: {self.gains.size} gains "
                f"in [{self.gains.min():.4g}, {self.gains.max():.4g}], "
                f"{self.loci.shape[1]} branches following the {self.num} "
                f"rightmost roots, crossing gains "
                f"{np.array2string(self.crossing_gains, precision=6)} at "
                "omega "
                f"{np.array2string(self.crossing_frequencies, precision=6)}"
                f", {self.restarts} restarts"
                + ("" if self.complete else f"; INCOMPLETE: {self.reason}")
                + ")")


# ---------------------------------------------------------------------------
# arguments
# ---------------------------------------------------------------------------

def _check_gains(gains, func):
    if isinstance(gains, (str, bytes)):
        raise TypeError(f"{func}: gains must be an array of real gains >= 0;"
                        f" got {gains!r}")
    g = real_array(gains, f"{func}: gains")
    if g.ndim > 1:
        raise ValueError(f"{func}: gains must be a 1-D list of gains; got "
                         f"shape {g.shape}")
    g = g.reshape(-1).astype(float)
    if g.size == 0:
        raise ValueError(f"{func}: gains is empty; give at least one gain "
                         "(or gains=None for the default range)")
    if not np.all(np.isfinite(g)):
        raise ValueError(f"{func}: gains must be finite; got {g}")
    if np.any(g < 0):
        raise ValueError(
            f"{func}: gains must be >= 0 (the locus of 1 + k L = 0 for k >= "
            f"0); got {g[g < 0][:3]}...; for negative gains take the locus "
            "of -L with gains -k")
    return np.unique(g)


def _loop(L, func, xeq, ueq, params):
    lft = _siso_lft(L, func, xeq, ueq, params).fold_zero_delays()
    if lft.dt:
        raise ValueError(
            f"{func}: L is discrete-time; only continuous-time loops are "
            "supported here.  Its delays are whole samples, so it has "
            "finitely many roots: control.root_locus_map("
            "wavecontrol.absorb_delay(L)) is exact (the delays as states)")
    if lft.neutral or (lft.m and np.any(lft.D21 @ lft.D12 != 0)):
        raise ValueError(
            f"{func}: L has a delayed direct term (a channel from input to "
            "output without dynamics, e.g. k e^{-sT}): the closed loop is "
            "neutral, whose root chains accumulate at a strong abscissa "
            "that moves with the gain; this is not supported -- give the "
            "loop some roll-off (a strictly proper plant)")
    return lft


def _closed(lft, k):
    """The autonomous closed loop of 1 + k L, or None when ill-posed."""
    lk = replace(lft, C1=k * lft.C1, D11=k * lft.D11, D12=k * lft.D12)
    try:
        return _feedback_lft(lk)
    except ValueError:
        return None


# ---------------------------------------------------------------------------
# crossings and default gains
# ---------------------------------------------------------------------------

def _crossings(lft, func, omega_limits=None):
    """(gains, frequencies, all listed) of the imaginary-axis crossings
    with k > 0 in the band (default: allmargin's)."""
    cr = _search(lft, omega_limits, func)
    gm, _, _ = _margins_at(cr, 0)
    ok = np.isfinite(gm) & (gm > 0)
    gm, w = gm[ok], cr.wpc[ok]
    order = np.argsort(gm, kind="stable")
    return gm[order], w[order], cr


def _crossings_upto(lft, func, kc, wc_, cr, kmax):
    """The crossings with k <= kmax, and a note when some may be missing.
    A crossing with k <= kmax needs ``|L(j w)| >= 1 / kmax``: when that
    band reaches past allmargin's band, or allmargin lists only part of
    its crossovers (a long delay), the band is searched on its own."""
    note = cr.reason
    top = float(cr.lim[1])
    for _ in range(8):                 # raise the top while |L| >= 1/kmax
        w = np.logspace(np.log10(top) - 1, np.log10(top), 60)
        m = np.abs(cr.L_of_w(w))
        if not np.all(np.isfinite(m)) or np.all(m < (1 - 1e-9) / kmax):
            break
        top *= 10.0
    if top > cr.lim[1] or cr.n_pc > cr.wpc.size:
        # down to the last point of a fine log grid where |L| >= 1/kmax
        w = np.logspace(np.log10(cr.lim[0]), np.log10(top), 4000)
        hit = np.flatnonzero(np.abs(cr.L_of_w(w)) >= (1 - 1e-9) / kmax)
        if hit.size:
            top = float(w[min(int(hit.max()) + 1, w.size - 1)])
        try:
            k2, w2, cr2 = _crossings(lft, func, (0.0, top))
        except ValueError as err:
            return kc[kc <= kmax], wc_[kc <= kmax], "; ".join(x for x in (
                note, f"the crossings up to gain {kmax:.4g} could not all "
                f"be searched ({err})") if x)
        kc, wc_ = k2, w2
        if cr2.n_pc > cr2.wpc.size:
            note = "; ".join(x for x in (note, (
                f"{cr2.n_pc} -180 deg crossovers where |L| >= 1/"
                f"{kmax:.4g}, {cr2.wpc.size} listed (see allmargin): "
                "the crossing gains are listed in part")) if x)
    kin = kc <= kmax * (1 + 1e-12)
    return kc[kin], wc_[kin], note


def _kmax(lft, kc, unstable):
    """The top of the default gains: three times the smallest crossing
    gain (an open loop with p unstable roots: 1.5 times the (p+1)-th, past
    the gains that may stabilise it), else ten times the gain that makes
    |k L(0)| = 1."""
    if kc.size:
        if unstable and kc.size > 1:
            return 1.5 * float(kc[min(unstable, kc.size - 1)])
        return 3.0 * float(kc[0])
    L0 = abs(lft.transfer(np.zeros(1))[0, 0, 0])
    return 10.0 / L0 if np.isfinite(L0) and L0 > 0 else 10.0


def _free_gains(lft):
    """python-control's default gains for a delay-free loop (None for a
    delayed one, or where python-control cannot choose)."""
    if lft.m:
        return None
    P = ct.ss(lft.A, lft.B1, lft.C1, lft.D11)
    try:
        with warnings.catch_warnings():
            # the rounding of ss -> tf (tiny coefficients) is harmless for
            # the choice of gains
            warnings.simplefilter("ignore")
            return np.unique(np.asarray(
                ct.root_locus_map(ct.tf(P)).gains, float))
    except (ValueError, ZeroDivisionError, np.linalg.LinAlgError):
        return None


def _default_gains(kc, kmax):
    """61 gains from 0 to kmax with the crossing gains below it."""
    g = np.linspace(0.0, kmax, _N_GAINS)
    kin = kc[kc <= kmax]
    if kin.size:               # a grid gain next to a crossing gives way
        near = np.abs(g[:, None] - kin[None, :]).min(axis=1) <= \
            1e-9 * kmax
        g = g[~near]
    return np.unique(np.concatenate([g, kin]))


# ---------------------------------------------------------------------------
# continuation
# ---------------------------------------------------------------------------

class _Tracker:
    """The branches followed over the gains, with their checks."""

    def __init__(self, lft, num, timeout):
        self.lft, self.num = lft, num
        self.t0 = time.monotonic()
        self.timeout = timeout
        self.restarts = 0
        self.notes: list[str] = []

    def left(self):
        if self.timeout is None:
            return None
        return self.timeout - (time.monotonic() - self.t0)

    def out_of_time(self):
        left = self.left()
        return left is not None and left <= 0

    # -- fresh roots ---------------------------------------------------
    def fresh(self, k):
        """The `num` rightmost roots at gain k (with multiplicity), or None
        when the closed loop is ill-posed there."""
        cl = _closed(self.lft, k)
        if cl is None:
            return None
        if cl.m == 0:
            ev = np.linalg.eigvals(cl.A) if cl.n else np.zeros(0, complex)
            return ev[np.argsort(-ev.real, kind="stable")][:self.num]
        a = _check_search("root_locus_map", self.num)
        r = _search_continuous(cl, dict(a, timeout=self._budget()))
        if not r.complete and k > 0:
            self.notes.append(f"the roots at gain {k:.6g} are incomplete "
                              f"({r.reason})")
        return _expand(r.roots, r.multiplicities)

    def _budget(self):
        left = self.left()
        return None if left is None else max(left, 1e-3)

    # -- one continuation step -------------------------------------------
    def step(self, prev, prev2, k0, k1, kp):
        """Newton from the extrapolated roots at k1; the gain step halved
        while it fails.  Returns the roots at k1 or None."""
        cf = _cf(self.lft, k1)
        if cf is None:
            return None
        pred = prev.copy()
        if prev2 is not None and k0 > kp:
            pred = prev + (prev - prev2) * (k1 - k0) / (k0 - kp)
        new = self._newton_all(cf, pred, prev)
        if new is not None:
            return new
        mid = 0.5 * (k0 + k1)
        for _ in range(_MAX_HALVINGS):
            if self.out_of_time():
                return None
            cfm = _cf(self.lft, mid)
            half = None if cfm is None else self._newton_all(cfm, prev, prev)
            if half is not None:
                full = self._newton_all(cf, half + (half - prev), half)
                if full is not None:
                    return full
                prev, k0 = half, mid
                mid = 0.5 * (k0 + k1)
            else:
                mid = 0.5 * (k0 + mid)
        return None

    @staticmethod
    def _newton_all(cf, start, prev):
        fin = np.isfinite(prev)
        out = np.full(prev.shape, np.nan + 0j)
        live = np.flatnonzero(fin)
        if not live.size:
            return out
        sep = _separation(prev[live])
        real = live[np.abs(prev[live].imag) <= 1e-12 * np.maximum(
            1, np.abs(prev[live]))]
        order = real[np.argsort(prev[real].real)]
        for rank, j in enumerate(live):
            z0 = start[j]
            if j in order:           # real roots: let a pair split off
                r = int(np.flatnonzero(order == j)[0])
                z0 = complex(z0.real, (1 if r % 2 else -1) *
                             1e-4 * max(sep[rank], 1e-8))
            with np.errstate(all="ignore"):
                lam, ok, _ = cf.newton(z0)
            if not ok or abs(lam - start[j]) > 0.5 * sep[rank] + \
                    1e-9 * max(1.0, abs(lam)):
                return None
            if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)):
                lam = complex(lam.real, 0.0)
            out[j] = lam
        return out

    # -- check -------------------------------------------------------------
    def verify(self, k, roots):
        """True when the count right of a line just left of the num-th
        rightmost branch equals the branches there (None: undecided)."""
        cl = _closed(self.lft, k)
        fin = roots[np.isfinite(roots)]
        if cl is None or fin.size < self.num:
            return False          # fewer branches than roots to follow
        re = np.sort(fin.real)[::-1]
        r = re[min(self.num, re.size) - 1]
        c = r - 1e-3 * (1.0 + abs(r))
        if c == 0.0:
            c = -1e-9
        budget = self._budget()
        rc = _count_lft(cl, c, 5.0 if budget is None else min(budget, 5.0))
        if not rc.complete or rc.count is None:
            return None
        return int(rc.count) == int(np.sum(fin.real > c)) and \
            not rc.on_line


def _cf(lft, k):
    cl = _closed(lft, k)
    return None if cl is None else _CharFun(cl)


def _expand(roots, mult):
    return np.repeat(np.asarray(roots, complex), np.asarray(mult, int))


def _separation(z):
    """Distance from each point to its nearest other point (inf if
    alone)."""
    if z.size < 2:
        return np.full(z.size, np.inf)
    d = np.abs(z[:, None] - z[None, :])
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1)


def _match(prev, fresh, num, continued=None):
    """The row of branches at a restart, from the fresh roots.

    With `continued` (the roots Newton converged to, rejected by the
    count: a root came in from the left, or two branches fell onto one
    root) a branch keeps its continued root, a fresh root equal to none
    of them starts a new branch, and a branch that shares its root with
    an earlier one takes the nearest fresh root left over.  Without it
    (Newton failed: e.g. a real pair leaving the axis) the `num`
    rightmost branches of `prev` take the fresh roots of least total
    distance (all of them when a loop without delays keeps its n roots),
    the other branches end (NaN) and the fresh roots left over start new
    branches."""
    row = np.full(prev.shape, np.nan + 0j)
    used = np.zeros(fresh.size, bool)
    if continued is not None:
        for j in np.flatnonzero(np.isfinite(continued)):
            z = continued[j]
            same = np.flatnonzero(~used & (np.abs(fresh - z) <= 1e-7 *
                                           max(1.0, abs(z))))
            if np.any(np.abs(row - z) <= 1e-7 * max(1.0, abs(z))):
                continue                 # a duplicate: handled below
            row[j] = z
            if same.size:
                used[same[0]] = True
        lost = [j for j in range(prev.size) if np.isnan(row[j]) and
                np.isfinite(continued[j])]
        rows_j, cols_i = _assign(continued[lost], fresh[~used])
        free = np.flatnonzero(~used)
        for a, b in zip(rows_j, cols_i):
            row[lost[a]] = fresh[free[b]]
            used[free[b]] = True
    else:
        live = np.flatnonzero(np.isfinite(prev))
        top = live[np.argsort(-prev[live].real, kind="stable")][:max(
            num, 0)]
        rows_j, cols_i = _assign(prev[top], fresh)
        for a, b in zip(rows_j, cols_i):
            row[top[a]] = fresh[b]
            used[b] = True
    return np.concatenate([row, fresh[~used]])


def _assign(a, b):
    """Least-total-distance assignment of the points a to the points b
    (min(len) pairs): (indices into a, indices into b)."""
    if not a.size or not b.size:
        return np.zeros(0, int), np.zeros(0, int)
    cost = np.abs(a[:, None] - b[None, :])
    return linear_sum_assignment(cost)


def _follow(tr, gains):
    """The loci over `gains` (the rows, a list of arrays of growing
    length), the verified flags and the index where the budget stopped."""
    rows: list = []
    verified = np.zeros(gains.size, bool)
    prev = prev2 = None
    kp = k0 = None
    for i, k in enumerate(gains):
        if tr.out_of_time():
            return rows, verified, i
        row = continued = None
        if tr.lft.m and prev is not None and np.isfinite(prev).any():
            row = tr.step(prev, prev2, k0, k, kp)
        if row is not None:
            ok = tr.verify(k, row)
            if ok is False:
                row, continued = None, row
            verified[i] = bool(ok)
        if row is None:
            fresh = tr.fresh(k)
            if fresh is None:              # ill-posed at this gain
                rows.append(np.full(0 if prev is None else prev.size,
                                    np.nan + 0j))
                tr.notes.append(f"the closed loop is ill-posed at gain "
                                f"{k:.6g} (1 + k D = 0)")
                prev = prev2 = None
                continue
            tr.restarts += bool(tr.lft.m)
            base = np.zeros(0, complex) if prev is None else prev
            # a delay-free loop keeps its n roots: all of them match
            row = _match(base, fresh, tr.num if tr.lft.m else base.size,
                         continued)
            verified[i] = k == 0 or not tr.lft.m or \
                bool(tr.verify(k, row))
        rows.append(row)
        prev2, kp = (prev, k0) if prev is not None and \
            prev.size == row.size else (None, None)
        prev, k0 = row, k
    return rows, verified, gains.size


def _assemble(rows, ngains):
    width = max([r.size for r in rows] + [0])
    loci = np.full((ngains, width), np.nan + 0j)
    for i, r in enumerate(rows):
        loci[i, :r.size] = r
    return loci


# ---------------------------------------------------------------------------
# public functions
# ---------------------------------------------------------------------------

def _one_map(L, gains, num, timeout, xeq, ueq, params, func):
    lft = _loop(L, func, xeq, ueq, params)
    g = _check_gains(gains, func) if gains is not None else \
        _free_gains(lft)
    if num is None:
        num = max(lft.n, 1) if lft.m == 0 else max(lft.n, 2)
    tr = _Tracker(lft, num, timeout)
    poles = tr.fresh(0.0)
    kc, wc_, cr = _crossings(lft, func)
    kmax = _kmax(lft, kc, int(np.sum(poles.real > 0))) if g is None else \
        float(g.max())
    kc, wc_, note = _crossings_upto(lft, func, kc, wc_, cr, kmax)
    if g is None:
        g = _default_gains(kc, kmax)
    rows, verified, stop = _follow(tr, g)
    loci = _assemble(rows, g.size)
    reasons = list(dict.fromkeys(tr.notes))
    if stop < g.size:
        reasons.append(f"the budget (timeout = {timeout:g} s) ran out at "
                       f"gain {g[stop]:.6g}: rows {stop} on are NaN; pass "
                       "timeout=None or fewer gains")
    bad = np.flatnonzero(~verified[:stop])
    if bad.size:
        reasons.append(f"{bad.size} gain(s) not verified by the count "
                       f"(first {g[bad[0]]:.6g}): the count was cut by its "
                       "budget there")
    if note:
        reasons.append(note)
    name = getattr(L, "name", None)
    return RootLocusData(
        poles, g, loci, sysname=name, num=num, crossing_gains=kc,
        crossing_frequencies=wc_, verified=verified,
        restarts=tr.restarts, complete=not reasons,
        reason="; ".join(reasons))


def root_locus_map(sysdata: Any, gains: ArrayLike | None = None, *,
                   num: Optional[int] = None,
                   timeout: Optional[float] = _TIMEOUT,
                   xeq: ArrayLike | None = None, ueq: ArrayLike | None = None,
                   params: dict[str, Any] | None = None,
                   **kwargs: Any) -> RootLocusData | PoleZeroList:
    """Root locus of a SISO loop with delays: the closed loop's rightmost
    characteristic roots as the gain varies.

    The roots of ``1 + k L(s) = 0`` (negative feedback through the gain
    k), as `control.root_locus_map` computes them for rational loops.

    Parameters
    ----------
    sysdata : LinearDelaySystem, DelaySystem, python-control LTI, or list
        The SISO loop L (continuous time).  A list gives a
        `control.PoleZeroList`.
    gains : array_like, optional
        Gains k >= 0 (sorted, duplicates dropped).  Default: for a
        delay-free loop python-control's default gains; for a delayed
        one 61 gains from 0 to three times the smallest crossing gain
        (the gain margin; for an open loop with p unstable roots 1.5
        times the (p+1)-th crossing gain), with the crossing gains in
        that range added.
    num : int, optional
        The number of rightmost roots followed (a conjugate pair is not
        split).  Default: the order n of the loop without delays (all
        its roots); with delays ``max(n, 2)``.
    timeout : float or None, optional
        Budget in seconds (default 30; None: no limit).  Past it the
        remaining rows of `loci` are NaN and the result is incomplete.
    xeq, ueq, params : optional
        Operating point of a non-linear loop.

    Returns
    -------
    RootLocusData
        A `control.PoleZeroData` (``.plot()`` draws it) with `loci` of
        shape (len(gains), branches), the `crossing_gains` and
        `crossing_frequencies`, `complete` and `reason`.

    Raises
    ------
    TypeError
        `gains`, `num` or `timeout` of the wrong type; an unknown keyword.
    ValueError
        L not SISO, discrete-time, or with a delayed direct term (a
        neutral closed loop); gains negative, non-finite or empty.

    Notes
    -----
    A delayed loop has infinitely many closed-loop roots at every gain
    k > 0 (they come in from ``Re s = -inf`` as k leaves 0): only the
    `num` rightmost are followed.  A branch starts (the entries before
    it are NaN) when a root enters the `num` rightmost; a branch is
    followed on when other roots overtake it, so a row can hold more than
    `num` roots.  At k = 0 the open loop's roots are the start; the
    roots still at infinity there are NaN.

    Continuation: Newton's method on the determinant of the closed
    loop's characteristic matrix from the previous gain's roots,
    linearly extrapolated; a step whose Newton iterations fail or jump
    further than half the distance to the nearest other root is halved
    (up to 6 times).  Each gain is verified by the argument principle:
    the roots right of a line just left of the `num`-th branch are
    counted and must be as many as the branches there; otherwise (a
    root entered from the left, two branches fell onto one root, the
    step failed) the roots are computed afresh by
    `characteristic_roots` and matched to the branches by distance
    (`restarts` counts these).  A root pair splitting off the real axis
    is found by a small imaginary offset of the Newton start.  Roots are
    matched by distance, so two branches that pass very close can swap.

    The crossing gains are the gains where a root is on the imaginary
    axis: ``k L(j w) = -1``, i.e. the phase crossovers ``angle L(j w) =
    -180`` deg with ``k = 1 / |L(j w)|`` -- the gain margins of
    `allmargin`, computed by its crossover search (for a loop ``R(s)
    e^{-sT}`` with very many crossovers it lists them in part, and
    `reason` says so).  They are not inserted into user `gains`.

    Not done: discrete-time loops (finitely many roots: use
    ``control.root_locus_map(wavecontrol.absorb_delay(L))``, exact),
    neutral closed loops, negative gains
    (take the locus of -L), the zeros of a delayed loop, python-control's
    interactive gain picking on the plot.

    Examples
    --------
    The closed loop of k e^{-s}/s is s e^s = -k, whose roots are the
    branches of Lambert's W at -k; the rightmost pair crosses the axis at
    k = pi/2, at +-j pi/2:

    >>> import numpy as np, wavecontrol as wc
    >>> s = wc.tf("s")
    >>> r = wc.root_locus_map(np.exp(-s) / s, num=2)
    >>> print(f"{r.crossing_gains[0]:.10f} {r.crossing_frequencies[0]:.10f}")
    1.5707963268 1.5707963268
    >>> r.loci.shape[1], r.complete
    (2, True)
    """
    _check_kwargs(kwargs, "root_locus_map")
    if num is not None:
        num = positive_int(num, "root_locus_map: num")
    if timeout is not None:
        timeout = positive_float(timeout, "root_locus_map: timeout "
                                 "(seconds, or None for no limit)")
    if isinstance(sysdata, (list, tuple)):
        return PoleZeroList([
            _one_map(L, gains, num, timeout, xeq, ueq, params,
                     "root_locus_map") for L in sysdata])
    return _one_map(sysdata, gains, num, timeout, xeq, ueq, params,
                    "root_locus_map")


def _limits(items):
    """Axis limits holding every finite root of the loci (python-control's
    choice follows the starts and turning points of rational loci, and
    cuts off branches that run into the right half plane)."""
    z = np.concatenate([np.asarray(d.loci).ravel() for d in items] +
                       [np.asarray(d.poles).ravel() for d in items])
    z = z[np.isfinite(z)]
    if not z.size:
        return [-1.0, 1.0], [-1.0, 1.0]
    lo, hi = min(z.real.min(), 0.0), max(z.real.max(), 0.0)
    y = max(np.abs(z.imag).max(), 0.5 * (hi - lo), 1e-3)
    pad = 0.1 * max(hi - lo, y, 1e-3)
    return [lo - pad, hi + pad], [-y - pad, y + pad]


def root_locus_plot(sysdata: Any, gains: ArrayLike | None = None, *,
                    num: Optional[int] = None,
                    timeout: Optional[float] = _TIMEOUT,
                    grid: Any = None, mark_crossings: bool = True,
                    **kwargs: Any) -> ct.ControlPlot:
    """Plot the root locus of a SISO loop with delays.

    Parameters
    ----------
    sysdata : loop, list of loops, or RootLocusData
        As `root_locus_map`, or its result.
    gains, num, timeout : optional
        As `root_locus_map` (not with a `RootLocusData`).
    grid : bool or str, optional
        As `control.root_locus_plot`.
    mark_crossings : bool, optional
        Mark the imaginary-axis crossings ``+-j w`` (default True).
    **kwargs
        Passed to `control.pole_zero_plot` (``ax``, ``title``, ``color``,
        ``xlim``, ``ylim``, ...); ``initial_gain`` is refused.

    Returns
    -------
    control.ControlPlot

    Notes
    -----
    The loci are drawn by python-control's `pole_zero_plot`; the branches
    are broken where they are NaN.  The open loop's roots are marked x;
    no zeros are drawn (not computed for delayed loops).
    """
    if "initial_gain" in kwargs:
        raise TypeError(
            "root_locus_plot: initial_gain is not supported (python-control "
            "marks it on a rational system); include the gain in gains= "
            "and read its row of root_locus_map(...).loci")
    if isinstance(sysdata, (RootLocusData, PoleZeroList)):
        if gains is not None or num is not None:
            raise ValueError("root_locus_plot: gains and num are used to "
                             "compute a root locus; the one given is "
                             "already computed")
        data = sysdata
    else:
        data = root_locus_map(sysdata, gains, num=num, timeout=timeout)
    items = data if isinstance(data, PoleZeroList) else [data]
    if kwargs.get("xlim") is None or kwargs.get("ylim") is None:
        xlim, ylim = _limits(items)
        kwargs["xlim"] = xlim if kwargs.get("xlim") is None else \
            kwargs["xlim"]
        kwargs["ylim"] = ylim if kwargs.get("ylim") is None else \
            kwargs["ylim"]
    cplt = ct.pole_zero_plot(list(items), grid=grid, **kwargs)
    if mark_crossings:
        ax = np.asarray(cplt.axes).reshape(-1)[0]
        for d in items:
            w = getattr(d, "crossing_frequencies", np.zeros(0))
            if w.size:
                ax.plot(np.zeros(2 * w.size), np.concatenate([w, -w]),
                        ls="", marker="d", color="k", ms=5)
    return cplt
