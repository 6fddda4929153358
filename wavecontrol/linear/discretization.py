"""Discretisation internals of the spectrum solver (`spectrum`).

The rightmost characteristic roots are eigenvalues of the infinitesimal
generator of the solution semigroup, discretised by Chebyshev collocation on
[-tau_max, 0] (Breda, Maset & Vermiglio, SIAM J. Sci. Comput. 27, 2005).
This module holds what that needs and nothing else:

- Chebyshev points, differentiation and interpolation matrices;
- a-priori bounds on the roots in a half plane (the box behind the choice of
  the degree N, as in Wu & Michiels, J. Comput. Appl. Math. 236, 2012; a
  heuristic bound for neutral systems) and the strong spectral abscissa of
  the delay-difference part of a neutral system;
- the discretised generator, dense (a generalised eigenproblem for neutral /
  delay-algebraic systems) or as a shift-invert operator for ARPACK, and the
  eigenvalues of it that resolve a half plane (`_ig_eigenvalues`);
- the exact lifted (shift-register) state matrix in discrete time.

Newton refinement, the result type and the public functions are in
`spectrum`; the delay margin (`margin`) and the stability chart (`chart`)
use the bounds and the strong abscissa directly.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import brentq
from scipy.special import ive

__all__: list = []

_N_CAP_DENSE = 160     # largest Chebyshev degree
_N_CAP_SPARSE = 80
_IG_TOL = 1e-10        # target interpolation accuracy of e^{lambda theta}


# ---------------------------------------------------------------------------
# Chebyshev collocation helpers
# ---------------------------------------------------------------------------

def _cheb(N):
    """Chebyshev extremal points on [-1, 1] (x_0 = 1) and their
    differentiation matrix (Trefethen, Spectral Methods in MATLAB)."""
    j = np.arange(N + 1)
    x = np.cos(np.pi * j / N)
    c = np.ones(N + 1)
    c[0] = c[-1] = 2
    c *= (-1.0) ** j
    X = x[:, None] - x[None, :]
    D = np.outer(c, 1 / c) / (X + np.eye(N + 1))
    D -= np.diag(D.sum(axis=1))
    return x, D


def _bary(x, xs):
    """Lagrange basis of the Chebyshev points `x` at points `xs`:
    L[i, j] = l_j(xs[i])."""
    N = x.size - 1
    w = (-1.0) ** np.arange(N + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    L = np.zeros((xs.size, N + 1))
    for i, s in enumerate(xs):
        d = s - x
        hit = np.flatnonzero(np.abs(d) < 1e-15)
        if hit.size:
            L[i, hit[0]] = 1.0
        else:
            t = w / d
            L[i] = t / t.sum()
    return L


def _degree_for_radius(R, cap):
    """Smallest Chebyshev degree resolving e^{c t}, |c| <= R, on [-1, 1]:
    the Chebyshev coefficients of e^{ct} are bounded by 2 I_k(|c|)."""
    if R <= 0:
        return 4
    for N in range(6, cap + 1):
        with np.errstate(all="ignore"):
            lg = math.log(max(ive(N + 1, R), 1e-300)) + R
        if lg + math.log(2) < math.log(_IG_TOL):
            return max(N + 2, 8)
    return cap + 1


# ---------------------------------------------------------------------------
# a-priori bounds on the roots
# ---------------------------------------------------------------------------

def _row_bound(lft, r):
    """Upper bound on |lambda| for roots with Re lambda >= r (retarded)."""
    nA = np.linalg.norm(lft.A, 2) if lft.n else 0.0
    if lft.m == 0:
        return nA
    with np.errstate(over="ignore"):
        e = np.exp(-r * lft.tau)
    if not np.all(np.isfinite(e)):
        return np.inf
    K = (np.abs(lft.B2) * e) @ np.abs(lft.C2)
    return nA + np.linalg.norm(K, 2)


def _box(lft, r):
    """Box containing every root with Re >= r of the retarded system:
    Re <= mu(A) + beta, |Im| <= ||skew(A)|| + beta, beta = || |B2|
    diag(e^{-r tau}) |C2| || (Rayleigh quotient of Delta(lambda) v = 0).
    Returns (xmax, ymax, radius) with radius the largest |lambda| in it."""
    A = lft.A
    mu = float(np.linalg.eigvalsh(0.5 * (A + A.T)).max()) if lft.n else 0.0
    sk = float(np.linalg.norm(0.5 * (A - A.T), 2)) if lft.n else 0.0
    aB, aC = np.abs(lft.B2), np.abs(lft.C2)

    def beta(x):
        if not lft.m:
            return 0.0
        with np.errstate(over="ignore"):
            e = np.exp(-x * lft.tau)
        if not np.all(np.isfinite(e)):
            return np.inf
        return float(np.linalg.norm((aB * e) @ aC, 2))
    b_r = beta(r)
    if not np.isfinite(b_r):
        return np.inf, np.inf, np.inf
    xmax, ymax = mu + b_r, sk + b_r
    # tighter: a root's real part x satisfies x <= mu + beta(x), and
    # beta decreases with x, so x <= the fixed point of x = mu + beta(x)
    if lft.m and xmax > r:
        f = lambda x: x - mu - beta(x)
        if f(r) >= 0:
            xmax = r                      # no root with Re > r at all
        else:
            xmax = brentq(f, r, xmax + 1e-12, xtol=1e-12 * max(1, abs(r)))
            xmax += 1e-9 * max(1.0, abs(xmax))
    radius = math.hypot(max(abs(r), abs(xmax)), ymax)
    return xmax, ymax, min(radius, _row_bound(lft, r))


def _neutral_bound(lft, r):
    """Heuristic bound on |lambda| for Re lambda >= r > strong abscissa:
    ||A|| + ||B2|| ||C2|| max_theta ||(I - E D22)^-1 E||, E = diag(e^{-r tau
    + j theta}), the maximum sampled over phases."""
    nA = np.linalg.norm(lft.A, 2) if lft.n else 0.0
    with np.errstate(over="ignore"):
        e = np.exp(-r * lft.tau)
    if not np.all(np.isfinite(e)):
        return np.inf
    rng = np.random.default_rng(0)
    best = 0.0
    m = lft.m
    for k in range(64):
        th = rng.uniform(0, 2 * np.pi, m) if k else np.zeros(m)
        E = e * np.exp(1j * th)
        M = np.eye(m) - E[:, None] * lft.D22
        try:
            best = max(best, np.linalg.norm(np.linalg.solve(M, np.diag(E)),
                                            2))
        except np.linalg.LinAlgError:
            return np.inf
    return nA + np.linalg.norm(lft.B2, 2) * np.linalg.norm(lft.C2, 2) * best

# ---------------------------------------------------------------------------
# strong spectral abscissa of the delay-difference part
# ---------------------------------------------------------------------------

def _gamma(D22, tau, c, m_rng):
    """max over phases of rho(diag(e^{-c tau + j theta}) D22)."""
    m = tau.size
    e = np.exp(-c * tau)
    base = e[:, None] * D22
    # a common phase does not change the spectral radius: theta_0 = 0
    best = max(abs(np.linalg.eigvals(base)))
    if m == 1:
        return best
    ths = m_rng
    for th in ths:
        E = np.exp(1j * np.concatenate([[0.0], th]))
        best = max(best, max(abs(np.linalg.eigvals(E[:, None] * base))))
    return best


def _strong_abscissa(lft):
    """Strong spectral abscissa c_D of w_k(t) = sum_j D22_kj w_j(t - tau_k):
    the root c of max_theta rho(diag(e^{-c tau_k} e^{j theta_k}) D22) = 1
    (-inf if D22 is nilpotent on every phase).  The maximum over phases is
    sampled (exhaustive grid for <= 3 channels with reflections)."""
    D22, tau = lft.D22, lft.tau
    act = np.flatnonzero(np.any(D22 != 0, axis=0) | np.any(D22 != 0, axis=1))
    D22, tau = D22[np.ix_(act, act)], tau[act]
    m = tau.size
    if m == 0:
        return -np.inf
    if m == 1:
        ths = np.zeros((0, 0))
    elif m <= 3:
        g = np.linspace(0, 2 * np.pi, 73 if m == 2 else 25, endpoint=False)
        grids = np.meshgrid(*([g] * (m - 1)), indexing="ij")
        ths = np.stack([G.reshape(-1) for G in grids], axis=1)
    else:
        ths = np.random.default_rng(1).uniform(0, 2 * np.pi, (400, m - 1))

    def f(c):
        return _gamma(D22, tau, c, ths) - 1.0
    if f(0.0) == -1.0 and f(-50.0 / tau.max()) == -1.0:
        return -np.inf                     # nilpotent: no difference roots
    lo, hi = -1.0 / tau.min(), 1.0 / tau.min()
    for _ in range(60):
        if f(lo) > 0:
            break
        lo *= 2
    else:
        return -np.inf
    for _ in range(60):
        if f(hi) < 0:
            break
        hi *= 2
    return float(brentq(f, lo, hi, xtol=1e-12))


# ---------------------------------------------------------------------------
# discretised generators
# ---------------------------------------------------------------------------

def _ig_dense(lft, N):
    """Dense Chebyshev discretisation of the infinitesimal generator.

    Returns (L, M): eigenvalues of the pencil L v = lam M v approximate the
    roots (M = I for retarded systems)."""
    n, m = lft.n, lft.m
    tmax = lft.tau.max()
    x, D = _cheb(N)
    Dt = (2.0 / tmax) * D
    xs = 1.0 - 2.0 * lft.tau / tmax            # -tau_c mapped to [-1, 1]
    Lc = _bary(x, xs)                           # (m, N+1)
    if not lft.neutral:
        dim = n * (N + 1)
        L = np.zeros((dim, dim))
        for j in range(N + 1):
            L[:n, j * n:(j + 1) * n] = (lft.B2 * Lc[:, j]) @ lft.C2
        L[:n, :n] += lft.A
        L[n:, :] = np.kron(Dt[1:, :], np.eye(n))
        return L, None
    q = n + m
    dim = q * (N + 1)
    L = np.zeros((dim, dim))
    Mm = np.eye(dim)
    L[:n, :n] = lft.A
    L[:n, n:q] = lft.B2
    # algebraic rows: 0 = -w(0) + C2 x(-tau) + D22 w(-tau), per channel
    Mm[n:q, n:q] = 0
    L[n:q, n:q] = -np.eye(m)
    for j in range(N + 1):
        L[n:q, j * q:j * q + n] += Lc[:, j][:, None] * lft.C2
        L[n:q, j * q + n:(j + 1) * q] += Lc[:, j][:, None] * lft.D22
    L[q:, :] = np.kron(Dt[1:, :], np.eye(q))
    return L, Mm


class _IGShiftInvert:
    """(A_N - sigma I)^-1 for the retarded generator, applied in
    O(N^2 n + N m n) by eliminating the collocation rows (the Schur
    complement is an n x n matrix)."""

    def __init__(self, lft, N, sigma):
        self.n, self.N = lft.n, N
        self.lft = lft
        tmax = lft.tau.max()
        x, D = _cheb(N)
        Dt = (2.0 / tmax) * D
        self.Lc = _bary(x, 1.0 - 2.0 * lft.tau / tmax)
        D1, D2 = Dt[1:, 0], Dt[1:, 1:]
        # explicit inverses: the operator is applied hundreds of times and
        # small matrix products are much cheaper than repeated LAPACK solves
        self.G = np.linalg.inv(D2 - sigma * np.eye(N))
        self.p = self.G @ D1
        c = self.Lc[:, 0] - self.Lc[:, 1:] @ self.p
        S = lft.A - sigma * np.eye(self.n) + (lft.B2 * c) @ lft.C2
        self.Sinv = np.linalg.inv(S)
        self.L1 = self.Lc[:, 1:]
        dens = (np.count_nonzero(lft.B2) + np.count_nonzero(lft.C2)) / \
            max(1, 2 * lft.n * lft.m)
        if lft.n * lft.m > 4000 and dens < 0.05:
            self.B2, self.C2 = sp.csr_matrix(lft.B2), sp.csr_matrix(lft.C2)
        else:
            self.B2, self.C2 = lft.B2, lft.C2
        self.shape = (self.n * (N + 1),) * 2

    def matvec(self, v):
        n, N = self.n, self.N
        v = np.asarray(v).reshape(N + 1, n)
        r0, R = v[0], v[1:]
        Q = self.G @ R                                    # (N, n)
        g = np.sum(self.L1 * (self.C2 @ Q.T), axis=1)
        phi0 = self.Sinv @ (r0 - self.B2 @ g)
        Phi = Q - np.outer(self.p, phi0)
        return np.concatenate([phi0, Phi.reshape(-1)])


def _lifted_discrete(lft):
    """Exact state matrix of the discrete LFT with shift registers."""
    n, m = lft.n, lft.m
    d = lft.tau.astype(int)
    nb = int(d.sum())
    dim = n + nb
    M = np.zeros((dim, dim))
    off = n + np.concatenate([[0], np.cumsum(d)[:-1]]).astype(int)
    last = off + d - 1                        # index of w_c = z_c[n - d_c]
    M[:n, :n] = lft.A
    for c in range(m):
        M[:n, last[c]] += lft.B2[:, c]
    for c in range(m):
        M[off[c], :n] += lft.C2[c]
        for c2 in range(m):
            M[off[c], last[c2]] += lft.D22[c, c2]
        for i in range(1, d[c]):
            M[off[c] + i, off[c] + i - 1] = 1.0
    return M


def _ig_eigenvalues(lft, region, N, dense_max, num, strong):
    """Eigenvalues of the discretised generator resolving Re >= region.

    Returns (ev, N, region_guaranteed, complete, method)."""
    tmax = lft.tau.max()
    neutral = lft.neutral
    bound = _neutral_bound if neutral else _row_bound
    n_eq = lft.n + (lft.m if neutral else 0)

    def degree(r, cap):
        rho = bound(lft, r) if neutral else _box(lft, r)[2]
        if not np.isfinite(rho):
            return None
        return _degree_for_radius(rho * tmax / 2, cap)

    complete = True
    if N is None:
        Nreq = degree(region, _N_CAP_DENSE)
        sparse = (not neutral) and (Nreq is None or
                                    n_eq * (min(Nreq, _N_CAP_DENSE) + 1)
                                    > dense_max)
        cap = _N_CAP_SPARSE if sparse else \
            max(8, min(_N_CAP_DENSE, dense_max // max(1, n_eq) - 1))
        Nreq = degree(region, cap)
        if Nreq is None or Nreq > cap:
            complete = False           # shrink the region the cap resolves
            lo, hi = region, max(region + 1.0, 1.0)
            while degree(hi, cap) is None or degree(hi, cap) > cap:
                hi = hi + 10.0 / tmax
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                d = degree(mid, cap)
                if d is None or d > cap:
                    lo = mid
                else:
                    hi = mid
            region, N = hi, cap
        else:
            N = Nreq
    else:
        N = int(N)
        sparse = (not neutral) and n_eq * (N + 1) > dense_max
        Nreq = degree(region, 10 ** 6)
        complete = Nreq is not None and N >= Nreq
    dim = n_eq * (N + 1)
    if not sparse:
        L, M = _ig_dense(lft, N)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ev = sla.eigvals(L, M, check_finite=False) if M is not None \
                else sla.eigvals(L, check_finite=False)
        ev = ev[np.isfinite(ev)]
        method = (f"Chebyshev collocation of the "
                  f"{'DDAE' if neutral else 'DDE'} generator (dense, "
                  f"dim {dim}) + Newton")
        return ev, N, region, complete, method
    # ARPACK shift-invert, tiling the box that holds every root with
    # Re >= region by disks {|lam - sigma_j| <= d_j} of the k eigenvalues
    # nearest each shift (upper half plane; the spectrum is symmetric)
    xmax, ymax, _ = _box(lft, region)
    xmax = max(xmax, region + 0.1 / tmax)
    c = 0.5 * (region + xmax)
    half = 0.5 * (xmax - region) * 1.001 + 1e-12
    k = min(dim - 2, max(30, 2 * (num or 20)))
    kmax = min(dim - 2, 800)
    ops = {}
    found, y, covered, shifts = [], 0.0, 0.0, 0
    while True:
        sigma = c + 1j * y
        if y == 0:
            op = ops.get(0) or _IGShiftInvert(lft, N, c)
            ops[0] = op
            lop = spla.LinearOperator(op.shape, matvec=op.matvec,
                                      dtype=float)
        else:
            op = _IGShiftInvert(lft, N, sigma)
            lop = spla.LinearOperator(op.shape, matvec=op.matvec,
                                      dtype=complex)
        mu = spla.eigs(lop, k=k, which="LM", return_eigenvectors=False,
                       tol=1e-9, ncv=min(dim - 1, 2 * k + 1), maxiter=5000)
        shifts += 1
        ev = sigma + 1.0 / mu
        d = float(np.max(np.abs(ev - sigma)))
        if d <= half or (y > 0 and y - math.sqrt(max(d * d - half * half,
                                                      0)) > covered):
            if k < kmax:                   # disk too small: more of them
                k = min(kmax, 2 * k)
                continue
            complete = False
            break
        h = math.sqrt(d * d - half * half)
        # keep each eigenvalue once: the part of this disk above `covered`
        inside = np.abs(ev - sigma) < d * (1 - 1e-12)
        keep = inside & ((np.abs(ev.imag) >= covered) if y > 0 else True)
        found.append(ev[keep])
        covered = y + h
        if covered >= ymax or shifts >= 60:
            complete = complete and covered >= ymax
            break
        y = covered + 0.9 * h
    ev = np.concatenate(found) if found else np.zeros(0, complex)
    method = (f"Chebyshev collocation of the DDE generator (ARPACK "
              f"shift-invert, {shifts} shifts, k = {k}, tiling Re in "
              f"[{region:.3g}, {xmax:.3g}], Im in [0, {ymax:.3g}]; dim {dim})"
              " + Newton")
    return ev, N, region, complete, method

