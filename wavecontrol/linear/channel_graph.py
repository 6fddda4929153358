"""Which delay channels feed which through the core of an LFT.

The characteristic equation depends on a delay only if its channel lies on
a cycle of the channel graph (w_j -> core -> z_i); the transfer of a loop
``L`` whose channels form no cycle is a finite sum of rational terms times
``e^{-s T}``, one per total path delay ``T`` from its input to its output.
Here: the graph (structural and numerical), the cycle test used by
`delay_margin`, and the path delays used by the loop margins.
"""

from __future__ import annotations

import numpy as np

__all__: list[str] = []

#: most distinct total path delays tracked (beyond: not a delay factor)
_MAX_PATH_DELAYS = 64


def _channel_graph(lft):
    """Which channel feeds which through the core: ``G[i, j]`` is True if
    the delay-free path from w_j to z_i (D22[i, j] and the Markov
    parameters C2_i A^k B2_j, k < n) is not identically zero (see
    `_channel_graphs`)."""
    return _channel_graphs(lft.A[None], lft.B2[None], lft.C2[None],
                           lft.D22[None])[0]


def _spectral_norms(M):
    """2-norms of a stack of matrices (0 for empty ones)."""
    if M.shape[1] == 0 or M.shape[2] == 0:
        return np.zeros(M.shape[0])
    return np.linalg.norm(M, 2, axis=(1, 2))


def _channel_graphs(A, B2, C2, D22):
    """`_channel_graph` of a stack of same-sized LFTs (leading member axis
    P): ``G[p, i, j]``.  Computed with an orthonormal Krylov basis of each
    column of B2 (the reachable subspace), relative tolerance 1e-10, the
    Arnoldi steps of all members at once (a member whose basis is complete
    stops adding vectors)."""
    P, n, m = B2.shape
    scale = np.maximum(1.0, _spectral_norms(A))
    nb, nc = _spectral_norms(B2), _spectral_norms(C2)
    nd = _spectral_norms(D22)
    tol = 1e-10 * np.maximum(np.maximum(nb * nc, nd), 1e-300)
    G = np.abs(D22) > tol[:, None, None]
    if n == 0:
        return G
    for j in range(m):
        b = B2[:, :, j]
        nrm = np.linalg.norm(b, axis=1)
        live = (nrm > 0) & (nb > 0) & (nc > 0)
        if not live.any():
            continue
        with np.errstate(all="ignore"):
            v = np.where(live[:, None], b / np.where(live, nrm, 1)[:, None],
                         0.0)
        Q = [v]
        for _ in range(n - 1):                # Arnoldi on (A / scale, b)
            v = np.einsum("pik,pk->pi", A, v) / scale[:, None]
            for _ in range(2):                # re-orthogonalise once
                for q in Q:
                    v = v - np.sum(q * v, axis=1)[:, None] * q
            h = np.linalg.norm(v, axis=1)
            live = live & (h > 1e-12)
            if not live.any():
                break
            v = np.where(live[:, None], v / np.where(live, h, 1)[:, None],
                         0.0)
            Q.append(v)
        Qm = np.stack(Q, axis=2)              # (P, n, k) orthonormal
        # z_i reachable from w_j iff C2_i has a component in span(Q)
        G[:, :, j] |= np.linalg.norm(C2 @ Qm, axis=2) * nrm[:, None] > \
            tol[:, None]
    return G


def _structural_loops(lft):
    """True if, on the sparsity pattern of the core, some channel lies on a
    cycle: nodes are the states and the channels (w_j = delayed z_j),
    edges A[i, k], B2[i, j] (channel -> state), C2[i, k] (state ->
    channel), D22[i, j].  Sparse strongly connected components: cheap for
    large networks."""
    from scipy.sparse import bmat, csr_matrix, diags
    from scipy.sparse.csgraph import connected_components
    n = lft.n
    if np.any(np.diag(lft.D22) != 0):
        return True
    # adjacency[to, from]; the graph is transposed consistently, so the
    # components do not depend on the direction convention
    def pat(M):
        return csr_matrix((np.asarray(M) != 0).astype(float))
    if n == 0:
        G = pat(lft.D22)
    else:
        G = bmat([[pat(lft.A), pat(lft.B2)], [pat(lft.C2), pat(lft.D22)]],
                 format="csr")
    G = G - diags(G.diagonal())                 # state self-loops: no matter
    ncomp, lab = connected_components(G, directed=True, connection="strong")
    sizes = np.bincount(lab, minlength=ncomp)
    return bool(np.any(sizes[lab[n:]] > 1))


def _delays_in_loops(lft):
    """True if some channel lies on a cycle of the channel graph (the
    characteristic equation can then depend on the delays); False when the
    graph is acyclic, so det(I - diag(e^{-s tau}) P22(s)) = 1 for all s
    and delays (open-loop, reference or measurement delays).

    First structurally (sparsity pattern); if that finds a cycle and the
    system is small enough (m n^3 <= 1e9), numerically with the Krylov
    test of `_channel_graph`, which also sees paths whose transfer
    vanishes identically."""
    if not _structural_loops(lft):
        return False
    if lft.m * max(lft.n, 1) ** 3 > 1e9:
        return True
    G = _channel_graph(lft).astype(float)
    m = lft.m
    R = G.copy()                              # paths of length 1..m
    P = G.copy()
    for _ in range(m - 1):
        P = np.minimum(P @ G, 1.0)
        R = np.maximum(R, P)
        if np.any(np.diag(R) > 0):
            return True
    return bool(np.any(np.diag(R) > 0))


def _io_graph(lft):
    """`_channel_graph` of the LFT with its input and output appended as
    one more channel: index ``m`` is u (as a source) and y (as a target)."""
    return _io_graphs(lft.stack_mats())[0]


def _io_graphs(mats):
    """`_io_graph` of a stack of same-sized LFTs, ``mats`` the nine
    stacked matrices ``A, B1, B2, C1, C2, D11, D12, D21, D22``."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = mats
    B2a = np.concatenate([B2, B1[:, :, :1]], axis=2)
    C2a = np.concatenate([C2, C1[:, :1]], axis=1)
    D22a = np.concatenate([np.concatenate([D22, D21[:, :, :1]], axis=2),
                           np.concatenate([D12[:, :1], D11[:, :1, :1]],
                                          axis=2)], axis=1)
    return _channel_graphs(A, B2a, C2a, D22a)


def _add_delay(acc, values):
    """Union of sorted path-delay sets, equal values (relative 1e-12)
    merged; None once more than `_MAX_PATH_DELAYS` are held."""
    if acc is None or values is None:
        return None
    out = sorted(acc + list(values))
    merged = []
    for v in out:
        if not merged or v - merged[-1] > 1e-12 * max(abs(v), 1.0):
            merged.append(v)
    return merged if len(merged) <= _MAX_PATH_DELAYS else None


def _path_delays(lft):
    """Total delays of the paths from the (first) input to the (first)
    output of a SISO LFT whose channels form no cycle.

    Returns the sorted list of distinct totals (0 for a direct path; empty
    if the output does not depend on the input), or None when some channel
    lies on a cycle, or there are more than `_MAX_PATH_DELAYS` totals.
    Then ``L(s) = sum_T R_T(s) e^{-s T}`` over the list; one total T means
    ``L(s) = R(s) e^{-s T}`` with R the transfer at zero delays."""
    return _path_delays_from(_io_graph(lft), lft.tau)


def _channel_order(C):
    """A topological order of the channels (Kahn) of the channel graph
    ``C[i, j]`` (w_j reaches z_i), or None when some lie on a cycle."""
    m = C.shape[0]
    indeg = C.sum(axis=1).astype(int)      # inputs of z_i from channels
    order, ready = [], [i for i in range(m) if indeg[i] == 0]
    while ready:
        j = ready.pop()
        order.append(j)
        for i in np.flatnonzero(C[:, j]):
            indeg[i] -= 1
            if indeg[i] == 0:
                ready.append(i)
    return order if len(order) == m else None


def _path_delays_from(G, tau):
    """`_path_delays` from the io graph ``G`` (`_io_graph`: ``G[i, j]``,
    w_j reaches z_i, index m the input and output) and the delays."""
    m = G.shape[0] - 1
    C = G[:m, :m]
    order = _channel_order(C)
    if order is None:
        return None
    tau = np.asarray(tau, float)
    reach: list = [[] for _ in range(m)]   # delays from u to z_i
    for i in order:
        acc = [0.0] if G[i, m] else []
        for j in np.flatnonzero(C[i]):
            acc = _add_delay(acc, None if reach[j] is None else
                             [v + tau[j] for v in reach[j]])
        reach[i] = acc
    out = [0.0] if G[m, m] else []
    for j in np.flatnonzero(G[m, :m]):
        out = _add_delay(out, None if reach[j] is None else
                         [v + tau[j] for v in reach[j]])
    return out


def _path_delays_stack(G, tau):
    """`_path_delays_from` of a stack (``G (P, m + 1, m + 1)``, ``tau (P,
    m)``): a list of P results.  Members of one graph in which every
    channel and the output are reached by at most one path get their
    total at once (the delays summed along the path, in its order, as
    `_path_delays_from` sums them; no set is merged); the others one by
    one."""
    P = G.shape[0]
    out: list = [None] * P
    if P == 0:
        return out
    uniq, inv = np.unique(G.reshape(P, -1), axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    tau = np.asarray(tau, float)
    for u, g in enumerate(uniq):
        members = np.flatnonzero(inv == u)
        path = _single_path(g.reshape(G.shape[1:]))
        if path is False:                       # several paths somewhere
            for k in members.tolist():
                out[k] = _path_delays_from(G[k], tau[k])
            continue
        if path is None or path == ():          # a cycle, or no path
            for k in members.tolist():
                out[k] = None if path is None else []
            continue
        if path == (None,):                     # the direct path alone
            for k in members.tolist():
                out[k] = [0.0]
            continue
        total = np.zeros(members.size)
        for j in path:
            total = total + tau[members, j]
        for k, t in zip(members.tolist(), total):
            out[k] = [t]
    return out


def _single_path(G):
    """The one path from input to output of the io graph `G` (channels
    in order; ``(None,)`` the direct path), ``()`` for none, None when a
    channel lies on a cycle, False when some channel or the output is
    reached by several paths."""
    m = G.shape[0] - 1
    C = G[:m, :m]
    order = _channel_order(C)
    if order is None:
        return None
    reach: list = [()] * m          # the path from u to z_i, () for none
    for i in order:
        ways = ([(None,)] if G[i, m] else []) + [
            reach[j] + (j,) for j in np.flatnonzero(C[i]).tolist()
            if reach[j] != ()]
        if len(ways) > 1:
            return False
        reach[i] = ways[0] if ways else ()
    ways = ([(None,)] if G[m, m] else []) + [
        reach[j] + (j,) for j in np.flatnonzero(G[m, :m]).tolist()
        if reach[j] != ()]
    if len(ways) > 1:
        return False
    if not ways:
        return ()
    path = tuple(j for j in ways[0] if j is not None)
    return path if path else (None,)

