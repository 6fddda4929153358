"""Dense history of delay-channel signals.

The values z_k(t) entering the delay lines are kept as a piecewise
polynomial in local time theta = (t - t_j) / (t_{j+1} - t_j), one piece per
accepted integrator step (like scipy's ``OdeSolution``, but one array for all
channels), so that all delayed values w_k(t) = z_k(t - tau_k) are read in one
vectorised operation (a compiled loop, `kernels`, for thousands of
channels).  Pieces never straddle a tracked breakpoint, so jumps (neutral
systems) are kept exactly.  Channels that carry one signal (a node output
sent down several delay lines) share one row of storage.  A row may split
a piece into sub-pieces of its own (a signal with a kink inside the step,
see `kinks`), which its reads then use instead of the piece.
"""

from __future__ import annotations

import numpy as np

from . import kernels

__all__ = ["ChannelHistory", "first_mismatch"]

_EMPTY = np.empty(0)
_BINOM = [[1], [1, 1], [1, 2, 1], [1, 3, 3, 1], [1, 4, 6, 4, 1],
          [1, 5, 10, 10, 5, 1]]


def first_mismatch(a: np.ndarray, b: np.ndarray) -> int | None:
    """First row k where `a` and `b` (same shape, rows first) differ beyond
    rounding (1e-12 relative to 1 + |a|), or None."""
    a = a.reshape(a.shape[0], -1)
    b = b.reshape(a.shape)
    bad = np.flatnonzero(np.any(np.abs(a - b) > 1e-12 * (1.0 + np.abs(a)),
                                axis=1))
    return int(bad[0]) if bad.size else None


#: a store of at least this many pieces is compacted every
#: `_COMPACT_EVERY` appends when more than half its pieces lie outside the
#: window (`ChannelHistory.append`)
_COMPACT_FROM = 32
_COMPACT_EVERY = 8


class ChannelHistory:
    """Piecewise-polynomial store of `nchannels` signals.

    Parameters
    ----------
    nchannels : int
        Number of scalar signals.
    degree : int
        Polynomial degree of every piece (coefficients in powers of theta).
    capacity : int
        Initial number of pieces; the store grows by doubling and drops
        pieces older than the `keep` window when it is full.
    keep : float
        Length of the window before the current time that lookups may
        reach (the largest delay); older pieces may be discarded.
    shared : array_like of int, optional
        ``shared[k] = j``: channel k carries channel j's signal (see
        `DelaySystem`'s ``shared_entries``); one row is stored per distinct
        signal, and every read and write still uses channel numbers.
    row_key : array_like, optional
        With `shared` (and fewer rows than channels): a key per channel;
        the rows are stored in the order of their representatives' keys
        (default: of the representatives), e.g. the states the entries
        are, so that the rows are the states' order.

    Notes
    -----
    Lookups before the first piece extrapolate it; callers place a piece
    covering the whole initial history there.  Memory is
    ``capacity * nrows * (degree + 1)`` floats, and the pruning keeps
    it bounded by the number of steps taken within one `keep` window.
    """

    def __init__(self, nchannels: int, degree: int, capacity: int = 64,
                 keep: float = np.inf, shared=None, row_key=None):
        self.nchannels = int(nchannels)
        self.degree = int(degree)
        self.keep = float(keep)
        cap = max(int(capacity), 4)
        if shared is None:
            self.representatives = None
            self._chan = np.arange(self.nchannels)     # row of each channel
        else:
            shared = np.asarray(shared, dtype=np.int64)
            reps, chan = np.unique(shared, return_inverse=True)
            chan = chan.astype(np.int64).reshape(-1)
            if row_key is not None and 0 < reps.size < self.nchannels:
                # rows in the order of their representatives' keys (only
                # where there are fewer rows than channels: `append` tells
                # coefficients of the rows from the channels' by their
                # number)
                order = np.argsort(np.asarray(row_key)[reps], kind="stable")
                rank = np.empty_like(order)
                rank[order] = np.arange(order.size)
                reps, chan = reps[order], rank[chan]
            self.representatives, self._chan = reps, chan
        self.nrows = int(self._chan.max()) + 1 if self.nchannels else 0
        self._tb = np.empty(cap + 1)
        self._coef = np.empty((cap, self.nrows, self.degree + 1))
        self._n = 0
        self._dropped = 0
        # sub-pieces: key = piece * nrows + row, sorted by (key, start);
        # piece p's are _sptr[p] <= e < _sptr[p + 1], row q's first
        # _sfirst[p, q] (-1: none; set for the pieces that have some)
        self._sptr = np.zeros(cap + 1, dtype=np.int64)
        self._sfirst = np.empty((1, 1), dtype=np.int64)
        self._skey = np.empty(0, dtype=np.int64)
        self._sta = np.empty(0)
        self._stb = np.empty(0)
        self._scoef = np.empty((0, self.degree + 1))
        self._ns = 0
        self._no_sub = (self._skey[:0], self._sta[:0], self._stb[:0],
                        self._scoef[:0])
        # compiled reads (see `kernels`)
        self.compiled = (self.degree == 4
                         and self.nchannels >= kernels.MIN_CHANNELS
                         and kernels.available())
        if self.degree == 4 and not self.compiled:
            kernels.warn_if_missing(self.nchannels)

    @property
    def npieces(self) -> int:
        return self._n

    @property
    def t_start(self) -> float:
        return float(self._tb[0])

    @property
    def t_end(self) -> float:
        return float(self._tb[self._n])

    def append(self, t0: float, t1: float, coef: np.ndarray,
               sub=None) -> None:
        """Add the piece [t0, t1] with coefficients `coef` (nchannels, deg+1),
        or (nrows, deg+1): the rows of the `representatives` only; or, for
        all rows, a pair (constant terms (nrows,), the others (nrows, deg))
        written straight into the store.

        `t0` must equal the end of the previous piece.  `sub`, optional:
        sub-pieces ``(rows, starts, ends, coefs)`` that replace the piece
        for the rows listed (storage rows, each listed row's sub-pieces
        covering [t0, t1] in order; coefficients in the sub-piece's own
        local time), sorted by row and start.
        """
        n = self._n
        if n and t0 != self._tb[n]:
            raise RuntimeError("history pieces must be contiguous")
        if n == self._coef.shape[0] or (n >= _COMPACT_FROM and
                                        n % _COMPACT_EVERY == 0 and
                                        self._outside(t0) >= n // 2 + 8):
            # the window behind the new piece's start: values at times in
            # [t0, t1] (the outputs inside the step) are read at or after
            # t0 - keep.  Also before the store is full, once the pieces
            # outside the window outnumber those inside: the store then
            # touches about twice the window's memory, not its capacity
            # (fresh memory costs 10-20 times a write to memory in use)
            self._make_room(t0)
            n = self._n
        if n == 0:
            self._tb[0] = t0
        self._tb[n + 1] = t1
        if isinstance(coef, tuple):
            kernels.store_piece(self._coef[n], coef[0], coef[1])
        elif self.representatives is None or coef.shape[0] == self.nrows:
            self._coef[n] = coef
        else:
            # every channel's piece must be its representative's
            k = self.unshared(coef)
            if k is not None:
                raise ValueError(
                    f"channel {k} shares its entry with channel "
                    f"{self.representative(k)} but is given another "
                    f"history on [{t0:g}, {t1:g}]")
            self._coef[n] = coef[self.representatives]
        if sub is not None and len(sub[0]):
            self._add_sub(n, *sub)
        self._sptr[n + 1] = self._ns
        self._n = n + 1

    def retract(self) -> None:
        """Remove the last piece (a tentative piece of a step that reads
        its own continuous extension, when the step is rejected)."""
        n = self._n
        if n <= 1:
            raise RuntimeError("the first piece of a history stays")
        self._n = n - 1
        self._ns = int(self._sptr[n - 1])

    def replace_last(self, coef: np.ndarray) -> None:
        """Overwrite the coefficients of the last piece (rows of the
        `representatives`, as `append` stores them) with `coef`."""
        n = self._n
        if isinstance(coef, tuple):
            kernels.store_piece(self._coef[n - 1], coef[0], coef[1])
        elif self.representatives is None or coef.shape[0] == self.nrows:
            self._coef[n - 1] = coef
        else:
            self._coef[n - 1] = coef[self.representatives]

    def extrapolated(self, length: float) -> np.ndarray:
        """Coefficients (nrows, deg + 1) of the last piece continued past
        its end over a piece of `length` (the polynomial re-expanded in the
        new piece's local time), or held at its end value when the new
        piece is more than four times as long as the last one."""
        n = self._n
        last = self._coef[n - 1]
        span = self._tb[n] - self._tb[n - 1]
        d1 = self.degree + 1
        r = length / span if span > 0 else np.inf
        if not r <= 4.0:
            held = np.zeros((self.nrows, d1))
            held[:, 0] = last.sum(axis=1)
            return held
        # p(1 + r theta) = sum_i theta^i r^i sum_{j >= i} binom(j, i) a_j
        M = np.zeros((d1, d1))
        for j in range(d1):
            for i in range(j + 1):
                M[j, i] = _BINOM[j][i] * r ** i
        return last @ M

    def _add_sub(self, piece, rows, ta, tb, coefs):
        rows = np.asarray(rows, dtype=np.int64)
        ne, ns = rows.size, self._ns
        if ns + ne > self._skey.size:
            cap = max(2 * self._skey.size, ns + ne, 64)
            for name in ("_skey", "_sta", "_stb", "_scoef"):
                old = getattr(self, name)
                new = np.empty((cap,) + old.shape[1:], dtype=old.dtype)
                new[:ns] = old[:ns]
                setattr(self, name, new)
        if self._sfirst.shape != (self._coef.shape[0], self.nrows):
            sf = np.empty((self._coef.shape[0], self.nrows), dtype=np.int64)
            if self._sfirst.shape[1] == self.nrows:
                sf[:self._sfirst.shape[0]] = self._sfirst
            self._sfirst = sf
        self._sfirst[piece] = -1
        new = np.ones(ne, dtype=bool)
        new[1:] = rows[1:] != rows[:-1]
        self._sfirst[piece, rows[new]] = ns + np.flatnonzero(new)
        self._skey[ns:ns + ne] = piece * self.nrows + rows
        self._sta[ns:ns + ne] = ta
        self._stb[ns:ns + ne] = tb
        self._scoef[ns:ns + ne] = coefs
        self._ns = ns + ne

    @property
    def nsub(self) -> int:
        """Number of sub-pieces stored."""
        return self._ns

    def _outside(self, t_now: float) -> int:
        """Pieces ending before the window behind t_now (they can go; at
        least one stays)."""
        n = self._n
        old = int(np.searchsorted(self._tb[1:n + 1], t_now - self.keep,
                                  side="left"))
        return min(old, n - 1)

    def _make_room(self, t_now: float) -> None:
        n = self._n
        old = self._outside(t_now)
        if old >= n // 4:
            self._keep_window(old, self._tb, self._coef, self._sptr,
                              self._sfirst)
            return
        # too few to go: a store twice as large, into which only the
        # window is copied (for 10^5 rows a piece is 4 MB)
        cap = 2 * self._coef.shape[0]
        tb = np.empty(cap + 1)
        coef = np.empty((cap, self.nrows, self.degree + 1))
        sptr = np.zeros(cap + 1, dtype=np.int64)
        sf = np.empty((cap, self.nrows), dtype=np.int64) if self._ns \
            else self._sfirst
        self._keep_window(old, tb, coef, sptr, sf)
        self._tb, self._coef, self._sptr, self._sfirst = tb, coef, sptr, sf

    def _keep_window(self, old, tb, coef, sptr, sfirst) -> None:
        """Pieces `old`... (and their sub-pieces) moved to the front of the
        arrays `tb`, `coef`, `sptr`, `sfirst` (the store's own, or a larger
        store's), the first `old` dropped."""
        n = self._n
        tb[:n - old + 1] = self._tb[old:n + 1]
        coef[:n - old] = self._coef[old:n]
        lo = int(self._sptr[old])
        sptr[:n - old + 1] = self._sptr[old:n + 1] - lo
        self._n = n - old
        self._dropped += old
        if self._ns:
            ns = self._ns
            sf = self._sfirst[old:n]
            sfirst[:n - old] = np.where(sf >= 0, sf - lo, -1)
            keep = ns - lo
            self._skey[:keep] = self._skey[lo:ns] - old * self.nrows
            for name in ("_sta", "_stb", "_scoef"):
                a = getattr(self, name)
                a[:keep] = a[lo:ns]
            self._ns = keep

    def representative(self, k: int) -> int:
        """The channel whose row channel k reads."""
        if self.representatives is None:
            return int(k)
        return int(self.representatives[self._chan[k]])

    def unshared(self, values: np.ndarray) -> int | None:
        """First channel whose `values` (nchannels, ...) differ from its
        representative's beyond rounding, or None."""
        if self.representatives is None or self.nchannels == 0:
            return None
        v = values.reshape(self.nchannels, -1)
        return first_mismatch(v, v[self.representatives][self._chan])

    def advance(self, idx, si):
        """Piece numbers `idx` moved forward until each piece holds si
        (never backward)."""
        n, tb = self._n, self._tb
        idx = idx.copy()
        while True:
            move = tb[idx + 1] <= si
            move &= idx < n - 1
            if not move.any():
                return idx
            idx += move

    def read_rows(self, rows_t: np.ndarray, shifts: np.ndarray,
                  tau: np.ndarray, start: np.ndarray,
                  nxt: np.ndarray | None = None) -> np.ndarray:
        """Values z_k(rows_t[r] - tau[k]), shape (m, nchannels).

        The piece is chosen with the index time ``rows_t[r] - tau[k] +
        shifts[r]``, walking forward from the cursor `start` (see
        `cursor`); compiled for many channels, else `read_sorted` (rows
        increasing) or the general read.  `nxt`, compiled reads only:
        receives the piece of each channel's last row.
        """
        rows_t = np.ascontiguousarray(rows_t, dtype=float)
        shifts = np.ascontiguousarray(shifts, dtype=float)
        if self.compiled:
            out = np.empty((rows_t.size, self.nchannels))
            kernels.read_rows(self._tb, self._n, self._coef, self._chan,
                              tau, rows_t, shifts, start, out, self._sub(),
                              nxt=nxt)
            return out
        s = rows_t[:, None] - tau
        si = s + shifts[:, None]
        if rows_t.size > 1 and np.all(np.diff(rows_t + shifts) >= 0):
            return self.read_sorted(s, si, start)
        return self(s, si, start=start)

    def stage_reader(self, tau: np.ndarray):
        """``read(rows_t, shifts, start, nxt)``: `read_rows` with `nxt`,
        for rows_t and shifts that are contiguous float arrays, as one
        call of the compiled loop (in this thread); None when the reads
        are not compiled or are shared between threads."""
        nch = self.nchannels
        fn = kernels.compiled_read() if self.compiled and \
            nch < kernels.MIN_CHANNELS_THREADED else None
        if fn is None:
            return None
        chan = self._chan

        def read(rows_t, shifts, start, nxt):
            out = np.empty((rows_t.size, nch))
            fn(self._tb, self._n, self._coef, chan, tau, rows_t, shifts,
               None, None, start, nxt, out, 0, nch, *self._sub())
            return out
        return read

    def reduced_reader(self, tau: np.ndarray, M):
        """``read(rows_t, shifts, start, nxt) -> V``: the rows
        ``V[r] = M @ read_rows(...)[r]`` in one compiled pass that forms no
        channel values (`kernels.read_reduced`; M holds each channel once,
        see `kernels.reads_each_once`); None when the reads are not
        compiled or M is not in that form."""
        if not (self.compiled and kernels.reads_each_once(M,
                                                          self.nchannels)):
            return None
        chan, nv = self._chan, M.shape[0]
        unit = kernels.unit_values(M)

        def read(rows_t, shifts, start, nxt):
            V = np.empty((rows_t.size, nv))
            kernels.read_reduced(self._tb, self._n, self._coef, chan, tau,
                                 rows_t, shifts, start, M, V, self._sub(),
                                 nxt, unit)
            return V
        return read

    def read_at(self, s: np.ndarray, s_index: np.ndarray, chans: np.ndarray,
                start: np.ndarray | None) -> np.ndarray:
        """As ``self(s, s_index, start=start, chans=chans)``, s (m, k) for
        the channels `chans` (k,), compiled for many channels."""
        if self.compiled and start is not None and s.shape[1]:
            s = np.ascontiguousarray(s, dtype=float)
            out = np.empty_like(s)
            kernels.read_rows(self._tb, self._n, self._coef,
                              self._chan[chans], np.zeros(s.shape[1]),
                              _EMPTY, _EMPTY,
                              np.array(start, dtype=np.int64), out,
                              self._sub(), times=(s, np.ascontiguousarray(
                                  s_index, dtype=float)))
            return out
        return self(s, s_index, start=start, chans=chans)

    def _sub(self):
        ns = self._ns
        if not ns:
            # (no sub-pieces: the same empty arrays, without four slices)
            return (self._sptr, self._sfirst) + self._no_sub
        return (self._sptr, self._sfirst, self._skey[:ns], self._sta[:ns],
                self._stb[:ns], self._scoef[:ns])

    def _split(self, val, s, si, idx, rows):
        """`val` with the values of the rows split into sub-pieces
        replaced: idx, rows broadcast with s and si."""
        ns = self._ns
        if ns == 0:
            return val
        sptr, sfirst, skey, sta, stb, scoef = self._sub()
        idx = np.broadcast_to(idx, s.shape).ravel()
        rows = np.broadcast_to(rows, s.shape).ravel()
        pos = np.full(idx.size, -1, dtype=np.int64)
        has = np.flatnonzero(sptr[idx] < sptr[idx + 1])
        pos[has] = sfirst[idx[has], rows[has]]
        hit = np.flatnonzero(pos >= 0)
        if hit.size == 0:
            return val
        key = idx[hit] * self.nrows + rows[hit]
        val = np.ascontiguousarray(val)        # (a view for the writes)
        vf, sf, sif = val.reshape(-1), s.ravel()[hit], si.ravel()[hit]
        # the row's sub-pieces are contiguous, sorted by start: walk all
        # hits forward together to the last one starting at or before si
        e = pos[hit]
        end = np.searchsorted(skey, key, side="right")
        for _ in range(int(np.max(end - e)) - 1):
            nxt = np.minimum(e + 1, ns - 1)
            move = (e + 1 < end) & (sta[nxt] <= sif)
            if not move.any():
                break
            e += move
        th = sf - sta[e]
        th /= stb[e] - sta[e]
        np.maximum(th, 0.0, out=th)
        np.minimum(th, 1.0, out=th)
        d = self.degree
        v = th * scoef[e, d]
        for j in range(d - 1, 0, -1):
            v += scoef[e, j]
            v *= th
        v += scoef[e, 0]
        vf[hit] = v
        return val

    def advance_to(self, idx: np.ndarray, t_now: float,
                   tau: np.ndarray) -> np.ndarray:
        """Cursors `idx` moved forward to the pieces holding t_now - tau
        (in place when compiled)."""
        if self.compiled:
            kernels.advance(self._tb, self._n, idx, float(t_now), tau)
            return idx
        return self.advance(idx, t_now - tau)

    def read_sorted(self, s: np.ndarray, s_index: np.ndarray,
                    start: np.ndarray) -> np.ndarray:
        """As ``self(s, s_index, start)`` for times s (m, nchannels) that
        increase down the rows for every channel (the stages of one step).

        The channels whose rows all fall in one piece (most of them) read
        its coefficients once; the others take the general path.
        """
        first = self.advance(start, s_index[0])
        last = self.advance(first, s_index[-1])
        same = first == last
        if not same.all():
            out = np.empty_like(s)
            k2 = np.flatnonzero(~same)
            out[:, k2] = self(s[:, k2], s_index[:, k2], start=first[k2],
                              chans=k2)
            k1 = np.flatnonzero(same)
            if k1.size:
                out[:, k1] = self._one_piece(s[:, k1], s_index[:, k1],
                                             first[k1], k1)
            return out
        return self._one_piece(s, s_index, first, None)

    def _one_piece(self, s, si, p, chans):
        tb = self._tb
        d1 = self.degree + 1
        rows = self._chan if chans is None else self._chan[chans]
        c = np.take(self._coef.reshape(-1, d1), p * self.nrows + rows,
                    axis=0).T                   # (deg+1, k), one read
        t0 = tb[p]
        theta = s - t0
        theta /= tb[p + 1] - t0
        np.maximum(theta, 0.0, out=theta)
        np.minimum(theta, 1.0, out=theta)
        val = theta * c[self.degree]
        for j in range(self.degree - 1, 0, -1):
            val += c[j]
            val *= theta
        val += c[0]
        return self._split(val, s, si, p, rows)

    def __call__(self, s: np.ndarray, s_index: np.ndarray | None = None,
                 start: np.ndarray | None = None, chans=None) -> np.ndarray:
        """Values at times `s`, shape (..., nchannels), channel k at s[..., k].

        `s_index` (same shape), when given, is used to choose the piece:
        shifted slightly towards the interior of the caller's step, it
        selects the correct side of a breakpoint that `s` hits up to
        rounding.  `start` (nchannels,), when given, is a piece index per
        channel known to start at or before every `s_index` of that
        channel (see `cursor`): the piece is then found by advancing from
        it, which is much cheaper than a binary search for many channels.
        `chans` (k,), when given, names the channels of the last axis (a
        subset).
        """
        n = self._n
        tb = self._tb[:n + 1]
        si = s if s_index is None else s_index
        if start is None:
            idx = np.searchsorted(tb, si, side="right")
            idx -= 1
            np.maximum(idx, 0, out=idx)
        else:
            idx = np.broadcast_to(start, si.shape).copy()
            nxt = tb[np.minimum(idx + 1, n)]
            while True:
                move = (nxt <= si) & (idx < n - 1)
                if not move.any():
                    break
                idx += move
                nxt = tb[idx + 1]
        np.minimum(idx, n - 1, out=idx)
        t0 = tb[idx]
        theta = s - t0
        theta /= tb[idx + 1] - t0
        np.maximum(theta, 0.0, out=theta)
        np.minimum(theta, 1.0, out=theta)
        flat = idx * self.nrows
        flat += self._chan if chans is None else self._chan[chans]
        c = np.take(self._coef.reshape(-1, self.degree + 1), flat.ravel(),
                    axis=0)
        c = c.reshape(idx.shape + (self.degree + 1,))
        val = c[..., self.degree].copy()
        for j in range(self.degree - 1, -1, -1):
            val *= theta
            val += c[..., j]
        rows = self._chan if chans is None else self._chan[chans]
        return self._split(val, s, si, idx, rows)

    def cursor(self, s: np.ndarray) -> np.ndarray:
        """Per-channel index of the piece containing s[k] (binary search)."""
        n = self._n
        idx = np.searchsorted(self._tb[:n + 1], s, side="right") - 1
        return np.clip(idx, 0, n - 1)

    @property
    def shifted(self) -> int:
        """Number of pieces discarded so far (to keep cursors valid)."""
        return self._dropped
