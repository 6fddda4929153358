"""The vectorised crossover search behind `batch_allmargin` and
`batch_stability_margins`.

Continuous loops ``L = R(s) e^{-sT}`` of one structure are searched
together, step by step as `crossover._factor_search` searches one: the
default band, the log grid of R (padded to one length, the last point
repeated, so that the padding holds no sign change), the gain crossovers,
the level crossings of the continuous phase, the margins, the stability
verdict of the delay argument and the stability-margin candidates -- with
R evaluated for all members in one stacked call per step and the same
functions of `crossover`, `loop_margin` and `loop_verdict` doing the rest.
Members outside that path are computed by the single-system functions.
"""

from __future__ import annotations

import functools

import numpy as np

from .batch_members import (BatchList, _Budget, _Group, _groups, _mark,
                            _members)
from .bracket import _bounded_minima, _bracketed_roots
from .channel_graph import _io_graphs, _path_delays_from
from .crossover import (_FIRST, _Crossovers, _Levels, _calm, _cell_roots,
                        _delay_factor_L, _extend_tops, _factor_default,
                        _log_grids, _near_one, _sign_cells, _single_delay,
                        _zero_crossover, _level_residual)
from .delay_free import _delay_free_R, _fold_stack
from .frequency import _feature_values
from .loop_margin import (_all_margins, _margins_from, _python_control_choice,
                          _sensitivity_brackets, allmargin, stability_margins)
from .loop_verdict import (_delay_counts, _feedthrough_stack,
                           _searched_verdict, _zero_delay_roots_stack)
from .stacked import _transfer_stack

__all__: list[str] = []

#: members searched together (the budget is checked between blocks)
_BLOCK = 250


def _pieces(values, sizes):
    """`values` cut into consecutive pieces of `sizes` (copies, one per
    member: a member's result shares no array with another's)."""
    ends = np.cumsum(sizes)
    return [values[e - n:e].copy() for n, e in
            zip(np.asarray(sizes).tolist(), ends.tolist())]


class _FactorBatch:
    """Loops ``R e^{-sT}`` of one structure: R of every member in stacked
    arrays, and the crossover search over all of them."""

    def __init__(self, lfts, T):
        self.lfts = lfts
        self.P = len(lfts)
        self.T = np.asarray(T, float)
        g = _Group(list(range(self.P)), lfts)
        mats, tau = g.stack()
        self.mats = mats
        self.zero_tau = np.zeros_like(tau)
        self.schur = _delay_free_R(mats)      # as `_factor_form` evaluates

    # -- R of the members ---------------------------------------------------
    def R_at(self, rows, w):
        """R of members `rows` at one frequency each (``w`` like rows)."""
        rows = np.asarray(rows, int)
        w = np.asarray(w, float)
        if self.schur is not None:
            return self.schur(rows, 1j * w)
        mats = tuple(M[rows] for M in self.mats)
        with np.errstate(all="ignore"):
            return _transfer_stack(mats, self.zero_tau[rows], 0,
                                   (1j * w)[:, None])[:, 0, 0, 0]

    def R_rows(self, rows, W):
        """R of members `rows` on their rows of frequencies ``W``."""
        if self.schur is not None:
            return self.schur(rows, 1j * W)
        mats = tuple(M[rows] for M in self.mats)
        with np.errstate(all="ignore"):
            return _transfer_stack(mats, self.zero_tau[rows], 0,
                                   1j * W)[..., 0, 0]

    def R_of(self, p):
        """R of member p as a function of frequency (as `_factor_form`)."""
        def R_of_w(w):
            w = np.atleast_1d(np.asarray(w, dtype=float))
            return self.R_at(np.full(w.size, p), w)
        return R_of_w

    # -- steps of the search ----------------------------------------------
    def band_and_grid(self):
        """Each member's default band (`_factor_band`) and log grid, the
        grids padded into one (P, G) array."""
        A = self.mats[0]
        ev = np.linalg.eigvals(A) if A.shape[1] else \
            np.zeros((self.P, 0), complex)
        m = self.zero_tau.shape[1]
        lims = np.array([_factor_default(_feature_values(
            e, np.zeros(m), 0), T) for e, T in zip(ev, self.T)])
        rows_all = np.arange(self.P)
        self.lim = _extend_tops(lims, lambda rows, w: np.abs(
            self.R_rows(rows_all[rows], w)))
        self.grid, self.size = _log_grids(self.lim, ev.astype(complex))
        self.Rg = self.R_rows(rows_all, self.grid)

    def gain_crossovers(self):
        """`_gain_crossovers` of every member (lists of frequencies)."""
        with np.errstate(divide="ignore"):
            lg = np.log(np.abs(self.Rg))
        r, c = np.nonzero(_sign_cells(lg))
        flat = r * self.grid.shape[1] + c

        def f(w, sel):
            with np.errstate(divide="ignore"):
                return np.log(np.abs(self.R_at(r[sel], w)))
        w = _cell_roots(f, lg, self.grid, flat)
        self.wgc = self._split(r, w)

    def phase_crossovers(self):
        """All level crossings of the phase (`_pick_crossings` lists them
        all when a member has at most `_FIRST`); members with more are
        marked in ``self.many`` (left to the single path)."""
        lv = _Levels(None, self.T[:, None], self.grid, self.Rg)
        self.psi = lv.psi
        count = lv.per_cell.sum(axis=1)
        self.many = count > _FIRST
        per = np.where(self.many[:, None], 0, lv.per_cell)
        r, c = np.nonzero(per)
        reps = per[r, c]
        r, c = np.repeat(r, reps), np.repeat(c, reps)
        start = np.cumsum(reps) - reps
        k = np.arange(r.size) - np.repeat(start, reps)
        a, b = np.floor(lv.psi[r, c]), np.floor(lv.psi[r, c + 1])
        level = np.where(b < a, a - k, a + 1 + k)

        def g(w, sel):
            rs = r[sel]
            return _level_residual(lv.argR[rs, c[sel]], lv.Rg[rs, c[sel]],
                                   self.R_at(rs, w), w, self.T[rs],
                                   level[sel])
        w = _bracketed_roots(g, self.grid[r, c], self.grid[r, c + 1])
        self.wpc = self._split(r, w, distinct=True)
        self.n_pc = count.astype(int)
        R0 = self.R_at(np.arange(self.P), np.zeros(self.P))
        self.R0 = R0
        for p in range(self.P):
            self.wpc[p], added = _zero_crossover(
                lambda w, p=p: R0[p:p + 1], self.wpc[p], self.grid[p])
            self.n_pc[p] += int(added)

    def _split(self, rows, values, distinct=False):
        """Per member, the finite `values` whose member is `rows` (sorted
        ascending; with `distinct`, sorted and each value once, as
        `numpy.unique` of each member's)."""
        keep = np.isfinite(values)
        rows, values = rows[keep], values[keep]
        if distinct:
            order = np.lexsort((values, rows))
            rows, values = rows[order], values[order]
            new = np.ones(rows.size, dtype=bool)
            new[1:] = (rows[1:] != rows[:-1]) | (values[1:] != values[:-1])
            rows, values = rows[new], values[new]
        return _pieces(values, np.bincount(rows, minlength=self.P))

    def values_at(self, lists, L=False):
        """R (or L, with `L`) at the frequencies of per-member `lists`,
        split alike."""
        sizes = [x.size for x in lists]
        rows = np.repeat(np.arange(self.P), sizes)
        w = np.concatenate(lists)
        R = self.R_at(rows, w) if w.size else np.zeros(0, complex)
        if L:
            R = _delay_factor_L(R, w, self.T[rows])
        return _pieces(R, sizes)

    def crossovers(self, p, Rpc):
        """The `_Crossovers` of member p (as `_factor_search` gives it)."""
        G = self.size[p]
        pos = self.wpc[p] > 0
        return _Crossovers(
            lim=self.lim[p], grid=self.grid[p, :G], L_of_w=self.L_of(p),
            wpc=self.wpc[p], n_pc=int(self.n_pc[p]), wgc=self.wgc[p],
            at_zero=True, R_of_w=self.R_of(p), T=float(self.T[p]),
            sm_points=_near_one(self.wpc[p][pos], Rpc[pos]),
            calm=self.calm[p, :G].copy(), wgc_all=self.wgc[p])

    def L_of(self, p):
        R_of_w, T = self.R_of(p), float(self.T[p])

        def L_of_w(w):
            w = np.atleast_1d(np.asarray(w, dtype=float))
            return _delay_factor_L(R_of_w(w), w, T)
        return L_of_w

    def search(self):
        self.band_and_grid()
        self.gain_crossovers()
        self.phase_crossovers()
        self.Rpc = self.values_at(self.wpc)
        self.calm = _calm(self.psi)
        self.cr = [self.crossovers(p, self.Rpc[p]) for p in range(self.P)]
        self.margins = self._margins()

    def _margins(self):
        """(gm, pm, dm) of every member (`_margins_from`, all at once)."""
        wpc, wgc = np.concatenate(self.wpc), np.concatenate(self.wgc)
        Lpc = _delay_factor_L(np.concatenate(self.Rpc), wpc, np.repeat(
            self.T, [x.size for x in self.wpc]))
        Lgc = np.concatenate(self.values_at(self.wgc, L=True))
        gm, pm, dm = _margins_from(Lpc, Lgc, wgc, 0)
        npc = [x.size for x in self.wpc]
        ngc = [x.size for x in self.wgc]
        return list(zip(_pieces(gm, npc), _pieces(pm, ngc),
                        _pieces(dm, ngc)))


# ---------------------------------------------------------------------------
# the per-member results
# ---------------------------------------------------------------------------

def _verdicts(fb, budget, func, idx):
    """The stability verdict of every member (``systems[idx[p]]`` for
    position p of `fb`): the delay argument from R evaluated for all at
    once, else the root search of `allmargin`."""
    wcs = [w[w > 0] for w in fb.wgc]
    lo = np.concatenate(fb.values_at([w * (1 - 1e-7) for w in wcs]))
    hi = np.concatenate(fb.values_at([w * (1 + 1e-7) for w in wcs]))
    rows = np.repeat(np.arange(fb.P), [w.size for w in wcs])
    ev, ok = _zero_delay_roots_stack(fb.mats)
    out = _delay_counts(
        fb.T, rows, np.concatenate(wcs),
        np.stack([np.abs(lo), np.abs(hi)], axis=1),
        np.concatenate(fb.values_at(wcs)), _feedthrough_stack(fb.mats), ev,
        ok)
    for p in range(fb.P):
        if out[p] is None and not fb.many[p]:
            try:
                out[p] = _searched_verdict(fb.lfts[p], budget.rest())
            except ValueError as err:
                raise ValueError(f"{func}: systems[{idx[p]}]: {err}") \
                    from None
    return out


def _stability_tuples(fb):
    """`stability_margins` of every member from the batch's crossovers:
    the candidates of `_sensitivity_minima`, refined all at once."""
    d = np.abs(1 + _delay_factor_L(fb.Rg, fb.grid, fb.T[:, None]))
    d[~np.isfinite(d)] = np.inf
    pts, rows, A, B = [], [], [], []
    for p in range(fb.P):
        points, a, b = _sensitivity_brackets(fb.cr[p], d[p, :fb.size[p]])
        pts.append(points)
        rows.append(np.full(a.size, p))
        A.append(a)
        B.append(b)
    rows = np.concatenate(rows).astype(int)
    R_of = fb.schur.bind(rows) if fb.schur is not None else \
        (lambda s: fb.R_at(rows, s.imag))
    Tr = fb.T[rows]

    def f(w, sel):          # `_bounded_minima` passes every bracket
        return np.abs(1 + _delay_factor_L(R_of(1j * w), w, Tr))
    w, v = _bounded_minima(f, np.concatenate(A), np.concatenate(B))
    d0 = np.abs(1 + fb.R0)
    sizes = [x.size for x in A]
    w_of, v_of = _pieces(w, sizes), _pieces(v, sizes)
    out = []
    for p in range(fb.P):
        cand = pts[p] + list(zip(w_of[p].tolist(), v_of[p].tolist()))
        if np.isfinite(d0[p]):
            cand.append((0.0, float(d0[p])))
        cand = sorted(cand)
        wms = np.array([c[0] for c in cand])
        sm = np.array([c[1] for c in cand])
        gm, pm, _ = fb.margins[p]
        out.append(_python_control_choice(gm, pm, sm, fb.wpc[p], fb.wgc[p],
                                          wms))
    return out


def _factor_members(group):
    """Positions in the group of the loops R e^{-sT} (continuous, channels
    acyclic, one total path delay T > 0) and their T."""
    l0 = group.lfts[0]
    if l0.dt or l0.m == 0:
        return [], []
    mats, tau = group.stack()
    G = _io_graphs(mats)
    folds = _fold_stack(mats)[-1]   # an unsolvable fold: R as by the single
    pos, T = [], []
    for k in range(len(group.lfts)):
        t = _single_delay(_path_delays_from(G[k], tau[k]))
        if t is not None and folds[k]:
            pos.append(k)
            T.append(t)
    return pos, T


def _vectorised(systems, lfts, fb, idx, kind, budget, func):
    """Results of the members `idx` (all in `fb`), or those `fb` leaves to
    the single path (returned as the second list)."""
    fb.search()
    single = [idx[p] for p in range(fb.P) if fb.many[p]]
    res = {}
    keep = [p for p in range(fb.P) if not fb.many[p]]
    if kind == "all":
        vs = _verdicts(fb, budget, func, idx)
        for p in keep:
            res[idx[p]] = _all_margins(
                systems[idx[p]], lfts[idx[p]], fb.cr[p], fb.margins[p],
                vs[p], L_grid=functools.partial(
                    _delay_factor_L, fb.Rg[p, :fb.size[p]].copy(),
                    fb.grid[p, :fb.size[p]], fb.T[p]))
    else:
        tup = _stability_tuples(fb)
        for p in keep:
            res[idx[p]] = tup[p]
    return res, single


def _batch_margins(systems, func, timeout, kind):
    """`batch_allmargin` (kind 'all') or `batch_stability_margins`."""
    budget = _Budget(timeout, func)
    systems, lfts = _members(systems, func, siso=True)
    out = BatchList([None] * len(lfts))
    single, not_done = [], []
    for g in _groups(lfts):
        pos, T = _factor_members(g)
        inpos = set(pos)
        single += [g.index[k] for k in range(len(g.index)) if k not in inpos]
        for b0 in range(0, len(pos), _BLOCK):
            blk = pos[b0:b0 + _BLOCK]
            idx = [g.index[k] for k in blk]
            if budget.out():
                not_done += idx
                continue
            fb = _FactorBatch([g.lfts[k] for k in blk], T[b0:b0 + _BLOCK])
            res, left = _vectorised(systems, lfts, fb, idx, kind, budget,
                                    func)
            for i, r in res.items():
                out[i] = r
            single += left
    for i in sorted(single):
        if budget.out():
            not_done.append(i)
            continue
        try:
            if kind == "all":
                out[i] = allmargin(systems[i], timeout=budget.rest())
            else:
                out[i] = stability_margins(systems[i])
        except ValueError as err:
            raise ValueError(f"{func}: systems[{i}]: {err}") from None
    return _mark(out, not_done, single, func, timeout)
