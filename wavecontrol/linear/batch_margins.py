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
What those do member by member is done here on flat arrays over all
members (entries of member ``rows``): the path delays, the counts of the
delay argument (`loop_verdict._delay_counts`), the stability-margin
candidates (`loop_margin._sensitivity_brackets`, one array form for both)
and python-control's choice among them, the same operations, so that
every result equals the single call's bit for bit (ties and the rare
cases an array form cannot order are handed to the single functions).
Members outside that path are computed by the single-system functions.
"""

from __future__ import annotations

import functools

import numpy as np

from .batch_members import BatchList, _Budget, _groups, _mark, _members
from .bracket import _bounded_minima, _bracketed_roots
from .channel_graph import _io_graphs, _path_delays_stack
from .crossover import (_FIRST, _Crossovers, _Levels, _cell_roots,
                        _delay_factor_L, _extend_tops, _factor_defaults,
                        _log_grids, _near_one, _row_chunks, _sign_cells,
                        _single_delay,
                        _zero_crossover, _level_residual)
from .delay_free import _delay_free_R, _fold_stack
from .frequency import _feature_range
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

    def __init__(self, lfts, T, mats):
        self.lfts = lfts
        self.P = len(lfts)
        self.T = np.asarray(T, float)
        self.mats = mats                      # `_Group.stack` of the lfts
        self.zero_tau = np.zeros((self.P, lfts[0].m))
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
        """R of members `rows` on their rows of frequencies ``W`` (piece
        by piece, `_row_chunks`)."""
        if self.schur is not None:
            rows = np.asarray(rows, int)
            out = np.empty(W.shape, dtype=complex)
            for r in _row_chunks(*W.shape):
                out[r] = self.schur(rows[r], 1j * W[r])
            return out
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
        lims = _factor_defaults(*_feature_range(ev, self.zero_tau, 0),
                                self.T)
        rows_all = np.arange(self.P)
        self.lim = _extend_tops(lims, lambda rows, w: np.abs(
            self.R_rows(rows_all[rows], w)))
        self.grid, self.size = _log_grids(self.lim, ev.astype(complex))
        self.Rg = self.R_rows(rows_all, self.grid)

    def gain_crossovers(self):
        """`_gain_crossovers` of every member (lists of frequencies)."""
        lg = np.empty(self.Rg.shape)
        cells = np.empty((self.P, lg.shape[1] - 1), dtype=bool)
        for rs in _row_chunks(*lg.shape):
            with np.errstate(divide="ignore"):
                lg[rs] = np.log(np.abs(self.Rg[rs]))
            cells[rs] = _sign_cells(lg[rs])
        r, c = np.nonzero(cells)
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

    def R_flat(self, rows, w):
        """R of members `rows` at one frequency each (`R_at`; empty
        arrays allowed)."""
        if not w.size:
            return np.zeros(0, complex)
        return self.R_at(rows, w)

    def crossovers(self, p):
        """The `_Crossovers` of member p, as `_factor_search` gives it
        but without what only the stability margin needs (``sm_points``,
        ``calm``: `_stability_tuples` takes them from the arrays)."""
        G = self.size[p]
        return _Crossovers(
            lim=self.lim[p], grid=self.grid[p, :G], L_of_w=self.L_of(p),
            wpc=self.wpc[p], n_pc=int(self.n_pc[p]), wgc=self.wgc[p],
            at_zero=True, R_of_w=self.R_of(p), T=float(self.T[p]),
            wgc_all=self.wgc[p])

    def L_of(self, p):
        R_of_w, T = self.R_of(p), float(self.T[p])

        def L_of_w(w):
            w = np.atleast_1d(np.asarray(w, dtype=float))
            return _delay_factor_L(R_of_w(w), w, T)
        return L_of_w

    def search(self, kind):
        """The crossovers and margins of every member; with `kind` 'all'
        the `_Crossovers` of each (``self.cr``) for its `AllMargins`."""
        self.band_and_grid()
        self.gain_crossovers()
        self.phase_crossovers()
        self.pc_rows = np.repeat(np.arange(self.P),
                                 [x.size for x in self.wpc])
        self.gc_rows = np.repeat(np.arange(self.P),
                                 [x.size for x in self.wgc])
        wpc = np.concatenate(self.wpc)
        self.Rpc = self.R_flat(self.pc_rows, wpc)
        self._margins(wpc, kind == "all")
        if kind == "all":
            self.cr = [self.crossovers(p) for p in range(self.P)]

    def _margins(self, wpc, per_member):
        """(gm, pm, dm) of every member (`_margins_from`, all at once):
        flat (``self.gm``, ``self.pm``) and, with `per_member`, member by
        member (``self.margins``)."""
        wgc = np.concatenate(self.wgc)
        Lpc = _delay_factor_L(self.Rpc, wpc, self.T[self.pc_rows])
        Lgc = _delay_factor_L(self.R_flat(self.gc_rows, wgc), wgc,
                              self.T[self.gc_rows])
        gm, pm, dm = _margins_from(Lpc, Lgc, wgc, 0)
        self.gm, self.pm = gm, pm
        if not per_member:
            return
        npc = [x.size for x in self.wpc]
        ngc = [x.size for x in self.wgc]
        self.margins = list(zip(_pieces(gm, npc), _pieces(pm, ngc),
                                _pieces(dm, ngc)))


# ---------------------------------------------------------------------------
# the per-member results
# ---------------------------------------------------------------------------

def _verdicts(fb, budget, func, idx):
    """The stability verdict of every member (``systems[idx[p]]`` for
    position p of `fb`): the delay argument from R evaluated for all at
    once, else the root search of `allmargin` (not for the members left
    to the single path)."""
    wgc = np.concatenate(fb.wgc)
    pos = wgc > 0
    rows, wcs = fb.gc_rows[pos], wgc[pos]
    r = np.stack([np.abs(fb.R_flat(rows, wcs * (1 - 1e-7))),
                  np.abs(fb.R_flat(rows, wcs * (1 + 1e-7)))], axis=1)
    ev, ok = _zero_delay_roots_stack(fb.mats)
    out = _delay_counts(fb.T, rows, wcs, r, fb.R_flat(rows, wcs),
                        _feedthrough_stack(fb.mats), ev, ok)
    for p in range(fb.P):
        if out[p] is None and not fb.many[p]:
            try:
                out[p] = _searched_verdict(fb.lfts[p], budget.rest())
            except ValueError as err:
                raise ValueError(f"{func}: systems[{idx[p]}]: {err}") \
                    from None
    return out


def _first_min(rows, P, *keys):
    """Per member (`rows` of flat entries, P members) the index of the
    entry with the smallest ``keys[0]``, ties broken by the next keys,
    then by position (the first); -1 for a member without entries."""
    order = np.lexsort((np.arange(rows.size),) + keys[::-1] + (rows,))
    first = np.full(P, -1)
    members, at = np.unique(rows[order], return_index=True)
    first[members] = order[at]
    return first


def _near_one_flat(fb, rows, w, Rw):
    """`_near_one` of every member from the flat -180 deg crossovers
    (`rows`, `w`, R there ``Rw``): the flat positions of the (at most 6)
    positive ones where ``|R|`` is nearest 1; the members whose choice a
    tie makes (equal distances at the cut) are given by `_near_one`
    itself (second value: their positions and frequencies)."""
    pos = np.flatnonzero(w > 0)
    with np.errstate(divide="ignore"):
        dist = np.abs(np.log(np.abs(Rw[pos])))
    order = np.lexsort((dist, rows[pos]))
    r, dd = rows[pos][order], dist[order]
    start = np.searchsorted(r, np.arange(fb.P))
    rank = np.arange(r.size) - start[r]
    cut = rank == 6
    tie = np.zeros(fb.P, bool)
    tie[r[cut]] = dd[cut] == dd[np.flatnonzero(cut) - 1]
    keep = (rank < 6) & ~tie[r]
    own = {int(p): _near_one(w[pos][rows[pos] == p], Rw[pos][rows[pos] == p])
           for p in np.flatnonzero(tie)}
    return pos[order][keep], own


def _stability_tuples(fb):
    """`stability_margins` of every member from the batch's crossovers:
    the candidates of `_sensitivity_minima` (the grid's local minima of
    ``|1 + L|`` where the phase is resolved, its smallest point, the
    minima next to the -180 deg crossovers where ``|R|`` is nearest 1,
    omega = 0), refined all at once, and the python-control choice made
    on the arrays of all members (`_python_control_choice`)."""
    P, grid, size = fb.P, fb.grid, fb.size
    d = np.empty(grid.shape)
    for r in _row_chunks(*grid.shape):
        d[r] = np.abs(1 + _delay_factor_L(fb.Rg[r], grid[r], fb.T[r, None]))
    d[~np.isfinite(d)] = np.inf
    psi = fb.psi

    def calm(lr, li):       # `_calm`, taken at these points only
        return (np.abs(psi[lr, li] - psi[lr, li - 1]) * 2 * np.pi < 0.5) & \
            (np.abs(psi[lr, li + 1] - psi[lr, li]) * 2 * np.pi < 0.5)
    wpc = np.concatenate(fb.wpc)
    near, own = _near_one_flat(fb, fb.pc_rows, wpc, fb.Rpc)
    nr, w = fb.pc_rows[near], wpc[near]
    for p, pts in own.items():
        nr = np.concatenate([nr, np.full(len(pts), p)])
        w = np.concatenate([w, np.array(pts, dtype=float)])
    (kr, kw, kv), (rows, A, B) = _sensitivity_brackets(
        grid, size, d, calm, nr, w, fb.T)
    R_of = fb.schur.bind(rows) if fb.schur is not None else \
        (lambda s: fb.R_at(rows, s.imag))
    Tr = fb.T[rows]

    def f(w, sel):          # `_bounded_minima` passes every bracket
        return np.abs(1 + _delay_factor_L(R_of(1j * w), w, Tr))
    wm, vm = _bounded_minima(f, A, B)
    d0 = np.abs(1 + fb.R0)
    zr = np.flatnonzero(np.isfinite(d0))
    c_rows = np.concatenate([kr, rows, zr])
    c_w = np.concatenate([kw, wm, np.zeros(zr.size)])
    c_v = np.concatenate([kv, vm, d0[zr]])
    return _choices(fb, P, (c_rows, c_w, c_v))


def _choices(fb, P, cand):
    """`_python_control_choice` of every member from the flat margins of
    `fb` and the stability-margin candidates ``(rows, w, |1 + L|)``."""
    gm, pm = fb.gm, fb.pm
    wpc, wgc = np.concatenate(fb.wpc), np.concatenate(fb.wgc)
    fin = np.isfinite(gm)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.where(fin & (gm > 0), np.abs(np.log(gm)), np.inf)
    valid = np.bincount(fb.pc_rows, weights=g < np.inf, minlength=P)
    any_fin = np.bincount(fb.pc_rows, weights=fin, minlength=P) > 0
    ig = _first_min(fb.pc_rows, P, g)
    key = np.abs(pm)
    key[np.isnan(pm)] = -np.inf             # argmin takes the first nan
    ip = _first_min(fb.gc_rows, P, key)
    c_rows, c_w, c_v = cand
    c_key = np.where(np.isnan(c_v), -np.inf, c_v)
    ism = _first_min(c_rows, P, c_key, c_w)
    nan_w = np.bincount(c_rows, weights=np.isnan(c_w), minlength=P) > 0
    out = []
    for p in range(P):
        if (any_fin[p] and not valid[p]) or nan_w[p]:
            # an all-nan choice (python-control's error) or candidates
            # that do not sort: as the single call
            out.append(_python_control_choice(*_one_member(fb, p, cand)))
            continue
        i, j, m = ig[p], ip[p], ism[p]
        out.append((float(gm[i]) if any_fin[p] else float("inf"),
                    float(pm[j]) if j >= 0 else float("inf"),
                    float(c_v[m]) if m >= 0 else float("inf"),
                    float(wpc[i]) if any_fin[p] else float("nan"),
                    float(wgc[j]) if j >= 0 else float("nan"),
                    float(c_w[m]) if m >= 0 else float("nan")))
    return out


def _one_member(fb, p, cand):
    """The arguments of `_python_control_choice` for member p."""
    c_rows, c_w, c_v = cand
    own = c_rows == p
    cs = sorted(zip(c_w[own].tolist(), c_v[own].tolist()))
    gm, pm = fb.gm[fb.pc_rows == p], fb.pm[fb.gc_rows == p]
    return (gm, pm, np.array([c[1] for c in cs]), fb.wpc[p], fb.wgc[p],
            np.array([c[0] for c in cs]))


def _factor_members(group):
    """Positions in the group of the loops R e^{-sT} (continuous, channels
    acyclic, one total path delay T > 0), their T, and the group's
    stacked matrices (`_Group.stack`)."""
    mats, tau = group.stack()
    l0 = group.lfts[0]
    if l0.dt or l0.m == 0:
        return [], [], mats
    totals = _path_delays_stack(_io_graphs(mats), tau)
    folds = _fold_stack(mats)[-1]   # an unsolvable fold: R as by the single
    pos, T = [], []
    for k, tot in enumerate(totals):
        t = _single_delay(tot)
        if t is not None and folds[k]:
            pos.append(k)
            T.append(t)
    return pos, T, mats


def _vectorised(systems, lfts, fb, idx, kind, budget, func):
    """Results of the members `idx` (all in `fb`), or those `fb` leaves to
    the single path (returned as the second list)."""
    fb.search(kind)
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
        pos, T, mats = _factor_members(g)
        inpos = set(pos)
        single += [g.index[k] for k in range(len(g.index)) if k not in inpos]
        for b0 in range(0, len(pos), _BLOCK):
            blk = pos[b0:b0 + _BLOCK]
            idx = [g.index[k] for k in blk]
            if budget.out():
                not_done += idx
                continue
            fb = _FactorBatch([g.lfts[k] for k in blk], T[b0:b0 + _BLOCK],
                              tuple(M[blk] for M in mats))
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
