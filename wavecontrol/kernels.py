"""Compiled loops of the channel-history reads (numba), for many channels.

Reading the delayed values of a step is, per channel, a walk forward from
the channel's current piece and a Horner evaluation per stage time.  In
numpy this takes a dozen passes over (stages x channels) temporaries and a
scatter/gather for the channels whose stage times straddle a piece; for
tens of thousands of channels those passes cost more than the rest of the
step.  One compiled loop per channel does the same arithmetic in the same
order (results are bit-identical to `ChannelHistory`'s numpy reads) with no
temporaries.

numba compiles the loops on first use and caches the machine code next to
this file (about 1 s once per installation; about 0.3 s to import numba and
load the cached code in a new process), so they are used only above
`MIN_CHANNELS` channels, where they pay for themselves within a few
hundred steps.  Without numba every read takes the numpy path.  Reads of
very many channels are shared between threads on disjoint channel ranges
(the compiled loop releases the GIL; the threads live for one read, so
nothing is left running across a fork).
"""

from __future__ import annotations

import _thread
import os

import numpy as np

__all__ = ["MIN_CHANNELS", "MIN_CHANNELS_THREADED", "available",
           "read_rows", "advance"]

#: channels from which `ChannelHistory` uses the compiled reads
MIN_CHANNELS = 2048
#: channels from which a read is shared between threads (the loop releases
#: the GIL; one short-lived thread per extra core, at most 4 threads, or
#: the number in the environment variable WAVECONTROL_THREADS)
MIN_CHANNELS_THREADED = 8192


def _nthreads() -> int:
    env = os.environ.get("WAVECONTROL_THREADS")
    if env:
        try:
            return max(1, int(env))
        except ValueError:
            raise ValueError(f"WAVECONTROL_THREADS must be a whole number "
                             f">= 1; got {env!r}") from None
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:                  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return min(cores, 4)


_state = {"loaded": False, "read": None, "advance": None}


def _value(s, a, b, c0, c1, c2, c3, c4):
    # the quartic of a piece [a, b] at time s (local time clipped to the
    # piece), in the order of `ChannelHistory`'s numpy reads (inlined into
    # `_read` by `_load`)
    th = s - a
    th /= b - a
    if th < 0.0:
        th = 0.0
    elif th > 1.0:
        th = 1.0
    v = th * c4
    v += c3
    v *= th
    v += c2
    v *= th
    v += c1
    v *= th
    v += c0
    return v


def _read(tb, n, coef, rows, tau, rows_t, shifts, S, SI, cur, nxt, out, k0,
          k1, sptr, sfirst, skey, sta, stb, scoef):
    # the loop of `read_rows` over channels k0 <= k < k1 (compiled by
    # `_load`); a piece's bounds and coefficients (or those of this row's
    # sub-piece, if the piece has any) are loaded once for the rows that
    # fall in it.  Times rows_t[r] - tau[k], or S[r, k]
    # (index times SI) when S is given (numba compiles the two cases
    # apart: the `S is None` tests are resolved at compile time); nxt[k]:
    # the piece of the last row
    if S is None:
        m = rows_t.size
    else:
        m = S.shape[0]
    nrows = coef.shape[1]
    ns = skey.size
    # rows in increasing order (stage times): a channel whose first and
    # last rows fall in one piece without sub-pieces reads it in a loop
    # with no per-row branches (most channels)
    ordered = S is None and m > 0
    if ordered:
        for r in range(m - 1):
            if rows_t[r + 1] + shifts[r + 1] <= rows_t[r] + shifts[r]:
                ordered = False
    for k in range(k0, k1):
        q = rows[k]
        p0 = cur[k]
        p = p0
        tk = tau[k]
        if ordered:
            s = rows_t[0] - tk
            si = s + shifts[0]
            while p < n - 1 and tb[p + 1] <= si:
                p += 1
            b = tb[p + 1]
            s = rows_t[m - 1] - tk
            si = s + shifts[m - 1]
            if (p == n - 1 or si < b) and sptr[p] == sptr[p + 1]:
                a = tb[p]
                c0 = coef[p, q, 0]
                c1 = coef[p, q, 1]
                c2 = coef[p, q, 2]
                c3 = coef[p, q, 3]
                c4 = coef[p, q, 4]
                for r in range(m):
                    s = rows_t[r] - tk
                    out[r, k] = _value(s, a, b, c0, c1, c2, c3, c4)
                nxt[k] = p
                continue
            if p < n - 1 and si < tb[p + 2] and sptr[p] == sptr[p + 2]:
                # one piece boundary among the rows, no sub-pieces: both
                # pieces loaded once, each row takes its side
                a = tb[p]
                d0 = coef[p, q, 0]
                d1 = coef[p, q, 1]
                d2 = coef[p, q, 2]
                d3 = coef[p, q, 3]
                d4 = coef[p, q, 4]
                b2 = tb[p + 2]
                e0 = coef[p + 1, q, 0]
                e1 = coef[p + 1, q, 1]
                e2 = coef[p + 1, q, 2]
                e3 = coef[p + 1, q, 3]
                e4 = coef[p + 1, q, 4]
                for r in range(m):
                    s = rows_t[r] - tk
                    si = s + shifts[r]
                    if si < b:
                        lo = a
                        hi = b
                        c0, c1, c2, c3, c4 = d0, d1, d2, d3, d4
                    else:
                        lo = b
                        hi = b2
                        c0, c1, c2, c3, c4 = e0, e1, e2, e3, e4
                    out[r, k] = _value(s, lo, hi, c0, c1, c2, c3, c4)
                nxt[k] = p + 1 if si >= b else p
                continue
            p = p0
        a = b = c0 = c1 = c2 = c3 = c4 = 0.0
        pb = -np.inf                            # no piece loaded yet
        prev = -np.inf
        key = e = -1
        for r in range(m):
            if S is None:
                s = rows_t[r] - tk
                si = s + shifts[r]
            else:
                s = S[r, k]
                si = SI[r, k]
            if si < prev:                       # rows out of order
                p = p0
                pb = -np.inf
            prev = si
            load = False
            if pb == -np.inf or (pb <= si and p < n - 1):
                while p < n - 1 and tb[p + 1] <= si:
                    p += 1
                pb = tb[p + 1]
                e = -1
                if sptr[p] < sptr[p + 1]:
                    e = sfirst[p, q]
                    key = p * nrows + q
                load = True
            if e >= 0:
                # this row's own sub-pieces of the piece: walk forward
                while e + 1 < ns and skey[e + 1] == key and sta[e + 1] <= si:
                    e += 1
                    load = True
            if load:
                if e >= 0:
                    a = sta[e]
                    b = stb[e]
                    c0 = scoef[e, 0]
                    c1 = scoef[e, 1]
                    c2 = scoef[e, 2]
                    c3 = scoef[e, 3]
                    c4 = scoef[e, 4]
                else:
                    a = tb[p]
                    b = pb
                    c0 = coef[p, q, 0]
                    c1 = coef[p, q, 1]
                    c2 = coef[p, q, 2]
                    c3 = coef[p, q, 3]
                    c4 = coef[p, q, 4]
            out[r, k] = _value(s, a, b, c0, c1, c2, c3, c4)
        nxt[k] = p


def _advance(tb, n, cur, t_now, tau):
    # the loop of `advance`
    for k in range(tau.size):
        p = cur[k]
        si = t_now - tau[k]
        while p < n - 1 and tb[p + 1] <= si:
            p += 1
        cur[k] = p


def _load():
    if _state["loaded"]:
        return
    _state["loaded"] = True
    if os.environ.get("WAVECONTROL_NO_JIT"):
        return
    try:
        from numba import njit
    except ImportError:                     # pragma: no cover - dependency
        return
    # the helper first, as a compiled function under its own name, so that
    # `_read` (which calls it) compiles with it inlined
    global _value
    try:
        _value = njit(cache=True, inline="always")(_value)
    except RuntimeError:                    # pragma: no cover
        _value = njit(inline="always")(_value)
    for name, fn in (("read", _read), ("advance", _advance)):
        try:
            _state[name] = njit(cache=True, nogil=True)(fn)
        except RuntimeError:                # pragma: no cover
            # no writable cache location: compile in every process
            _state[name] = njit(nogil=True)(fn)


def available() -> bool:
    """Whether the compiled reads can be used (numba importable and not
    switched off by the environment variable ``WAVECONTROL_NO_JIT``)."""
    _load()
    return _state["read"] is not None


def read_rows(tb, n, coef, rows, tau, rows_t, shifts, cur, out, sub,
              times=None, nxt=None):
    """Delayed values at stage times: ``out[r, k] = z_k(rows_t[r] - tau[k])``,
    channel k's signal being stored in row ``rows[k]`` of `coef`.

    The piece of row r is found walking forward from ``cur[k]`` with the
    index time ``rows_t[r] - tau[k] + shifts[r]``; local times are clipped
    to the piece as in `ChannelHistory.__call__`.  All arrays contiguous:
    tb (cap + 1,), coef (cap, nrows, 5), rows (nchannels,) int64,
    tau (nchannels,), rows_t and shifts (m,), cur (nchannels,) int64,
    out (m, nchannels); ``sub = (ptr, first, keys, starts, ends, coefs)``
    the history's sub-pieces (see `ChannelHistory.append`; piece p's are
    ``ptr[p] <= e < ptr[p + 1]``, row q's first one ``first[p, q]``, -1
    if none, for the pieces that have some).  ``times = (S, SI)``, optional: read
    channel k at the times S[:, k] (index times SI[:, k]), arrays
    (m, nchannels), instead (rows_t, shifts and tau are then not used).
    ``nxt`` (nchannels,) int64, optional: receives each channel's piece of
    the last row (the cursor for the next step when that row is its end).
    """
    fn = _state["read"]
    nd = rows.size
    S, SI = (None, None) if times is None else times
    if nxt is None:
        nxt = np.empty(nd, dtype=np.int64)
    nt = _nthreads() if nd >= MIN_CHANNELS_THREADED else 1
    if nt == 1:
        fn(tb, n, coef, rows, tau, rows_t, shifts, S, SI, cur, nxt, out, 0,
           nd, *sub)
        return
    # disjoint channel ranges, one per thread (the arrays are only read,
    # and `out` is written in disjoint columns)
    cuts = [nd * j // nt for j in range(nt + 1)]
    args = (tb, n, coef, rows, tau, rows_t, shifts, S, SI, cur, nxt, out)
    _in_threads(fn, args, cuts, sub)


def _in_threads(fn, args, cuts, sub):
    """fn(*args, cuts[j], cuts[j + 1], *sub) for every j, the first range
    in this thread and the others in new threads, joined before returning
    (their errors re-raised here).  Low-level threads: `threading.Thread`
    waits until a new thread runs, about 0.4 ms a read here."""
    done, errors = [], []

    def run(j, lock):
        try:
            fn(*args, cuts[j], cuts[j + 1], *sub)
        except BaseException as exc:        # pragma: no cover - defensive
            errors.append(exc)
        finally:
            lock.release()

    for j in range(1, len(cuts) - 1):
        lock = _thread.allocate_lock()
        lock.acquire()
        _thread.start_new_thread(run, (j, lock))
        done.append(lock)
    try:
        fn(*args, cuts[0], cuts[1], *sub)
    finally:
        for lock in done:
            lock.acquire()
    if errors:                              # pragma: no cover - defensive
        raise errors[0]


def advance(tb, n, cur, t_now, tau):
    """Move every ``cur[k]`` forward (in place) to the piece holding
    ``t_now - tau[k]``."""
    _state["advance"](tb, n, cur, t_now, tau)
