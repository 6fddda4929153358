"""The iteration inside the steps of `wavecontrol.ensemble.own_steps`:
its linear algebra for linear members, all working members at once.

The stages of a Dormand-Prince step of x' = A x + Bw w + bu are affine in
the delayed values w read at the nodes, so the map of a step's reads to
its own piece read again is a small matrix per member, built from the
member's Markov parameters Cz A^j Bw and the stage recursion run once on
polynomial coefficients (`_read_polynomials`, `_read_map`); the rounds of
the single run's fixed-point iteration are then small products, taken in
blocks for all members (`_rounds`).  The arrays here are member-last
(nodes, channels, members): numpy's reductions and products over short
trailing axes cost more than the arithmetic.
"""

from __future__ import annotations

import numpy as np

from ..sim.dopri import DormandPrince54 as _DP
from ..sim.method import ITERATION_MAX, ITERATION_TOL

__all__: list[str] = []

#: rounds of the iteration taken at once (`_rounds`)
_BLOCK = 4


def _rounds(M, E, W0, inside, change, failed, atol, rtol):
    """The rounds of the iteration of the members `inside` (member-last:
    M (5 m, 5 m, k), E and W0 (5 m, k)): the reads W_r = W0 + D_r, D_0 =
    0, D_(r+1) = E + M D_r (their own piece read again), each member
    stopping at its first round whose change |W_(r+1) - W_r| / (atol +
    rtol |W_(r+1)|) is at most `ITERATION_TOL` (converged), or does not
    shrink from the round before (from round 2 on: failed), or at
    `ITERATION_MAX` rounds (failed); change and failed are set in place.
    Rounds are taken in blocks (all members at once) until every member
    has stopped.  Returns the change of the reads kept, W_r - W0."""
    k = E.shape[1]
    D = np.empty((ITERATION_MAX + 1,) + E.shape)
    D[0] = 0.0
    c = np.empty((0, k))
    stop = np.zeros(k, dtype=bool)
    R = 0
    while not (stop | ~inside).all() and R < ITERATION_MAX:
        r0, R = R, min(R + _BLOCK, ITERATION_MAX)
        for r in range(r0, R):
            np.einsum("ijs,js->is", M, D[r], out=D[r + 1])
            D[r + 1] += E
        Dn = D[r0:R + 1]
        num = np.abs(Dn[1:] - Dn[:-1])
        num /= atol + rtol * np.abs(W0 + Dn[1:])
        cb = num.max(axis=1)                            # (block, k)
        cb[np.isnan(cb)] = np.inf
        c = np.concatenate([c, cb])
        stop = (c <= ITERATION_TOL).any(axis=0) | _worse(c).any(axis=0)
    conv = c <= ITERATION_TOL
    worse = _worse(c)
    halt = conv | worse
    # the round each member stops at (the last when it never does)
    first = np.where(halt.any(axis=0), halt.argmax(axis=0), R - 1)
    cols = np.arange(k)
    ch = c[first, cols]
    bad = worse[first, cols] | ~halt[first, cols]
    change[inside] = ch[inside]
    failed |= inside & bad
    # kept: W_first, or W_R after the last round without stopping
    keep = np.where(halt[first, cols], first, R)
    return np.where(inside, D[keep, :, cols].T, 0.0)


def _worse(c):
    """Rounds (rows of c) whose change is above the tolerance and does not
    shrink from the round before, from round 2 on."""
    w = np.zeros(c.shape, dtype=bool)
    w[2:] = (c[2:] > ITERATION_TOL) & (c[2:] >= c[1:-1])
    return w


def powers(h, first):
    """h^first .. h^(first + 5) (6, k), by products (pow is slower)."""
    H = np.empty((_JP,) + h.shape)
    H[0] = 1.0 if first == 0 else h ** first
    for j in range(1, _JP):
        np.multiply(H[j - 1], h, out=H[j])
    return H


def _read_map(work, h, th, inner):
    """The derivatives, by the reads at nodes 2..6 (5 m of them,
    node-major), of the reads of the step's own piece at the inner nodes
    of the working members with steps h (member-last: th and inner (5,
    m, k)): (5 m, 5 m, k), the rows of the nodes outside the step zero.
    From the Markov parameters Cz A^j Bw (`_C_PIECE`)."""
    _, m, k = th.shape
    mk = work.markov * powers(h, 1)[:, None, :]
    # the piece's coefficients of theta^(p+1): (p, l, c, c', member)
    Z = (_C_PIECE.reshape(20, _JP) @ mk.reshape(_JP, -1)).reshape(
        4, 5, m, m, k).transpose(0, 2, 1, 3, 4)       # (p, c, l, c', k)
    M = np.zeros((5, m, 5, m, k))
    t = th.copy()
    for p in range(4):
        M += t[:, :, None, None, :] * Z[p][None]
        t *= th
    M = np.where(inner[:, :, None, None, :], M, 0.0)
    return M.reshape(5 * m, 5 * m, k)


def _row_max(v, n):
    """The largest of each member's n entries of the flat (k n) v."""
    if n == 0:
        return np.zeros(v.size)
    if n > 8:
        return v.reshape(-1, n).max(axis=1)
    out = v[0::n].copy()
    for j in range(1, n):
        np.maximum(out, v[j::n], out=out)
    return out


def _dopri(Ax, x, h, BW, K0):
    """The Dormand-Prince stages of x' = A x + BW[i] at the nodes (flat
    vectors; `Ax` applies A, h the step per entry, K0 the first stage):
    (x_new, K (7, len x))."""
    K = np.empty((7, x.size))
    K[0] = K0
    for i in range(1, 6):
        K[i] = Ax(x + h * (_DP.A[i, :i] @ K[:i])) + BW[i]
    x_new = x + h * (_DP.B @ K[:6])
    K[6] = Ax(x_new) + BW[5]
    return x_new, K


def _read_polynomials():
    """The derivatives by the reads at nodes 2..6 (l = 0..4) of the
    stages, step end and piece of a Dormand-Prince step of x' = A x +
    Bw w, as polynomials in h A applied to Bw: dK_i/dw_l = sum_j
    CK[i, l, j] (h A)^j Bw (stages i = 0..6), dx/dw_l = sum_j CX[l, j]
    h (h A)^j Bw, and the piece's theta^(p+1) coefficient sum_j
    CG[p, l, j] h (h A)^j Bw (p = 0..3): the stage recursion of
    `_dopri` run on the coefficients."""
    CK = np.zeros((7, 5, _JP))
    for i in range(1, 6):
        CK[i, :, 1:] = np.tensordot(_DP.A[i, :i], CK[:i], 1)[:, :-1]
        CK[i, i - 1, 0] += 1.0
    CX = np.tensordot(_DP.B, CK[:6], 1)
    CK[6, :, 1:] = CX[:, :-1]
    CK[6, 4, 0] += 1.0
    CG = np.tensordot(_DP.P.T, CK, 1)
    return CK, CX, CG


#: powers of h A in the polynomials of `_read_polynomials`
_JP = 6
_CK, _CX, _C_PIECE = _read_polynomials()
#: the stages' and step end's rows (moved by a change of the reads), as
#: rows (stage, power) by node
_C_MOVE = np.concatenate([_CK, _CX[None]]).transpose(0, 2, 1).reshape(
    8 * _JP, 5)
