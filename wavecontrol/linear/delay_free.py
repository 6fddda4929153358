"""The delay-free loop R of ``L = R(s) e^{-sT}``, for one loop or a stack.

All channels closed at zero delay (folded into the core: the algebraic
loop ``z = C2 x + D21 u + D22 z`` solved), and R evaluated through the
complex Schur form of the folded state matrix, ``A = Q T Q^H``: per point
one triangular solve of ``(sI - T) x = Q^H B`` (backward stable, n
divisions and n(n-1)/2 products per point instead of a pivoted
elimination of the whole characteristic matrix).  Used by the crossover
search of the loop margins (`crossover._factor_form`) and by its batch
over many members (`batch_margins`), so that both evaluate R alike.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..core.join import singular_loop

__all__: list[str] = []

#: largest folded state dimension evaluated through the Schur form
_SCHUR_MAX = 8


def _fold_stack(mats):
    """Fold every channel of a stack of same-sized LFTs at zero delay.

    Returns ``(A, B1, C1, D11, ok)``: the delay-free systems, and
    ``ok[p]`` False where the channels form an algebraic loop that cannot
    be solved (``I - D22`` singular, judged as `fold_zero_delays` judges
    it; that member's matrices are then meaningless)."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = mats
    P, m = A.shape[0], D22.shape[1]
    ok = np.ones(P, dtype=bool)
    if m == 0:
        return A, B1, C1, D11, ok
    M = np.eye(m) - D22
    for p in np.flatnonzero(np.any(D22 != 0, axis=(1, 2))):
        if singular_loop(M[p], D22[p]) is not None:
            ok[p] = False
    K = np.linalg.inv(np.where(ok[:, None, None], M, np.eye(m)))
    C2Z, D21Z = K @ C2, K @ D21
    return (A + B2 @ C2Z, B1 + B2 @ D21Z, C1 + D12 @ C2Z, D11 + D12 @ D21Z,
            ok)


def _schur_forms(A):
    """The complex Schur forms ``(T, Q)`` of a stack of square matrices,
    as `scipy.linalg.schur` (``output='complex'``) gives each: the same
    LAPACK routine (``zgees``) with the same workspace, its workspace
    queried once for the stack instead of once per matrix.  A stack with
    non-finite entries, or a matrix LAPACK fails on, goes through
    `scipy.linalg.schur` itself (its errors)."""
    Ac = np.asarray(A, dtype=complex)
    if not np.all(np.isfinite(Ac)):
        return [sla.schur(a, output="complex") for a in A]
    gees, = sla.get_lapack_funcs(("gees",), (Ac[0],))
    lwork = gees(lambda x: None, Ac[0], lwork=-1)[-2][0].real.astype(int)
    out = []
    for a, ac in zip(A, Ac):
        res = gees(lambda x: None, ac.copy(), lwork=lwork,
                   overwrite_a=True, sort_t=0)
        out.append(sla.schur(a, output="complex") if res[-1] != 0 else
                   (res[0], res[-3]))
    return out


def _balancing(A):
    """The scalings of a stack of square real matrices, as
    ``scipy.linalg.matrix_balance(a, permute=False, separate=True)``
    gives each (the same LAPACK routine, ``gebal`` without permutation,
    called directly: the wrapper costs more than the balancing of a small
    matrix); 1 for a matrix with non-finite entries (left unbalanced)."""
    A = np.asarray(A, dtype=float)
    P, n = A.shape[0], A.shape[1]
    sc = np.ones((P, n))
    if not (P and n):
        return sc
    gebal, = sla.get_lapack_funcs(("gebal",), (A[0],))
    for p in np.flatnonzero(np.all(np.isfinite(A), axis=(1, 2))).tolist():
        _, lo, hi, ps, info = gebal(A[p], scale=1, permute=0)
        if info < 0 or lo != 0 or hi != n - 1:     # as matrix_balance does
            ps = sla.matrix_balance(A[p], permute=False, separate=True)[1][0]
        sc[p] = ps
    return sc


class _SchurR:
    """R(s) of a stack of delay-free SISO systems ``(A, B, C, D)``.

    ``R(rows, s)`` evaluates members `rows` at points ``s`` (same leading
    shape; a trailing axis of points per member allowed); non-finite
    values (a pole at the point) are returned as inf."""

    def __init__(self, A, B, C, D):
        P, n = A.shape[0], A.shape[1]
        self.n = n
        self.T = np.zeros((P, n, n), dtype=complex)
        self.b = np.zeros((P, n), dtype=complex)
        self.c = np.zeros((P, n), dtype=complex)
        if n and P:
            # balanced first (a diagonal similarity by powers of 2, exact):
            # the Schur form's backward error is eps |A|, which a badly
            # scaled realisation (a pole at 1e8 beside poles at 1) makes
            # large against the slow poles
            sc = _balancing(A)
            Ab = np.asarray(A, dtype=float) / sc[:, :, None] * \
                sc[:, None, :]
            Bs, Cs = B[:, :, 0] / sc, C[:, 0, :] * sc
            for p, (T, Q) in enumerate(_schur_forms(Ab)):
                self.T[p] = T
                self.b[p] = Q.conj().T @ Bs[p]
                self.c[p] = Cs[p] @ Q
        self.d = D[:, 0, 0].astype(complex)

    def __call__(self, rows, s):
        return self.bind(rows)(s)

    def bind(self, rows):
        """R of the members `rows` as a function of their points (the
        coefficients gathered once, for repeated evaluation)."""
        rows = np.asarray(rows, int)
        T, b, c, d = self.T[rows], self.b[rows], self.c[rows], self.d[rows]
        return lambda s: self._evaluate(T, b, c, d, rows.ndim,
                                        np.asarray(s, dtype=complex))

    def _evaluate(self, T, b, c, d, nrow, s):
        """Back substitution through the triangular T at the points s, and
        ``R = d + sum_i c_i x_i`` (summed from the last state; products
        and sums written into their arrays, as few passes as can be)."""
        extra = (slice(None),) + (None,) * (s.ndim - nrow)
        x: list = [None] * self.n
        with np.errstate(all="ignore"):
            acc = None
            for i in range(self.n - 1, -1, -1):
                num = b[:, i][extra]
                for j in range(i + 1, self.n):
                    t = np.multiply(T[:, i, j][extra], x[j])
                    num = np.add(num, t, out=t)
                xi = np.subtract(s, T[:, i, i][extra])
                x[i] = np.divide(num, xi, out=xi)
                t = np.multiply(c[:, i][extra], x[i])
                acc = np.add(d[extra], t, out=t) if acc is None else \
                    np.add(acc, t, out=acc)
            if acc is None:
                acc = np.broadcast_to(d[extra], s.shape).copy()
        fin = np.isfinite(acc)
        if not fin.all():
            acc[~fin] = np.inf
        return acc


def _delay_free_R(mats):
    """`_SchurR` of the folded stack (attribute ``ok``: the members it
    evaluates, those whose algebraic loop could be solved), or None for
    more than `_SCHUR_MAX` states: then R is evaluated by the full
    characteristic matrix."""
    if mats[0].shape[1] > _SCHUR_MAX:
        return None
    A, B, C, D, ok = _fold_stack(mats)
    A = np.where(ok[:, None, None], A, 0.0)
    R = _SchurR(A, B, C, D)
    R.ok = ok
    return R
