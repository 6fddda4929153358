"""The exact LFT transfer of a stack of same-sized LFTs at many points.

One kernel serves a single system (a stack of one: `lft._LFT.transfer`)
and many members of one diagram (`batch`): per point one solve of the
characteristic matrix of the closed channels (see `_LFT.transfer`),
all points of all members in stacked arrays.  Small matrices are solved
by Gaussian elimination with partial pivoting written over the stack
(numpy's batched `solve` pays one LAPACK call per matrix, which dominates
for the 2x2 to 6x6 matrices of a loop); larger ones by `numpy.linalg.solve`.
"""

from __future__ import annotations

import numpy as np

__all__: list[str] = []

#: characteristic matrices up to this size are eliminated entry by entry
_SMALL = 8
#: points per chunk (entries of one chunk stay in cache)
_CHUNK = 16384


def _nz(x):
    """None for an entry that is zero for every member and point."""
    return None if x is None or not np.any(x) else x


def _sub(a, b):
    if b is None:
        return a
    return -b if a is None else a - b


def _minus(a, t):
    """``a - t`` (`_sub`) for a complex product ``t`` made for it: written
    into t when ``a`` is a scalar or has t's shape (no new array; the
    checks cost less than numpy's own, which a single system's short
    arrays would feel)."""
    if type(t) is np.ndarray and t.dtype == np.complex128:
        if a is None:
            return np.negative(t, out=t)
        if getattr(a, "shape", ()) in ((), t.shape):
            return np.subtract(a, t, out=t)
    return _sub(a, t)


def _where(mask, a, b):
    return np.where(mask, 0.0 if a is None else a, 0.0 if b is None else b)


def _pivot(M, R, j):
    """Partial pivoting on column j (the largest ``|Re| + |Im|``, the
    first of equals, as LAPACK chooses), the rows swapped point by
    point."""
    N = len(M)
    live = [r for r in range(j, N) if M[r][j] is not None]
    if len(live) <= 1 and (not live or live[0] == j):
        return
    best, p = None, None
    for r in live:                 # a running argmax: no stacked copy
        x = M[r][j]
        mag = np.abs(x.real) + np.abs(x.imag)
        if best is None:
            best, p = mag, np.full(np.shape(mag), r)
            continue
        p = np.where(mag > best, r, p)
        best = np.maximum(best, mag)
    for r in range(j + 1, N):
        mask = p == r
        if not mask.any():
            continue
        for rows in (M, R):
            for c in range(len(rows[j])):
                a, b = rows[j][c], rows[r][c]
                if a is None and b is None:
                    continue
                rows[j][c], rows[r][c] = _where(mask, b, a), \
                    _where(mask, a, b)


def _eliminate(M, R):
    """Solve ``M X = R`` given entry by entry: ``M[i][j]`` and ``R[i][k]``
    are arrays over the points (members x frequencies, broadcastable), or
    None where zero at every point.  Gaussian elimination with partial
    pivoting, every step a vector operation over all points; a singular
    matrix gives non-finite entries (no exception).  Returns X as a list
    of rows of entries."""
    N = len(M)
    M = [list(row) for row in M]
    R = [list(row) for row in R]
    with np.errstate(all="ignore"):
        for j in range(N):
            _pivot(M, R, j)
            inv = 1.0 / (0.0 if M[j][j] is None else M[j][j])
            for r in range(j + 1, N):
                if M[r][j] is None:
                    continue
                f = M[r][j] * inv
                for c in range(j + 1, N):
                    if M[j][c] is not None:
                        M[r][c] = _minus(M[r][c], f * M[j][c])
                for c in range(len(R[j])):
                    if R[j][c] is not None:
                        R[r][c] = _minus(R[r][c], f * R[j][c])
        X: list = [[None] * len(R[0]) for _ in range(N)]
        for j in range(N - 1, -1, -1):
            piv = 0.0 if M[j][j] is None else M[j][j]
            for c in range(len(R[j])):
                acc = R[j][c]
                for i in range(j + 1, N):
                    if M[j][i] is not None and X[i][c] is not None:
                        acc = _minus(acc, M[j][i] * X[i][c])
                X[j][c] = (0.0 if acc is None else acc) / piv
    return X


def _dense_solve(M, R):
    """``M^{-1} R`` over a stack ``(P, N, N)``; singular matrices give
    inf rows."""
    with np.errstate(all="ignore"):
        try:
            return np.linalg.solve(M, R)
        except np.linalg.LinAlgError:
            out = np.empty(R.shape, dtype=complex)
            for i in range(M.shape[0]):
                try:
                    out[i] = np.linalg.solve(M[i], R[i])
                except np.linalg.LinAlgError:
                    out[i] = np.inf
            return out


def _delay_scaling(s, tau, dt):
    """Per point and channel ``(diag, c)``: ``e = 1, c = e^{-s tau}`` where
    ``|e^{s tau}| >= 1``, else ``e = e^{s tau}, c = 1`` (``z^tau`` in
    discrete time), so that no entry overflows.  ``s (P, K)``, ``tau (P,
    m)``; returns two ``(P, K, m)`` arrays."""
    with np.errstate(all="ignore"):
        if dt:
            lg = np.log(s)[:, :, None] * tau[:, None, :]
        else:
            lg = s[:, :, None] * tau[:, None, :]
        big = lg.real >= 0                           # |e^{s tau}| >= 1
        diag = np.where(big, 1.0 + 0j, np.exp(np.where(big, 0, lg)))
        c = np.where(big, np.exp(-np.where(big, lg, 0)), 1.0 + 0j)
    if dt:
        zero = s == 0
        diag[zero], c[zero] = 1.0, 0.0              # z^-tau -> 0 at z = 0
    return diag, c


def _channel_scaling(s, tau, dt):
    """`_delay_scaling` per channel, as lists of entries: the scalar 1
    where it is 1 at every point (a zero delay; ``e`` on the imaginary
    axis), so that no array is spent on it."""
    m = tau.shape[1]
    if dt or np.any(s.real != 0):
        diag, c = _delay_scaling(s, tau, dt)
        return [diag[:, :, i] for i in range(m)], [c[:, :, i] for i in
                                                   range(m)]
    diag, c = [1.0] * m, []                   # |e^{j w tau}| = 1
    for i in range(m):
        t = tau[:, i]
        if not np.any(t):
            c.append(1.0)
            continue
        x = s.imag * t[:, None]               # e^{-j w tau}
        ci = np.empty(x.shape, dtype=complex)
        ci.real = np.cos(x)
        ci.imag = -np.sin(x)
        c.append(ci)
    return diag, c


def _transfer_stack(mats, tau, dt, s):
    """Exact ``G(s)`` of P same-sized LFTs at their points.

    Parameters
    ----------
    mats : sequence of 9 arrays
        ``A, B1, B2, C1, C2, D11, D12, D21, D22``, each with a leading
        member axis of length P.
    tau : ndarray, shape (P, m)
    dt : timebase shared by the stack (0: continuous)
    s : ndarray, shape (P, K)
        Evaluation points of each member (``s`` or ``z``).

    Returns
    -------
    ndarray, shape (P, K, ny, nu); inf where the characteristic matrix is
    singular (a characteristic root at the point)."""
    P, K = s.shape
    n, m = mats[0].shape[1], tau.shape[1]
    out = np.empty((P, K, mats[3].shape[1], mats[1].shape[2]),
                   dtype=complex)
    if K == 0 or P == 0:
        return out
    solve = _entry_transfer if n + m <= _SMALL else _dense_transfer
    kc = max(1, _CHUNK // P)
    pc = P if kc >= K or P <= _CHUNK else _CHUNK
    for p0 in range(0, P, pc):
        ps = slice(p0, p0 + pc)
        part = tuple(M[ps] for M in mats)
        for k0 in range(0, K, kc):
            ks = slice(k0, k0 + kc)
            out[ps, ks] = solve(part, tau[ps], dt, s[ps, ks])
    return out


def _entry_transfer(mats, tau, dt, s):
    """`_transfer_stack` of one chunk, entry by entry (`_eliminate`)."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = mats
    n, m, nu, ny = A.shape[1], tau.shape[1], B1.shape[2], C1.shape[1]
    diag, c = _channel_scaling(s, tau, dt)

    def col(X, i, j):                      # a member's entry, per point
        return _nz(X[:, i, j][:, None])
    M = [[None] * (n + m) for _ in range(n + m)]
    for i in range(n):
        for j in range(n):
            M[i][j] = _sub(s if i == j else None, col(A, i, j))
        for j in range(m):
            M[i][n + j] = _sub(None, col(B2, i, j))
    for i in range(m):
        ci = c[i]
        for j in range(n):
            e = col(C2, i, j)
            M[n + i][j] = None if e is None else -ci * e
        for j in range(m):
            e = col(D22, i, j)
            M[n + i][n + j] = _sub(diag[i] if i == j else None,
                                   None if e is None else ci * e)
    R = [[col(B1, i, u) for u in range(nu)] for i in range(n)]
    for i in range(m):
        R.append([None if col(D21, i, u) is None else
                  c[i] * col(D21, i, u) for u in range(nu)])
    X = _eliminate(M, R) if n + m else []
    shape = s.shape
    fin = np.ones(shape, dtype=bool)
    for row in X:
        for x in row:
            if x is not None:
                np.logical_and(fin, np.isfinite(x), out=fin)
    Y = np.empty(shape + (ny, nu), dtype=complex)
    for y in range(ny):
        for u in range(nu):
            acc = np.broadcast_to(D11[:, y, u][:, None], shape).astype(
                complex)
            for i in range(n + m):
                g = col(C1, y, i) if i < n else col(D12, y, i - n)
                if g is not None and X[i][u] is not None:
                    with np.errstate(all="ignore"):
                        t = np.multiply(g, X[i][u])
                        acc = np.add(acc, t, out=acc) if \
                            t.shape == shape else acc + t
            Y[..., y, u] = acc
    if not fin.all():
        Y[~fin] = np.inf
    return Y


def _dense_transfer(mats, tau, dt, s):
    """`_transfer_stack` of one chunk by `numpy.linalg.solve` (large
    characteristic matrices)."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = mats
    n, m, nu = A.shape[1], tau.shape[1], B1.shape[2]
    N = n + m
    q, k = s.shape
    diag, c = _delay_scaling(s, tau, dt)
    M = np.zeros((q, k, N, N), dtype=complex)
    M[:, :, :n, :n] = s[:, :, None, None] * np.eye(n) - A[:, None]
    M[:, :, :n, n:] = -B2[:, None]
    M[:, :, n:, :n] = -c[..., None] * C2[:, None]
    M[:, :, n:, n:] = -c[..., None] * D22[:, None]
    dn = np.arange(n, N)
    M[:, :, dn, dn] += diag
    R = np.broadcast_to(np.concatenate([B1, D21], axis=1)[:, None],
                        (q, k, N, nu)).astype(complex)
    R[:, :, n:, :] *= c[..., None]
    X = _dense_solve(M.reshape(q * k, N, N),
                     R.reshape(q * k, N, nu)).reshape(q, k, N, nu)
    with np.errstate(all="ignore"):
        Y = np.concatenate([C1, D12], axis=2)[:, None] @ X + D11[:, None]
        Y[~np.all(np.isfinite(X), axis=(2, 3))] = np.inf
    return Y
