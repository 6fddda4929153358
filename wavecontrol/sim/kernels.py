"""Compiled loops of the channel-history reads.

Reading the delayed values of a step is, per channel, a walk forward from
the channel's current piece and a Horner evaluation per stage time.  In
numpy this takes a dozen passes over (stages x channels) temporaries and a
scatter/gather for the channels whose stage times straddle a piece; for
tens of thousands of channels those passes cost more than the rest of the
step.  One compiled loop per channel (the C extension `wavecontrol.sim._reads`,
built at install) does the same arithmetic in the same order, with
floating-point contraction off, so that its results are bit-identical to
`ChannelHistory`'s numpy reads; it needs no temporaries.

The extension is optional: where it was not built (no C compiler at
install) or is switched off by the environment variable
``WAVECONTROL_NO_COMPILED``, every read takes the numpy path (and a large
history warns once if the extension is missing).  Otherwise it serves
every history from `MIN_CHANNELS` channels on (one: a call costs a few
microseconds, 10-30 times less than the numpy read of the same rows, at
any size).  Reads of very many channels are shared between threads on
disjoint channel ranges (the loop releases the GIL; the threads live for
one read, so nothing is left running across a fork).

The same loop reads the sums ``M @ w`` of a sparse map that holds each
channel once (`read_reduced`: a system's ``delayed_input_map``) without
forming w; the module also holds the network coupling's product
(`coupling`), the store of a piece of state entries (`store_piece`) and
the loader of the optional extensions (`load_extension`).
"""

from __future__ import annotations

import _thread
import importlib
import os
import warnings
from typing import Any

import numpy as np

__all__ = ["MIN_CHANNELS", "MIN_CHANNELS_THREADED", "WARN_CHANNELS",
           "compiled_read",
           "CompiledReadsMissing", "available", "warn_if_missing",
           "read_rows", "read_reduced", "advance", "coupling",
           "unit_values", "reads_each_once", "store_piece",
           "load_extension"]

#: channels from which `ChannelHistory` uses the compiled reads (every
#: history; the tests raise it to reach the numpy reads)
MIN_CHANNELS = 1
#: channels from which a read is shared between threads (the loop releases
#: the GIL; one short-lived thread per extra core, at most 4 threads, or
#: the number in the environment variable WAVECONTROL_THREADS)
MIN_CHANNELS_THREADED = 8192


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _nthreads() -> int:
    """Threads of a shared read: WAVECONTROL_THREADS (at most the cores
    this process may use; more is capped, with a warning), else one per
    core up to 4."""
    cores = _cores()
    env = os.environ.get("WAVECONTROL_THREADS")
    if env:
        try:
            n = int(env)
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"WAVECONTROL_THREADS must be a whole number "
                             f">= 1; got {env!r}")
        if n > cores:
            warnings.warn(f"WAVECONTROL_THREADS={n} is more than the {cores} "
                          f"core(s) this process may use; using {cores}",
                          RuntimeWarning, stacklevel=3)
            return cores
        return n
    return min(cores, 4)


_state: dict[str, Any] = {
    "loaded": False, "read": None, "advance": None, "coupling": None,
    "reduced": None, "store": None, "why": None, "warned": False}

#: channels from which a history read in numpy because the extension is
#: missing (not switched off) warns, once per process
WARN_CHANNELS = 2048


class CompiledReadsMissing(UserWarning):
    """The compiled reads were not built: large networks run slower."""


def warn_if_missing(nchannels: int) -> None:
    """Warn once if a history of `nchannels` channels (at least
    `WARN_CHANNELS`) must read in numpy because the extension could not be
    imported (not when it is switched off on purpose)."""
    _load()
    if (_state["read"] is None and _state["why"] is not None
            and not _state["warned"] and nchannels >= WARN_CHANNELS):
        _state["warned"] = True
        warnings.warn(
            f"wavecontrol's compiled delay-line reads are missing "
            f"({_state['why']}): the {nchannels} channels are read in numpy, "
            f"several times slower.  Reinstall wavecontrol from its source "
            f"where a C compiler and the Python headers are (in a checkout: "
            f"pip install --force-reinstall --no-deps .), or set "
            f"WAVECONTROL_NO_COMPILED=1 to read in numpy without this "
            f"warning.", CompiledReadsMissing, stacklevel=3)


def load_extension(name: str):
    """``(module, why)``: the compiled extension ``wavecontrol.sim.<name>``
    and None, or None and why it cannot be used (None when switched off on
    purpose by the environment variable ``WAVECONTROL_NO_COMPILED``)."""
    if os.environ.get("WAVECONTROL_NO_COMPILED"):
        return None, None
    try:
        return importlib.import_module(f"{__package__}.{name}"), None
    except ImportError as exc:
        return None, str(exc)


def _load():
    if _state["loaded"]:
        return
    _state["loaded"] = True
    _reads, _state["why"] = load_extension("_reads")
    if _reads is None:
        return
    _state["read"] = _reads.read
    _state["advance"] = _reads.advance
    _state["coupling"] = _reads.coupling
    _state["reduced"] = _reads.reduced
    _state["store"] = _reads.store


def available() -> bool:
    """Whether the compiled reads can be used (the extension was built and
    is not switched off by the environment variable
    ``WAVECONTROL_NO_COMPILED``)."""
    _load()
    return _state["read"] is not None


def compiled_read():
    """The compiled read itself (the arguments of `read_rows`' one-thread
    call), or None when it cannot be used."""
    _load()
    return _state["read"]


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
    # the channels in chunks that the threads take in turn from a shared
    # counter (a thread that starts late takes fewer; the arrays are only
    # read, and `out` is written in disjoint columns)
    counter = np.zeros(1, dtype=np.int64)
    chunk = max(256, nd // (8 * nt))
    args = (tb, n, coef, rows, tau, rows_t, shifts, S, SI, cur, nxt, out, 0,
            nd, *sub, counter, chunk)
    _in_threads(fn, args, nt)


def read_reduced(tb, n, coef, rows, tau, rows_t, shifts, cur, M, V, sub,
                 nxt, unit=False):
    """``V[r] = M @ W[r]`` for the delayed values W (m, nchannels) that
    `read_rows` would give, without forming W: M a CSR matrix (nv,
    nchannels) that holds each channel once (see `reads_each_once`), V
    (m, nv) written; each sum from 0 over the row's entries in stored
    order, as scipy's product, so V equals ``(M @ W.T).T`` to the bit.
    `nxt` receives the cursors as in `read_rows`; `unit`: every value of
    M is 1 (not read).  Rows of M shared between threads for many
    channels."""
    fn = _state["reduced"]
    nv = V.shape[1]
    args = (tb, n, coef, rows, tau, rows_t, shifts, M.indptr, M.indices,
            cur, nxt, V, 0, nv, *sub, None if unit else M.data)
    nt = _nthreads() if rows.size >= MIN_CHANNELS_THREADED else 1
    if nt == 1:
        fn(*args)
        return
    counter = np.zeros(1, dtype=np.int64)
    _in_threads(fn, args + (counter, max(64, nv // (8 * nt))), nt)


def store_piece(slab, x, Q) -> None:
    """``slab[:, 0] = x; slab[:, 1:] = Q`` (a history piece (nrows, 5)
    from the states x and their dense output Q (nrows, 4)), in one
    compiled pass where the extension is built, else in numpy; the same
    values either way."""
    _load()
    fn = _state["store"]
    if fn is None or not (x.flags.c_contiguous and Q.flags.c_contiguous
                          and slab.flags.c_contiguous):
        slab[:, 0] = x
        slab[:, 1:] = Q
        return
    fn(slab, x, Q)


def reads_each_once(M, nchannels) -> bool:
    """Whether the sparse matrix M (rows, nchannels) stores each channel
    exactly once (CSR with int32 indices and float64 values): the form
    `read_reduced` takes (every channel read, and its cursor moved, once)."""
    _load()
    if not (_state["reduced"] is not None and M.format == "csr"
            and M.shape[1] == nchannels and M.nnz == nchannels
            and M.indptr.dtype == np.int32 and M.indices.dtype == np.int32
            and M.data.dtype == np.float64):
        return False
    idx = M.indices
    return bool(idx.size == 0 or (idx.min() >= 0 and idx.max() < nchannels
                                  and np.all(np.bincount(
                                      idx, minlength=nchannels) == 1)))


def _in_threads(fn, args, nt):
    """fn(*args) in this thread and in nt - 1 new ones, joined before
    returning (their errors re-raised here).  Low-level threads:
    `threading.Thread` waits until a new thread runs, about 0.4 ms a read
    here."""
    done, errors = [], []

    def run(lock):
        try:
            fn(*args)
        except BaseException as exc:        # pragma: no cover - defensive
            errors.append(exc)
        finally:
            lock.release()

    for _ in range(nt - 1):
        lock = _thread.allocate_lock()
        lock.acquire()
        _thread.start_new_thread(run, (lock,))
        done.append(lock)
    try:
        fn(*args)
    finally:
        for lock in done:
            lock.acquire()
    if errors:                              # pragma: no cover - defensive
        raise errors[0]


def advance(tb, n, cur, t_now, tau):
    """Move every ``cur[k]`` forward (in place) to the piece holding
    ``t_now - tau[k]``."""
    _state["advance"](tb, n, cur, t_now, tau)


def coupling(A, d, w, y, unit=False):
    """``A @ w + d * y`` (A a scipy CSR matrix, d, w, y 1-D float arrays)
    in one compiled pass, bit-identical to scipy's product followed by
    numpy's ``+= d * y``; None where the compiled loop does not apply
    (the extension missing or switched off, indices other than int32,
    arrays not contiguous float64 or not shaped to A: the caller then
    computes it in scipy, which reports any misfit).  `unit`: the caller
    knows that every stored value of A is 1 (`unit_values`); they are then
    not read."""
    _load()
    fn = _state["coupling"]
    if fn is None:
        return None
    n, ncols = A.shape
    if (A.indptr.dtype != np.int32 or A.indices.dtype != np.int32
            or A.data.dtype != np.float64
            or not _vector(w, ncols) or not _vector(y, n)
            or not _vector(d, n)):
        return None
    out = np.empty(n)
    fn(A.indptr, A.indices, None if unit else A.data, w, d, y, out)
    return out


def unit_values(A) -> bool:
    """Whether every stored value of the sparse matrix A is 1 (then
    `coupling` may skip reading them)."""
    return bool(A.data.dtype == np.float64 and np.all(A.data == 1.0))


def _vector(v, size):
    return (isinstance(v, np.ndarray) and v.dtype == np.float64
            and v.shape == (size,) and v.flags.c_contiguous)
