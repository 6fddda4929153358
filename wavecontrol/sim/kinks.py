"""Steps split at the kinks the start of a simulation sends down the
delay lines, block by block.

At t0 every state's derivative jumps (the initial history is not the
solution's past), so each delayed value w_k(t) = z_k(t - tau_k) has a kink
at t0 + tau_k: its receiver's second derivative jumps there.  A
Runge-Kutta step over such a kink has a local error O(h^2), not O(h^5), and
its error estimate sees only a tenth of it; with thousands of distinct
delays (large networks) the kinks are too many to land on, and they hold
the step size down for the whole first passage through the delays.

When the core's states split into blocks that interact only through the
delay lines (`DelaySystem`'s ``state_blocks``, e.g. the nodes of a
network), a block is independent of all others within a step (steps are
never longer than the smallest delay), so it can take its own sub-steps:
the blocks that receive a kink inside a step are integrated again from the
step start to the kink, from kink to kink, and on to the step end, each
sub-step a Dormand-Prince step over smooth inputs.  Their history rows get
one sub-piece per sub-step (`ChannelHistory.append`), so the stored
history is as accurate as the sub-steps.

A history that is not continuous with the initial state makes the entries
jump at t0: the delayed values then jump at t0 + tau_k (each sub-step after
a kink starts from a fresh derivative), and the kinks move one level on,
to t0 + tau_j + tau_k, where the receivers take sub-steps as well.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .stage_kernels import arithmetic

__all__ = ["KinkSplitter", "ReducedValues", "check_blocks"]


def _members(ptr, idx, groups):
    """Members of `groups` (grouped CSR ptr/idx), and each one's position
    in `groups`."""
    counts = ptr[groups + 1] - ptr[groups]
    owner = np.repeat(np.arange(groups.size), counts)
    offs = np.arange(owner.size) - np.repeat(np.cumsum(counts) - counts,
                                             counts)
    return idx[np.repeat(ptr[groups], counts) + offs], owner


def _group(labels, ngroups):
    """CSR (ptr, idx) of the indices with each label."""
    idx = np.argsort(labels, kind="stable")
    ptr = np.zeros(ngroups + 1, dtype=np.int64)
    np.cumsum(np.bincount(labels, minlength=ngroups), out=ptr[1:])
    return ptr, idx


def _rhs_with(rhs, t, x, w, chans, values, states):
    """``rhs(t, x, w')[states]``, w' being `w` with ``w[chans] = values``:
    written into `w` for the call and restored after it (a copy of the
    other channels' values, all of them, costs more than the core's
    evaluation for a large network)."""
    saved = w[chans]
    w[chans] = values
    try:
        return rhs(t, x, w)[states]
    finally:
        w[chans] = saved


class ReducedValues:
    """`_rhs_with` for stage reads that are the sums v = M @ w of a
    `delayed_input_map` (M holding each channel once): the rows of v fed
    by the channels `chans` are recomputed from their sub-step values,
    over each row's entries in stored order as the read's own sums, for
    the call of ``rhs(t, x, v)`` (the core's derivative of the sums), and
    restored after it.  Every channel of such a row must be among `chans`
    (the channels received by the re-integrated blocks): `fits` checks
    that each row's channels are received by one block."""

    def __init__(self, M, rhs):
        self.M, self.rhs = M, rhs
        # the row of each stored entry, and of each channel
        self._entry_row = np.repeat(np.arange(M.shape[0]), np.diff(M.indptr))
        self.row_of = np.empty(M.shape[1], dtype=np.int64)
        self.row_of[M.indices] = self._entry_row
        self._key = None
        self._mark = self._pos = None

    def fits(self, channel_block) -> bool:
        """Whether each row of M reads the channels of one block."""
        M = self.M
        if not M.nnz:
            return True
        cb = np.asarray(channel_block, dtype=np.int64)[M.indices]
        lo = np.full(M.shape[0], np.iinfo(np.int64).max)
        hi = np.full(M.shape[0], -1)
        np.minimum.at(lo, self._entry_row, cb)
        np.maximum.at(hi, self._entry_row, cb)
        return bool(np.all((hi < 0) | (lo == hi)))

    def _rows(self, chans):
        """(rows fed by chans, their sums' matrix over chans' values)."""
        if self._key is not chans:
            import scipy.sparse as sp
            M = self.M
            if self._mark is None:
                # (made once: a row mask and a channel-position table,
                # cleared after each use)
                self._mark = np.zeros(M.shape[0], dtype=bool)
                self._pos = np.full(M.shape[1], -1, dtype=np.int64)
            mark, pos = self._mark, self._pos
            mark[self.row_of[chans]] = True
            rows = np.flatnonzero(mark)
            mark[rows] = False
            counts = M.indptr[rows + 1] - M.indptr[rows]
            ks = np.repeat(M.indptr[rows] - np.cumsum(counts) + counts,
                           counts) + np.arange(counts.sum())
            pos[chans] = np.arange(chans.size)
            cols = pos[M.indices[ks]]
            pos[chans] = -1
            if np.any(cols < 0):        # (`fits` was checked: defensive)
                raise RuntimeError("a row of the delayed_input_map reads "
                                   "channels of blocks not re-integrated")
            ptr = np.concatenate([[0], np.cumsum(counts)])
            sub = sp.csr_matrix((M.data[ks], cols, ptr),
                                shape=(rows.size, chans.size))
            self._key, self._val = chans, (rows, sub)
        return self._val

    def __call__(self, t, x, v, chans, values, states):
        rows, sub = self._rows(chans)
        saved = v[rows]
        v[rows] = sub @ values
        try:
            return self.rhs(t, x, v)[states]
        finally:
            v[rows] = saved


@dataclass
class SplitStep:
    """The blocks of one step that were re-integrated in sub-steps."""
    states: np.ndarray          # the blocks' states
    x_end: np.ndarray           # their values at the step end
    k_end: np.ndarray           # their derivatives there (FSAL stage)
    err: np.ndarray             # their scaled error estimates (max)
    rounds: list                # (positions in states, start, end, coefs)
    sub: tuple                  # history sub-pieces (rows, ta, tb, coefs)
    nfev: int

    def values(self, tq: float) -> np.ndarray:
        """The blocks' states at time tq inside the step."""
        out = np.full(self.states.size, np.nan)    # (every one is covered)
        for pos, ta, tb, a in self.rounds:
            inside = (ta <= tq) & (tq <= tb)
            th = np.clip((tq - ta[inside]) / (tb[inside] - ta[inside]),
                         0.0, 1.0)
            c = a[inside]
            v = c[:, 4] * th
            for j in (3, 2, 1):
                v += c[:, j]
                v *= th
            out[pos[inside]] = v + c[:, 0]
        return out


class KinkSplitter:
    """Where the kinks t0 + tau_k fall, and the sub-steps of the blocks
    that receive them.

    Parameters
    ----------
    t0 : float
        Start time.
    tau : ndarray (nd,)
        Channel delays.
    state_block, channel_block : ndarray of int
        Block of each state, and the block that receives each channel.
    Cz : scipy.sparse CSR (nrows, nx)
        History rows as a map of the states (the entry map of the stored
        rows); each row reads the states of one block (checked by
        `DelaySystem`).
    jumps : ndarray of bool (nd,), optional
        The channels whose entry jumps at t0 (a history that is not
        continuous with the initial state).  Their values jump, not kink,
        at t0 + tau_k, so each sub-step after a kink starts from a fresh
        derivative instead of the previous sub-step's last stage; and the
        states they reach kink at t0 + tau_k, so the channels leaving those
        states carry kinks to t0 + tau_k + tau_j (the second level),
        where their receivers take sub-steps too.
    entry_map : scipy.sparse matrix (nd, nx), optional
        The channels' entries as a map of the states (needed with `jumps`:
        the block each channel leaves).
    time_blocks : sequence of int, optional
        Blocks whose derivative depends on time: they take no sub-steps
        (the sub-steps of a round evaluate the core at one time for blocks
        whose sub-steps start at different times).
    arrival : callable, optional
        b -> per channel the time at which it reads b (shape (nd,) for a
        scalar b, (m, nd) for b of shape (m,)): channels with timing laws;
        default b + tau.
    sources : array_like, optional
        Other times where every state's derivative jumps (switches of the
        core or of the delays): their kinks are split at too.
    pair_arrival : callable, optional
        (b, k) -> for each i the time channel k[i] reads b[i] (with
        `arrival`; default b + tau[k]).
    """

    def __init__(self, t0, tau, state_block, channel_block, Cz, jumps=None,
                 entry_map=None, time_blocks=(), arrival=None, sources=(),
                 pair_arrival=None):
        tau = np.asarray(tau, dtype=float)
        sb = np.asarray(state_block, dtype=np.int64)
        cb = np.asarray(channel_block, dtype=np.int64)
        nb = int(max(sb.max(initial=-1), cb.max(initial=-1))) + 1
        self.cb = cb
        self.sptr, self.sidx = _group(sb, nb)
        self.cptr, self.cidx = _group(cb, nb)
        self.jumps = jumps is not None and bool(np.any(jumps))
        if arrival is None:
            def arrival(b):
                return np.asarray(b, dtype=float)[..., None] + tau if \
                    np.ndim(b) else b + tau
        # the kinks: where the derivative jumps at t0 (and at the other
        # `sources`, e.g. switch times) arrive through each channel
        src_t = np.concatenate([[t0], np.asarray(sources, dtype=float)])
        kt = np.asarray(arrival(src_t), dtype=float).reshape(-1)
        kb = np.tile(cb, src_t.size)
        if self.jumps and entry_map is None:
            raise ValueError("KinkSplitter: jumps need the entry_map (the "
                             "block each channel leaves)")
        if self.jumps:
            # second level: channel k leaves block src[k], whose states
            # kink at t0 + tau_j for each jumping channel j it receives
            em = entry_map.tocsr()
            k = np.flatnonzero(np.diff(em.indptr) > 0)
            src = sb[em.indices[em.indptr[k]]]
            j, own = _members(self.cptr, self.cidx, src)
            hit = np.asarray(jumps, dtype=bool)[j]
            j, kk = j[hit], k[own[hit]]
            first = np.asarray(arrival(t0), dtype=float)[j]
            second = first + tau[kk] if pair_arrival is None else \
                pair_arrival(first, kk)
            kt = np.concatenate([kt, second])
            kb = np.concatenate([kb, cb[kk]])
        # blocks whose derivative depends on time step over their kinks
        # (the sub-steps evaluate the core at the step's stage times)
        keep = ~np.isin(kb, np.asarray(time_blocks, dtype=np.int64))
        kt, kb = kt[keep], kb[keep]
        order = np.argsort(kt, kind="stable")
        self.kt, self.kb = kt[order], kb[order]
        self.tau = tau
        Cz = Cz.tocsr()
        # block of each row (one, see DelaySystem; nb: a row of no states)
        rb = np.full(Cz.shape[0], nb, dtype=np.int64)
        rows = np.repeat(np.arange(Cz.shape[0]), np.diff(Cz.indptr))
        rb[rows] = sb[Cz.indices]
        self.rptr, self.ridx = _group(rb, nb + 1)
        self.Cz = Cz
        self.nx = sb.size

    def split(self, t: float, t_new: float, x, K, Wst, rhs, read, *,
              A, B, C, E, P, atol, rtol, with_values=None
              ) -> SplitStep | None:
        """Re-integrate the blocks with a kink strictly inside (t, t_new).

        `K` are the step's stages (all states), `Wst` its stage reads
        (rows c = C[1:]); ``rhs(ti, x, w)`` the core derivative and
        ``read(times, shift, chans)`` the delayed values of the channels
        `chans` at times (m, len(chans)), the index times moved by
        `shift` (same shape).  `with_values(ti, x, w, chans, values,
        states)`: the derivative of `states` with the channels' values
        put in place (default `_rhs_with` of `rhs`; `ReducedValues` for
        stage reads that are sums of a delayed_input_map).  None when no
        kink falls in.
        """
        if with_values is None:
            def with_values(ti, xi, w, chans, values, states):
                return _rhs_with(rhs, ti, xi, w, chans, values, states)
        h = t_new - t
        margin = 1e-9 * h
        i0 = int(np.searchsorted(self.kt, t + margin, side="right"))
        i1 = int(np.searchsorted(self.kt, t_new - margin, side="left"))
        if i0 >= i1:
            return None
        times = self.kt[i0:i1]
        blk = self.kb[i0:i1]
        o = np.lexsort((times, blk))
        blk, times = blk[o], times[o]
        # one kink per block and time (kinks closer than rounding merge)
        keep = np.ones(blk.size, dtype=bool)
        keep[1:] = (blk[1:] != blk[:-1]) | (np.diff(times) > 1e-12 * max(
            1.0, abs(t)))
        blk, times = blk[keep], times[keep]
        blocks, first, counts = np.unique(blk, return_index=True,
                                          return_counts=True)
        J = int(counts.max())
        bounds = np.full((blocks.size, J + 2), t_new)
        bounds[:, 0] = t
        owner_k = np.repeat(np.arange(blocks.size), counts)
        bounds[owner_k, np.arange(blk.size) - first[owner_k] + 1] = times

        S, own_s = _members(self.sptr, self.sidx, blocks)
        Ch, own_c = _members(self.cptr, self.cidx, blocks)
        R, own_r = _members(self.rptr, self.ridx, blocks)
        xS = x[S].copy()
        kS = K[0][S].copy()
        errS = np.zeros(S.size)
        rounds, subs = [], []
        nfev = 0
        Cz_R = self.Cz[R]
        Xr = np.zeros((self.nx, 5))
        xf = x.copy()
        # (dopri5's stage sums, compiled where built: no BLAS threads)
        arith = arithmetic(S.size)
        comb = arith.combine
        # each stage's reads with the sub-step's values of the blocks'
        # channels put in place for the core evaluation (`_rhs_with`)
        Ws = Wst if Wst.flags.writeable else Wst.copy()
        for r in range(J + 1):
            act = counts >= r
            pS = np.flatnonzero(act[own_s])
            pC = np.flatnonzero(act[own_c])
            ta_b, tb_b = bounds[:, r], bounds[:, r + 1]
            ta, L = ta_b[own_s[pS]], (tb_b - ta_b)[own_s[pS]]
            ta_c, L_c = ta_b[own_c[pC]], (tb_b - ta_b)[own_c[pC]]
            tt = ta_c[None, :] + C[1:, None] * L_c[None, :]
            shift = (0.5 - C[1:, None]) * 1e-9 * L_c[None, :]
            chans = Ch[pC]
            Wr = read(tt, shift, chans)
            xs = xS[pS]
            Kr = np.empty((7, pS.size))
            states = S[pS]
            if r and self.jumps:
                # after a kink that may be a jump of a delayed value: the
                # derivative from the values on its right
                w0 = read(ta_c[None, :], 0.5e-9 * L_c[None, :], chans)[0]
                xf[states] = xs
                kS[pS] = with_values(t, xf, Ws[0], chans, w0,
                                     states)          # (time-invariant)
                nfev += 1
            Kr[0] = kS[pS]
            # the other states and channels keep the step's values (their
            # blocks' derivatives, computed along, are not used)
            for i in range(1, 7):
                xi = xs + L * comb(None, 1.0, A[i, :i] if i < 6 else B, Kr)
                xf[states] = xi
                row = min(i, 5) - 1
                Kr[i] = with_values(t + C[min(i, 5)] * h, xf, Ws[row],
                                    chans, Wr[row], states)
            nfev += 6
            x_end = xi
            scale = atol + rtol * np.maximum(np.abs(xs), np.abs(x_end))
            np.maximum.at(errS, pS, np.abs(L * comb(None, 1.0, E, Kr)) / scale)
            coefs = np.empty((pS.size, 5))
            coefs[:, 0] = xs
            coefs[:, 1:] = arith.dense(1.0, P, Kr) * L[:, None]
            # (exact bounds: the rounds of a block tile [t, t_new])
            rounds.append((pS, ta, tb_b[own_s[pS]], coefs))
            xS[pS] = x_end
            kS[pS] = Kr[6]
            # the history rows of these blocks: the mapped sub-step
            Xr[states] = coefs
            pR = np.flatnonzero(act[own_r])
            if pR.size:
                subs.append((R[pR], ta_b[own_r[pR]], tb_b[own_r[pR]],
                             (Cz_R @ Xr)[pR]))
            Xr[states] = 0.0
        rows = np.concatenate([a[0] for a in subs]) if subs else \
            np.empty(0, dtype=np.int64)
        if subs:
            ta_all = np.concatenate([a[1] for a in subs])
            o = np.lexsort((ta_all, rows))
            sub = (rows[o], ta_all[o], np.concatenate([a[2] for a in subs])[o],
                   np.concatenate([a[3] for a in subs])[o])
        else:
            sub = (rows, np.empty(0), np.empty(0), np.empty((0, 5)))
        return SplitStep(S, xS, kS, errS, rounds, sub, nfev)


def check_blocks(rhs, t0, x, w, state_block, channel_block, mismatch,
                 time_blocks=(), horizon=1.0):
    """Check a ``state_blocks`` declaration at t0 (raises ValueError).

    The derivatives of the blocks not in `time_blocks` must not change with
    time (probed up to t0 + `horizon`: a core that switches is
    time-invariant between its switches), and the derivatives of one set
    of blocks must not change when the states or the received delayed
    values of the other blocks do (two random splits of the blocks, each
    half perturbed in turn).
    """
    f0 = rhs(t0, x, w)
    sb = np.asarray(state_block)
    fixed = np.flatnonzero(~np.isin(sb, np.asarray(time_blocks, dtype=int)))
    for dt in (horizon, 0.381966 * horizon):
        k = mismatch(f0[fixed], rhs(t0 + dt, x, w)[fixed]) if fixed.size \
            else None
        if k is not None:
            raise ValueError(
                f"state_blocks declares block {sb[fixed[k]]} time-invariant, "
                f"but state {fixed[k]}'s derivative changes with t at t0: "
                f"list the block among the time-dependent ones (the third "
                f"entry of state_blocks) or drop state_blocks")
    cb = np.asarray(channel_block)
    nb = int(max(sb.max(initial=-1), cb.max(initial=-1))) + 1
    rng = np.random.default_rng(0)
    for _ in range(2):
        side = rng.random(nb) < 0.5
        if nb > 1 and (side.all() or not side.any()):
            side[0] = not side[0]
        for pert in (side, ~side):
            dx = np.where(pert[sb], 1e-3 * (1.0 + np.abs(x)), 0.0)
            dw = np.where(pert[cb], 1e-3 * (1.0 + np.abs(w)), 0.0)
            f1 = rhs(t0, x + dx, w + dw)
            other = np.flatnonzero(~pert[sb])
            k = mismatch(f0[other], f1[other]) if other.size else None
            if k is not None:
                raise ValueError(
                    f"state_blocks declares block {sb[other[k]]} "
                    f"independent of the other blocks within a step, but "
                    f"state {other[k]}'s derivative changes with their "
                    "states or their delayed inputs: drop state_blocks or "
                    "merge the blocks")
