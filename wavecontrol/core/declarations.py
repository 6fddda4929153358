"""Checks of the structure a `DelaySystem` may declare about itself (shared
channel entries, entries and outputs as linear maps of the states, blocks
of states coupled only through the delay lines), each error naming the
declaration and what it got.  `simulate` relies on these promises and
checks them again at t0."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__: list[str] = []


def _check_shared(shared, nd):
    if shared is None:
        return None
    a = np.asarray(shared)
    if a.shape != (nd,) or (nd and not np.issubdtype(a.dtype, np.integer)):
        raise ValueError(f"shared_entries must be {nd} integers (one "
                         f"representative channel per channel); got shape "
                         f"{a.shape}, dtype {a.dtype}")
    a = a.astype(np.int64)
    k = np.arange(nd)
    bad = np.flatnonzero((a < 0) | (a > k))
    if bad.size:
        raise ValueError(f"shared_entries[{bad[0]}] = {a[bad[0]]}: each "
                         "channel's representative must be itself or an "
                         "earlier channel")
    bad = np.flatnonzero(a[a] != a)
    if bad.size:
        raise ValueError(f"shared_entries[{bad[0]}] = {a[bad[0]]} names "
                         f"channel {a[bad[0]]}, which is not its own "
                         "representative")
    a.setflags(write=False)
    return a


def _check_state_map(M, n, nx, name="entry_map", what="channels"):
    """A declared map of the states (entry_map, state_output_map) as CSR."""
    if M is None:
        return None
    try:
        M = sp.csr_matrix(M, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a numeric (n{what}, nstates) "
                        f"matrix: {exc}") from None
    if M.shape != (n, nx):
        raise ValueError(f"{name} has shape {M.shape}; the system has "
                         f"{n} {what} and {nx} states, so it needs "
                         f"({n}, {nx})")
    if not np.all(np.isfinite(M.data)):
        raise ValueError(f"{name} has entries that are not finite")
    return M


def _first_missing(a, b):
    """The smallest of the whole numbers `a` that is not among `b` (block
    numbers >= 0), or None; by a table of the numbers when they are not
    much larger than the arrays (a sort of the 4 x 10^5 channels' blocks
    costs a tenth of a second)."""
    if not a.size:
        return None
    a = a.astype(np.int64, copy=False)
    top = int(max(a.max(), b.max(initial=-1))) + 1
    if a.min() < 0 or top > 4 * (a.size + b.size) + 64:
        miss = np.setdiff1d(a, b)
    else:
        has = np.zeros(top, dtype=bool)
        has[b] = True
        miss = a[~has[a]]
    return int(miss.min()) if miss.size else None


def _check_state_blocks(blocks, nd, nx, nu, entry_map):
    if blocks is None:
        return None
    try:
        parts = tuple(blocks)
    except TypeError:
        parts = ()
    if len(parts) not in (2, 3):
        raise TypeError("state_blocks must be a pair (state_block, "
                        "channel_block) of integer arrays, or a triple "
                        "with the time-dependent blocks")
    sb, cb, timed = parts[0], parts[1], parts[2:]
    out = []
    for name, a, n in (("state_block", sb, nx), ("channel_block", cb, nd)):
        a = np.asarray(a)
        if a.shape != (n,) or (n and not np.issubdtype(a.dtype, np.integer)):
            raise ValueError(f"state_blocks: {name} must be {n} integers "
                             f"(one block number per "
                             f"{'state' if name[0] == 's' else 'channel'});"
                             f" got shape {a.shape}, dtype {a.dtype}")
        if n and a.min() < 0:
            raise ValueError(f"state_blocks: {name} has the negative block "
                             f"number {a.min()}")
        a = a.astype(np.int64)
        a.setflags(write=False)
        out.append(a)
    missing = _first_missing(out[1], out[0])
    if missing is not None:
        raise ValueError(f"state_blocks: channels are received by block "
                         f"{missing}, which has no states")
    if timed:
        tb = np.asarray(timed[0])
        if tb.ndim != 1 or (tb.size and not np.issubdtype(tb.dtype,
                                                          np.integer)):
            raise ValueError(f"state_blocks: the time-dependent blocks must "
                             f"be a list of block numbers; got shape "
                             f"{tb.shape}, dtype {tb.dtype}")
        unknown = _first_missing(tb, out[0])
        if unknown is not None:
            raise ValueError(f"state_blocks: time-dependent block "
                             f"{unknown} has no states")
        tb = np.unique(tb).astype(np.int64)
        tb.setflags(write=False)
        out.append(tb)
    if nu:
        raise ValueError(f"state_blocks needs a core without external "
                         f"inputs (it has {nu}): a block's derivative may "
                         "depend only on its states and delayed values")
    if entry_map is not None and entry_map.nnz:
        rows = np.repeat(np.arange(nd), np.diff(entry_map.indptr))
        blk = out[0][entry_map.indices]
        lo = np.full(nd, np.iinfo(np.int64).max)
        hi = np.full(nd, -1)
        np.minimum.at(lo, rows, blk)
        np.maximum.at(hi, rows, blk)
        bad = np.flatnonzero((hi >= 0) & (lo != hi))
        if bad.size:
            k = bad[0]
            raise ValueError(
                f"state_blocks: entry_map row {k} reads the states of blocks "
                f"{lo[k]} and {hi[k]}; each channel entry must be a map of "
                "one block's states")
    return tuple(out)


def _check_input_map(pair, nd):
    """A declared (M, rhs) pair of `delayed_input_map`: M as CSR (nv, nd)
    with finite entries, rhs callable."""
    if pair is None:
        return None
    try:
        M, rhs = pair
    except (TypeError, ValueError):
        raise TypeError("delayed_input_map must be a pair (M, rhs): the "
                        "sparse matrix through which the delayed values "
                        "enter and the derivative rhs(t, x, u, M @ w)"
                        ) from None
    if not callable(rhs):
        raise TypeError(f"delayed_input_map: rhs must be callable as "
                        f"rhs(t, x, u, v); got {type(rhs).__name__}")
    try:
        M = sp.csr_matrix(M, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"delayed_input_map: M must be a numeric (nv, "
                        f"nchannels) matrix: {exc}") from None
    if M.ndim != 2 or M.shape[1] != nd:
        raise ValueError(f"delayed_input_map: M has shape {M.shape}; the "
                         f"system has {nd} channels, so it needs (nv, {nd})")
    if not np.all(np.isfinite(M.data)):
        raise ValueError("delayed_input_map: M has entries that are not "
                         "finite")
    if M.indices.dtype != np.int32 and max(M.nnz, *M.shape) < 2 ** 31:
        # (the compiled reads of the sums take int32 indices)
        M = M.copy()
        M.indices = M.indices.astype(np.int32)
        M.indptr = M.indptr.astype(np.int32)
    return M, rhs
