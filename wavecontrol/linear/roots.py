"""Characteristic roots, stability and delay margins of linear delayed systems.

For the autonomous LFT (u = 0) with ``D22 = 0`` the characteristic matrix is

    Delta(s) = s I - A - B2 diag(e^{-s tau}) C2,

the retarded delay-differential equation x' = A x + sum_k B2_k C2_k
x(t - tau_k).  Its rightmost roots are computed as in Breda, Maset &
Vermiglio (SIAM J. Sci. Comput. 27, 2005): the infinitesimal generator of the
solution semigroup is discretised by Chebyshev collocation on
[-tau_max, 0]; the eigenvalues of that matrix approximate the roots, and each
is refined by Newton's method on det Delta(lambda) and returned with its
relative backward error.  The discretisation size is chosen from an a-priori
bound on the modulus of roots in the requested half plane (as in Wu &
Michiels, J. Comput. Appl. Math. 236, 2012), so that *all* roots in that
half plane are resolved.

With ``D22 != 0`` (neutral / delay-algebraic systems, wave reflections) the
channel values are kept as algebraic unknowns and the generator of the
delay-differential-algebraic system is discretised the same way (a
generalised eigenproblem).  The strong spectral abscissa of the
delay-difference part ``w(t) = D22-coupled w(t - tau)`` bounds the root
chains; only roots to the right of it are reported.

In discrete time the delays are whole numbers of samples and the
characteristic roots are exactly the eigenvalues of the lifted (shift
register) state matrix.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from scipy.special import ive

from .lft import _LFT, _lft_data, _check_kwargs

__all__ = ["characteristic_roots", "spectral_abscissa", "is_stable",
           "delay_margin", "stability_chart", "CharacteristicRoots",
           "DelayMargin", "StabilityChart"]

_DENSE_MAX = 1000      # largest discretised generator solved densely
_N_CAP_DENSE = 160     # largest Chebyshev degree
_N_CAP_SPARSE = 80
_IG_TOL = 1e-10        # target interpolation accuracy of e^{lambda theta}


# ---------------------------------------------------------------------------
# result type
# ---------------------------------------------------------------------------

@dataclass(repr=False)
class CharacteristicRoots:
    """Characteristic roots of a linear delayed system.

    Attributes
    ----------
    roots : ndarray of complex
        The roots, rightmost first (largest modulus first in discrete
        time); conjugate pairs are both listed.
    residuals : ndarray
        Relative backward error of each root: ``sigma_min(Delta(lambda))``
        divided by ``|lambda| + ||A|| + sum_k ||B2_k|| ||C2_k||
        |e^{-lambda tau_k}|`` (1e-15 means exact to rounding).
    multiplicities : ndarray of int
        Estimated multiplicity (number of discretised eigenvalues that
        converged to the root).
    structural : ndarray of bool
        True for structural roots: lambda = 0 (z = 1 in discrete time), a
        root for every value of the delays because ``A + B2 (I - D22)^-1
        C2`` is singular -- e.g. the agreement mode of a consensus network.
    n_structural : int
        Number of independent structural modes (nullity of that matrix).
    real_min : float
        All roots with ``Re >= real_min`` are listed (continuous time; in
        discrete time all roots with ``|z| >= real_min``), as far as the
        discretisation bound guarantees; see `complete`.
    complete : bool
        False when the discretisation needed to guarantee the requested
        region was capped (the region actually guaranteed is `real_min`)
        or the sparse eigensolver did not cover it.
    discretization : int
        Chebyshev degree N of the collocation (0 without delays; the lifted
        dimension in discrete time).
    dt : float
        Timebase (0: continuous).
    neutral : bool
        True for D22 != 0.
    strong_abscissa : float or None
        Neutral systems: the strong spectral abscissa of the delay-difference
        part (roots accumulate to its left; the system cannot be stable, or
        robustly so, unless it is negative).  None for retarded systems.
    method : str
        How the roots were computed.
    """
    roots: np.ndarray
    residuals: np.ndarray
    multiplicities: np.ndarray
    structural: np.ndarray
    n_structural: int
    real_min: float
    complete: bool
    discretization: int
    dt: float = 0
    neutral: bool = False
    strong_abscissa: Optional[float] = None
    method: str = ""
    name: str = ""

    # -- summary -----------------------------------------------------------
    def _measure(self, r):
        return np.abs(r) if self.dt else np.real(r)

    @property
    def spectral_abscissa(self) -> float:
        """Largest real part (largest modulus when discrete), structural
        roots included; for neutral systems at least the strong abscissa."""
        vals = self._measure(self.roots)
        a = float(vals.max()) if vals.size else -np.inf
        if self.strong_abscissa is not None:
            a = max(a, self.strong_abscissa)
        return a

    @property
    def abscissa_nonstructural(self) -> float:
        """As `spectral_abscissa`, ignoring structural roots."""
        vals = self._measure(self.roots[~self.structural])
        a = float(vals.max()) if vals.size else -np.inf
        if self.strong_abscissa is not None:
            a = max(a, self.strong_abscissa)
        return a

    def _bound(self):
        return 1.0 if self.dt else 0.0

    @property
    def stable(self) -> bool:
        """Asymptotically stable: every root strictly inside the stability
        region (structural roots count: a consensus network is not)."""
        return self.spectral_abscissa < self._bound() and \
            not self.structural.any()

    @property
    def stable_except_structural(self) -> bool:
        """Every non-structural root strictly inside the stability region
        (and the structural roots simple): stable up to the structural
        modes, e.g. convergence to agreement of a consensus network."""
        simple = bool(np.all(self.multiplicities[self.structural] <= 1)) \
            and int(self.structural.sum()) <= self.n_structural
        return self.abscissa_nonstructural < self._bound() and simple

    def __len__(self):
        return self.roots.size

    def __iter__(self):
        return iter(self.roots)

    def __array__(self, dtype=None, copy=None):
        return np.asarray(self.roots, dtype=dtype)

    def __repr__(self):
        unit = "|z|" if self.dt else "Re"
        lines = [f"CharacteristicRoots({self.name or 'sys'}: {self.roots.size}"
                 f" roots with {unit} >= {self.real_min:.4g}"
                 + ("" if self.complete else " [INCOMPLETE]")
                 + f", {self.method}, N={self.discretization})"]
        for r, res, mu, st in zip(self.roots[:30], self.residuals[:30],
                                  self.multiplicities[:30],
                                  self.structural[:30]):
            tag = "  structural" if st else ""
            tag += f"  x{mu}" if mu > 1 else ""
            lines.append(f"  {r.real: .10g} {r.imag:+.10g}j   residual "
                         f"{res:.1e}{tag}")
        if self.roots.size > 30:
            lines.append(f"  ... ({self.roots.size - 30} more)")
        if self.strong_abscissa is not None:
            lines.append(f"  neutral: strong spectral abscissa of the "
                         f"difference part {self.strong_abscissa:.6g}")
        lines.append(f"  spectral abscissa {self.spectral_abscissa:.6g}; "
                     f"stable: {self.stable}"
                     + (f"; {self.n_structural} structural mode(s), stable "
                        f"apart from them: {self.stable_except_structural}"
                        if self.n_structural else ""))
        return "\n".join(lines)

    def plot(self, ax=None, **kwargs):
        """Plot the roots in the complex plane; returns the axes."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots()
        r = self.roots
        ns = ~self.structural
        ax.plot(r[ns].real, r[ns].imag, "x", label="roots", **kwargs)
        if self.structural.any():
            ax.plot(r[~ns].real, r[~ns].imag, "o", mfc="none", ms=9,
                    label="structural")
        if self.dt:
            t = np.linspace(0, 2 * np.pi, 400)
            ax.plot(np.cos(t), np.sin(t), "k-", lw=0.6)
            ax.set_aspect("equal")
        else:
            ax.axvline(0, color="k", lw=0.6)
            ax.axvline(self.real_min, color="0.6", ls=":", lw=1,
                       label="region searched")
            if self.strong_abscissa is not None:
                ax.axvline(self.strong_abscissa, color="C3", ls="--", lw=1,
                           label="strong abscissa")
        ax.set_xlabel("Re")
        ax.set_ylabel("Im")
        ax.set_title(f"Characteristic roots of {self.name or 'sys'}")
        ax.legend(loc="best")
        return ax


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
# characteristic matrix and Newton refinement
# ---------------------------------------------------------------------------

class _CharFun:
    """Characteristic matrix of the autonomous LFT (continuous or discrete)
    with derivative and backward-error scaling."""

    def __init__(self, lft: _LFT):
        import scipy.sparse as sp
        self.lft = lft
        self.A = lft.A
        self.B2, self.C2, self.D22 = lft.B2, lft.C2, lft.D22
        self.tau = lft.tau
        self.dt = lft.dt
        self.neutral = lft.neutral
        self.n, self.m = lft.n, lft.m
        self.nA = np.linalg.norm(self.A, 2) if self.n else 0.0
        self.nb = np.linalg.norm(self.B2, axis=0) if self.m else np.zeros(0)
        self.nc = np.linalg.norm(self.C2, axis=1) if self.m else np.zeros(0)
        self.nD = np.linalg.norm(self.D22, axis=1) if self.m else np.zeros(0)
        # networks: B2 and C2 are sparse (one entry per channel)
        dens = (np.count_nonzero(self.B2) + np.count_nonzero(self.C2)) / \
            max(1, 2 * self.n * self.m)
        self.sparse = self.n * self.m > 4000 and dens < 0.05
        if self.sparse:
            self.B2s = sp.csr_matrix(self.B2)
            self.C2s = sp.csc_matrix(self.C2)

    def _e(self, lam):
        """e^{-lam tau} (continuous) or z^{-tau} (discrete) and its
        derivative d/dlam e = -tau e (resp. -tau e / z)."""
        with np.errstate(all="ignore"):
            if self.dt:
                e = lam ** (-self.tau)
                de = -self.tau * e / lam
            else:
                e = np.exp(-lam * self.tau)
                de = -self.tau * e
        return e, de

    def _bdc(self, d):
        """B2 diag(d) C2 as a dense matrix."""
        if self.sparse:
            import scipy.sparse as sp
            return (self.B2s @ sp.diags(d) @ self.C2s).toarray()
        return (self.B2 * d) @ self.C2

    def matrix(self, lam):
        """Delta(lam) (D22 = 0, size n) or the (n+m) DDAE form."""
        e, de = self._e(lam)
        n = self.n
        if not self.neutral:
            M = lam * np.eye(n) - self.A - self._bdc(e)
            dM = np.eye(n) - self._bdc(de)
            return M, dM
        m = self.m
        M = np.zeros((n + m, n + m), dtype=complex)
        dM = np.zeros_like(M)
        M[:n, :n] = lam * np.eye(n) - self.A
        M[:n, n:] = -self.B2
        M[n:, :n] = -e[:, None] * self.C2
        M[n:, n:] = np.eye(m) - e[:, None] * self.D22
        dM[:n, :n] = np.eye(n)
        dM[n:, :n] = -de[:, None] * self.C2
        dM[n:, n:] = -de[:, None] * self.D22
        return M, dM

    def scale(self, lam):
        e, _ = self._e(lam)
        ae = np.abs(e)
        s = abs(lam) + self.nA + float(np.sum(self.nb * self.nc * ae))
        if self.neutral:
            s += 1 + float(np.sum(self.nD * ae)) + float(np.sum(self.nb))
        return s

    def residual(self, lam):
        """Relative backward error sigma_min(Delta(lam)) / scale(lam)."""
        M, _ = self.matrix(lam)
        if not np.all(np.isfinite(M)):
            return np.inf
        sv = np.linalg.svd(M, compute_uv=False)
        return float(sv[-1] / self.scale(lam)) if sv.size else 0.0

    def _iterate(self, lam, mult, maxiter):
        steps = []
        for _ in range(maxiter):
            M, dM = self.matrix(lam)
            if not (np.all(np.isfinite(M)) and np.all(np.isfinite(dM))):
                return lam, False, steps
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                try:
                    # numpy's solver: scipy's lu_solve is pathologically slow
                    # for small matrices with threaded BLAS on busy machines
                    t = np.trace(np.linalg.solve(M, dM))
                except np.linalg.LinAlgError:
                    return lam, True, steps       # exactly singular: a root
            if not np.isfinite(t) or t == 0:
                return lam, False, steps
            step = mult / t
            lam = lam - step
            a = abs(step)
            steps.append(a)
            if a <= 4e-16 * max(1.0, abs(lam)):
                return lam, True, steps
            if len(steps) > 3 and a > 1e3 * max(steps[:-1]):
                return lam, False, steps          # diverging
        ok = steps[-1] <= 1e-11 * max(1.0, abs(lam))
        return lam, ok, steps

    def newton(self, lam, mult=None, maxiter=40):
        """Newton on det M(lam): lam -= m / trace(M^-1 M').

        The multiplicity m is estimated from the contraction of the steps
        when plain Newton converges only linearly.  Returns (lam, ok, m)."""
        lam = complex(lam)
        if self.dt and abs(lam) < 1e-10:
            return lam, False, 1
        lam1, ok, steps = self._iterate(lam, 1 if mult is None else mult,
                                        maxiter if mult else 12)
        if mult is not None:
            return lam1, ok, mult
        if ok and (len(steps) < 3 or steps[-1] < 1e-3 * steps[-3]):
            return lam1, ok, 1
        if len(steps) >= 4 and steps[-1] > 0:
            q = np.median(np.array(steps[-3:]) / np.array(steps[-4:-1]))
            if 0.3 < q < 0.97:
                m = int(round(1.0 / (1.0 - q)))
                lam2, ok2, _ = self._iterate(lam1, m, maxiter)
                if ok2:
                    return lam2, True, m
        lam3, ok3, _ = self._iterate(lam1, 1, maxiter)
        return lam3, ok3, 1


# ---------------------------------------------------------------------------
# discretised generators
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
        from scipy.optimize import brentq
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
        import scipy.sparse as sp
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
    from scipy.optimize import brentq
    return float(brentq(f, lo, hi, xtol=1e-12))


# ---------------------------------------------------------------------------
# the solvers
# ---------------------------------------------------------------------------

def _structural(lft):
    """Nullity of the steady-state matrix (delay-independent root 0 / 1)."""
    try:
        M = lft.steady_state_matrix()
    except np.linalg.LinAlgError:
        return 0
    if lft.dt:
        M = M - np.eye(lft.n)
    if M.size == 0:
        return 0
    sv = np.linalg.svd(M, compute_uv=False)
    scale = max(1.0, np.linalg.norm(lft.A, 2),
                np.linalg.norm(lft.B2, 2) * np.linalg.norm(lft.C2, 2)
                if lft.m else 0.0)
    return int(np.sum(sv <= 1e-10 * scale))


def _refine_all(cf, cand, in_region, stop=None, allev=None, cache=None):
    """Newton-refine candidate eigenvalues (upper half plane; conjugates
    mirrored), drop non-converged / spurious ones, merge duplicates.

    `stop(roots, lam0)` may end the loop early (enough roots found);
    `cache` (a list) keeps (lam0, lam, ok, mu, residual) across calls."""
    roots, res, mults = [], [], []
    for lam0 in cand:
        if lam0.imag < -1e-9 * max(1, abs(lam0)):
            continue                                  # mirrored later
        if stop is not None and stop(roots, lam0):
            break
        hit = None
        if cache is not None:
            for item in cache:
                if abs(item[0] - lam0) <= 1e-7 * max(1.0, abs(lam0)):
                    hit = item
                    break
        if hit is not None:
            lam, ok, mu = hit[1], hit[2], hit[3]
        else:
            lam, ok, mu = cf.newton(lam0)
            if cache is not None:
                cache.append([lam0, lam, ok, mu, None])
                hit = cache[-1]
        if not ok:
            continue
        if allev is not None:
            # semisimple multiple roots: the discretisation reproduces them
            # to rounding, so Newton cannot see the multiplicity
            tight = 1e-8 * max(1.0, abs(lam))
            mu = max(mu, int(np.sum(np.abs(allev - lam) <= tight)),
                     int(np.sum(np.abs(allev - lam.conjugate()) <= tight)))
        if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)):
            lam = complex(lam.real, 0.0)
        if lam.imag < 0:
            lam = lam.conjugate()
        tol_c = 1e-8 * max(1.0, abs(lam)) * mu
        if any(abs(lam - s) <= tol_c for s in roots):
            continue
        if not in_region(lam):
            continue
        if hit is not None and hit[4] is not None:
            r = hit[4]
        else:
            r = cf.residual(lam)
            if hit is not None:
                hit[4] = r
        if not np.isfinite(r) or r > 1e-8:
            continue
        roots.append(lam)
        res.append(r)
        mults.append(mu)
    return _with_conjugates(roots, res, mults)


def _with_conjugates(roots, res, mults):
    """Arrays of roots (each complex one followed by its conjugate),
    residuals and multiplicities, from one root of each pair."""
    out_r, out_res, out_mu = [], [], []
    for lam, r, mu in zip(roots, res, mults):
        k = 2 if lam.imag != 0 else 1
        out_r += [lam, np.conj(lam)][:k]
        out_res += [r] * k
        out_mu += [mu] * k
    return np.array(out_r, complex), np.array(out_res), \
        np.array(out_mu, int)


def _finish(lft, roots, res, mult, real_min, complete, N, method,
            strong=None):
    dt = lft.dt
    nstruct = _structural(lft)
    scale = max(1.0, np.linalg.norm(lft.A, 2) if lft.n else 0.0)
    if dt:
        key = -np.abs(roots)
        structural = np.abs(roots - 1) <= 1e-8 * scale
    else:
        key = -roots.real
        structural = np.abs(roots) <= 1e-8 * scale
    if nstruct == 0:
        structural[:] = False
    order = np.lexsort((np.abs(roots.imag), key))
    return CharacteristicRoots(
        roots=roots[order], residuals=res[order],
        multiplicities=mult[order], structural=structural[order],
        n_structural=nstruct, real_min=float(real_min),
        complete=bool(complete), discretization=int(N), dt=dt if dt else 0,
        neutral=lft.neutral, strong_abscissa=strong, method=method,
        name=lft.name)


def _roots_discrete(lft, real_min, num):
    M = _lifted_discrete(lft)
    dim = M.shape[0]
    if dim <= _DENSE_MAX * 2:
        ev = sla.eigvals(M, check_finite=False)
        method = "eigenvalues of the lifted shift-register matrix"
        complete = True
    else:
        k = min(dim - 2, max(2 * (num or 20) + 10, 40))
        ev = spla.eigs(M, k=k, which="LM", return_eigenvectors=False,
                       tol=1e-12)
        method = f"ARPACK: {k} largest eigenvalues of the lifted matrix"
        complete = False
    rmin = 0.0 if real_min is None else float(real_min)
    if not complete and ev.size:
        rmin = max(rmin, float(np.min(np.abs(ev))))
    cf = _CharFun(lft)
    ev = ev[np.abs(ev) >= rmin]
    roots, res, mult = [], [], []
    evu = [e for e in ev if e.imag >= -1e-12 * max(1, abs(e))]
    for z0 in evu:
        z, ok, _ = cf.newton(z0, mult=1) if abs(z0) > 1e-8 else (z0, False, 1)
        if not ok or abs(z - z0) > 1e-6 * max(1, abs(z0)):
            z = z0                    # eig is backward stable: keep it
        if abs(z.imag) <= 1e-12 * max(1, abs(z)):
            z = complex(z.real, 0.0)
        r = cf.residual(z) if abs(z) > 1e-8 else 0.0
        roots.append(z if z.imag >= 0 else np.conj(z))    # one per pair
        res.append(r)
        mult.append(1)
    return _finish(lft, *_with_conjugates(roots, res, mult), rmin, complete,
                   dim, method)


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


def _roots_continuous(lft, real_min, num, N, dense_max):
    cf = _CharFun(lft)
    if lft.m == 0:
        ev = sla.eigvals(lft.A, check_finite=False) if lft.n else \
            np.zeros(0, complex)
        r = -np.inf if real_min is None else real_min
        ev = ev[ev.real >= r]
        res = np.array([cf.residual(e) for e in ev])
        out = _finish(lft, ev.astype(complex), res, np.ones(ev.size, int),
                      r if np.isfinite(r) else (ev.real.min() if ev.size
                                                else 0.0),
                      True, 0, "eigenvalues (no delays)")
        return _truncate(out, num)
    strong = _strong_abscissa(lft) if lft.neutral else None
    if strong is not None and not np.isfinite(strong):
        strong = None if np.isneginf(strong) else strong
    tmax = lft.tau.max()
    lim = None if strong is None else strong + 0.2 / tmax
    if real_min is not None:
        real_min = float(real_min)
        if strong is not None and real_min <= strong:
            raise ValueError(
                f"real_min = {real_min:.6g} is not to the right of the "
                f"strong spectral abscissa {strong:.6g} of this neutral "
                "system: its roots accumulate there (infinitely many); "
                f"choose real_min > {strong:.6g}")
        regions = [real_min]
    else:
        # a small half plane first when only `num` roots are wanted
        r0 = (-0.1 if num is not None else -1.0) / tmax
        r0 = r0 if lim is None else max(r0, lim)
        regions = [r0]
    out = None
    cache = []
    for attempt in range(12):
        region = regions[-1]
        ev, Nused, region_ok, complete, method = _ig_eigenvalues(
            lft, region, N, dense_max, num, strong)
        cand = ev[ev.real >= region_ok - 0.05 / tmax]
        cand = cand[np.argsort(-cand.real)]

        def in_region(lam, r=region_ok):
            return lam.real >= r - 1e-9 * max(1, abs(lam))

        stop = None
        if num is not None:
            def stop(found, lam0, num=num):
                cnt = sum(2 if z.imag else 1 for z in found)   # approx.
                if cnt < num + 2:
                    return False
                kth = sorted((z.real for z in found), reverse=True)
                return lam0.real < kth[min(len(kth), num) - 1] - \
                    1e-3 * max(1, abs(lam0))
        roots, res, mult = _refine_all(cf, cand, in_region, stop, ev,
                                       cache)
        out = _finish(lft, roots, res, mult, region_ok, complete, Nused,
                      method, strong)
        if real_min is not None:
            break
        if num is not None:
            if out.multiplicities.sum() >= num or not complete:
                break
            nxt = 3.0 * region if region < 0 else region - 1.0 / tmax
        else:
            if not out.roots.size:
                nxt = region - 2.0 / tmax
            else:
                nxt = float(out.roots.real.max()) - 2.0 / tmax
                if nxt >= region - 1e-12:
                    break
        if lim is not None:
            nxt = max(nxt, lim)
            if nxt >= region - 1e-12:
                break
        regions.append(nxt)
    return _truncate(out, num)


def _truncate(out, num):
    """Keep the `num` rightmost roots counted with multiplicity (a
    conjugate pair is not split)."""
    if num is None or out.multiplicities.sum() <= num:
        return out
    r = out.roots
    keep = int(np.searchsorted(np.cumsum(out.multiplicities), num) + 1)
    if r[keep - 1].imag != 0 and keep < r.size and \
            abs(r[keep] - r[keep - 1].conjugate()) <= 1e-9 * \
            max(1, abs(r[keep])):
        keep += 1
    return replace(out, roots=r[:keep], residuals=out.residuals[:keep],
                   multiplicities=out.multiplicities[:keep],
                   structural=out.structural[:keep],
                   real_min=float(r[keep - 1].real))


def _prepare(sys, xeq, ueq, params, func):
    lft = _lft_data(sys, xeq=xeq, ueq=ueq, params=params)
    return lft.fold_zero_delays()


def characteristic_roots(sys, num: Optional[int] = None, *,
                         real_min: Optional[float] = None, xeq=None,
                         ueq=None, params=None, N: Optional[int] = None,
                         dense_max: int = _DENSE_MAX,
                         **kwargs) -> CharacteristicRoots:
    """Rightmost characteristic roots of a linear delayed system.

    The roots of ``det Delta(lambda) = 0`` of the autonomous system (inputs
    zero), computed by Chebyshev collocation of the infinitesimal generator
    (discretisation size chosen automatically) and refined one by one by
    Newton's method on ``det Delta``; each is returned with its relative
    backward error.

    Parameters
    ----------
    sys : LinearDelaySystem, DelaySystem or python-control system
        A non-linear system is linearised at `xeq`, `ueq` (required).
    num : int, optional
        Keep only the `num` rightmost roots, counted with multiplicity (a
        conjugate pair is not split).
    real_min : float, optional
        Return all roots with ``Re >= real_min`` (continuous time) or
        ``|z| >= real_min`` (discrete time).  Default: continuous, the
        spectral abscissa minus ``2 / tau_max``; discrete, all roots.
    xeq, ueq, params : optional
        Operating point of a non-linear system (see `wavecontrol.linearize`).
    N : int, optional
        Chebyshev degree (override of the automatic choice).
    dense_max : int, optional
        Largest discretised generator solved with a dense eigensolver
        (default 1000); larger ones use ARPACK shift-invert with an
        O(N^2 n) solve.

    Returns
    -------
    CharacteristicRoots
        Roots (rightmost first), residuals, multiplicities, the structural
        root flags, the region guaranteed and the method used.

    Raises
    ------
    ValueError
        For a non-linear system without operating point, or a neutral system
        with `real_min` not to the right of its strong spectral abscissa.

    Notes
    -----
    Every root with ``Re >= r`` lies in the box ``r <= Re <= x*``, ``|Im|
    <= ||skew(A)|| + beta(r)``, where ``beta(x) = || |B2| diag(e^{-x tau})
    |C2| ||`` and ``x*`` solves ``x = mu(A) + beta(x)`` (mu: the largest
    eigenvalue of the symmetric part of A) -- a Rayleigh-quotient bound on
    ``Delta(lambda) v = 0``.  The degree N is the smallest one for which the
    Chebyshev interpolant of ``e^{lambda theta}`` on ``[-tau_max, 0]`` is
    accurate to 1e-10 for every lambda in that box; it is capped (160
    dense, 80 sparse), in which case the guaranteed region shrinks and
    `complete` is False.  Roots are only searched in that half plane; a discretised
    eigenvalue whose Newton iteration does not converge, or converges with
    backward error above 1e-8, is dropped as spurious.  Multiple roots are
    found (Newton is corrected by the estimated multiplicity) but the
    multiplicity is an estimate (from the step contraction of Newton and
    the number of coinciding discrete eigenvalues; ARPACK may repeat an
    eigenvalue).  With ARPACK (large systems) the box is tiled by the disks
    of the k eigenvalues nearest a sequence of shifts along it, k doubled
    until each disk spans the box's width; `complete` is False if the
    tiling could not be finished (k capped at 800, 60 shifts).

    Neutral / delay-algebraic systems (D22 != 0) are discretised as a
    delay-differential-algebraic system (dense only); their roots form
    chains accumulating to the left of the strong spectral abscissa of the
    difference part, which is reported, and only roots to the right of it
    are returned.  The phase maximisation behind the strong abscissa is
    sampled (exhaustively up to three reflecting channels, randomly
    beyond).  The bound behind N is heuristic in the neutral case.

    Structural roots (lambda = 0, or z = 1 in discrete time, a root for
    every delay because ``A + B2 (I - D22)^-1 C2`` is singular: e.g. the
    agreement mode of a consensus network) are flagged in `structural`.

    Examples
    --------
    >>> import wavecontrol as wc
    >>> sys = wc.delayss([[0.]], delayterms=[(1.0, [[-1.]])])  # x' = -x(t-1)
    >>> r = characteristic_roots(sys, real_min=-3)
    >>> round(r.roots[0].real, 6)
    -0.318132
    """
    _check_kwargs(kwargs, "characteristic_roots")
    if num is not None and (int(num) != num or num < 1):
        raise ValueError(f"characteristic_roots: num must be a positive "
                         f"integer, got {num!r}")
    if real_min is not None and not np.isfinite(real_min):
        raise ValueError("characteristic_roots: real_min must be finite")
    lft = _prepare(sys, xeq, ueq, params, "characteristic_roots")
    if lft.dt:
        return _roots_discrete(lft, real_min, num)
    return _roots_continuous(lft, real_min, num, N, int(dense_max))


def _abscissa_lft(lft, exclude_structural=False):
    """Spectral abscissa (continuous) or spectral radius - 1 (discrete)."""
    lft = lft.fold_zero_delays()
    if lft.dt:
        r = _roots_discrete(lft, None, None)
        return (r.abscissa_nonstructural if exclude_structural else
                r.spectral_abscissa) - 1.0
    r = _roots_continuous(lft, None, None, None, _DENSE_MAX)
    return r.abscissa_nonstructural if exclude_structural else \
        r.spectral_abscissa


def spectral_abscissa(sys, *, xeq=None, ueq=None, params=None,
                      exclude_structural: bool = False, **kwargs) -> float:
    """Largest real part of the characteristic roots.

    Parameters
    ----------
    sys : LinearDelaySystem, DelaySystem or python-control system
    xeq, ueq, params : optional
        Operating point of a non-linear system.
    exclude_structural : bool, optional
        Ignore structural roots (lambda = 0 for every delay).

    Returns
    -------
    float
        max Re(lambda) in continuous time; the spectral radius max |z| in
        discrete time.  For a neutral system, at least the strong spectral
        abscissa of its difference part.

    Notes
    -----
    Computed by `characteristic_roots` with its default region.
    """
    _check_kwargs(kwargs, "spectral_abscissa")
    r = characteristic_roots(sys, xeq=xeq, ueq=ueq, params=params)
    return r.abscissa_nonstructural if exclude_structural else \
        r.spectral_abscissa


def is_stable(sys, *, xeq=None, ueq=None, params=None,
              exclude_structural: Optional[bool] = None, **kwargs) -> bool:
    """Whether the linear delayed system is asymptotically stable.

    Parameters
    ----------
    sys : LinearDelaySystem, DelaySystem or python-control system
    xeq, ueq, params : optional
        Operating point of a non-linear system.
    exclude_structural : bool, optional
        What to do with structural roots (lambda = 0 for every delay, e.g.
        the agreement mode of a consensus network).  True: ask whether every
        *other* root is in the open left half plane (and the structural ones
        simple).  False: strict asymptotic stability (then a structural
        root makes the answer False).  Default None: raise ValueError if
        the system has structural roots, so that the question is never
        answered by accident.

    Returns
    -------
    bool

    Notes
    -----
    All roots with ``Re >= -2 / tau_max`` below the rightmost are resolved
    (see `characteristic_roots`); a neutral system is reported stable only
    if its difference part is strongly stable (strong spectral abscissa <
    0).  Discrete time: all roots inside the unit circle.
    """
    _check_kwargs(kwargs, "is_stable")
    r = characteristic_roots(sys, xeq=xeq, ueq=ueq, params=params)
    if r.n_structural and exclude_structural is None:
        raise ValueError(
            f"is_stable: {r.name or 'the system'} has {r.n_structural} "
            "structural root(s) (lambda = 0 for every delay value, e.g. the "
            "agreement mode of a consensus network), so it is not "
            "asymptotically stable; pass exclude_structural=True to ask "
            "whether all other roots are stable, or exclude_structural=False"
            " for strict asymptotic stability")
    if exclude_structural:
        return r.stable_except_structural
    return r.stable


# ---------------------------------------------------------------------------
# delay margin
# ---------------------------------------------------------------------------

@dataclass(repr=False)
class DelayMargin:
    """Delay margin of a linear delayed system (all delays scaled together).

    Attributes
    ----------
    factor : float
        Smallest s > 0 such that the system with delays ``s * delays`` has a
        characteristic root on the imaginary axis (where it loses
        stability); ``inf`` when none was found (see `bound`, `evidence`);
        0 if the system is already unstable for vanishing delays.
    frequency : float
        Crossing frequency omega (rad/s) of the root ``j omega`` at that
        scaling (nan if none).
    delays : ndarray
        The nominal channel delays.
    critical_delays : ndarray
        ``factor * delays``.
    delay : float or None
        For a system with a single distinct delay: the critical delay in
        seconds; None otherwise.
    bound : float
        Scalings searched: ``inf`` when the result holds for every
        scaling (single delay, or a delay-independent certificate).
    method : str
    evidence : str
        Why the answer holds (certificate, search ranges, minimum values).
    n_structural : int
        Structural roots (lambda = 0 for every delay), ignored by the
        margin.
    """
    factor: float
    frequency: float
    delays: np.ndarray
    critical_delays: np.ndarray
    delay: Optional[float]
    bound: float
    method: str
    evidence: str
    n_structural: int = 0
    crossings: list = field(default_factory=list)

    @property
    def stable_nominal(self) -> bool:
        """True if the nominal delays (s = 1) are inside the margin."""
        return self.factor > 1

    def __float__(self):
        return float(self.factor)

    def __repr__(self):
        d = (f", critical delay {self.delay:.10g} s" if self.delay is not None
             and np.isfinite(self.factor) else "")
        return (f"DelayMargin(factor={self.factor:.10g}, frequency="
                f"{self.frequency:.10g} rad/s{d}; searched scalings up to "
                f"{self.bound:g}; {self.method}"
                + (f"; {self.n_structural} structural root(s) ignored"
                   if self.n_structural else "")
                + f"\n  evidence: {self.evidence})")


def _p22(lft, omega):
    """Channel loop P22(j omega) = C2 (j omega I - A)^-1 B2 + D22."""
    s = 1j * np.asarray(omega, dtype=float)
    n, m = lft.n, lft.m
    out = np.empty((s.size, m, m), dtype=complex)
    if n == 0:
        out[:] = lft.D22
        return out
    w, V = np.linalg.eig(lft.A)
    cond = np.linalg.cond(V)
    if cond < 1e8:
        CV = lft.C2 @ V
        VB = np.linalg.solve(V, lft.B2)
        with np.errstate(all="ignore"):
            d = 1.0 / (s[:, None] - w[None, :])          # (ns, n)
        out[:] = np.einsum("in,kn,nj->kij", CV, d, VB, optimize=True) + \
            lft.D22
        return out
    eye = np.eye(n)
    for k, sk in enumerate(s):
        out[k] = lft.C2 @ np.linalg.solve(sk * eye - lft.A, lft.B2) + lft.D22
    return out


def _polish_crossing(lft, omega, s, maxiter=50):
    """2-D Newton on det M(j omega; s tau) = 0 in the real unknowns
    (omega, s).  Returns (omega, s, ok)."""
    tau0 = lft.tau
    for _ in range(maxiter):
        if not (s > 0 and np.isfinite(s) and omega > 0):
            return omega, s, False
        cf = _CharFun(lft.with_delays(s * tau0))
        lam = 1j * omega
        M, dM = cf.matrix(lam)
        ident = np.zeros_like(dM)
        ident[:lft.n, :lft.n] = np.eye(lft.n)
        Dl = dM - ident                                 # delay part
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            try:
                X = np.linalg.solve(M, np.hstack([1j * dM, (lam / s) * Dl]))
            except np.linalg.LinAlgError:
                return omega, s, True
            k = M.shape[0]
            a, b = np.trace(X[:, :k]), np.trace(X[:, k:])
        J = np.array([[a.real, b.real], [a.imag, b.imag]])
        try:
            d = np.linalg.solve(J, [-1.0, 0.0])
        except np.linalg.LinAlgError:
            return omega, s, False
        omega, s = omega + d[0], s + d[1]
        if abs(d[0]) <= 1e-15 * max(1, omega) and \
                abs(d[1]) <= 1e-15 * max(1, s):
            return omega, s, True
    return omega, s, abs(d[0]) < 1e-10 * max(1, omega)


def _count_outside(P):
    """Number of eigenvalues of each P[k] with modulus > 1."""
    ev = np.linalg.eigvals(P)
    return np.sum(np.abs(ev) > 1.0, axis=-1), ev


def _single_delay_crossings(lft, wgrid):
    """All (omega, s) with j omega a root for delays s*tau, for a system
    whose channels share one delay tau: e^{j omega s tau} is then an
    eigenvalue of P22(j omega) on the unit circle."""
    tau = lft.tau[0]
    cnt, _ = _count_outside(_p22(lft, wgrid))
    out = []
    for i in np.flatnonzero(cnt[1:] != cnt[:-1]):
        lo, hi = wgrid[i], wgrid[i + 1]
        clo = cnt[i]
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            c, _ = _count_outside(_p22(lft, [mid]))
            if c[0] == clo:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-15 * hi:
                break
        w = 0.5 * (lo + hi)
        ev = np.linalg.eigvals(_p22(lft, [w])[0])
        mu = ev[np.argmin(np.abs(np.abs(ev) - 1))]
        phase = np.angle(mu) % (2 * np.pi)
        s = phase / (w * tau) if phase > 0 else 2 * np.pi / (w * tau)
        w2, s2, ok = _polish_crossing(lft, w, s)
        if ok and w2 > 0 and s2 > 0:
            # the polished s may have jumped a period: bring it back
            period = 2 * np.pi / (w2 * tau)
            s2 = s2 % period
            if s2 <= 1e-12 * period:
                s2 += period
            w, s = w2, s2
        out.append((w, s))
    return out


def _winding_crossings(lft, wgrid, sgrid):
    """Zeros of F(omega, s) = det(I - diag(e^{-j omega s tau}) P22(j omega))
    on a grid, located by the winding number of arg F around each cell."""
    tau = lft.tau
    P = _p22(lft, wgrid)                                  # (nw, m, m)
    m = lft.m
    ph = np.empty((wgrid.size, sgrid.size))
    for i0 in range(0, sgrid.size, 64):
        sg = sgrid[i0:i0 + 64]
        E = np.exp(-1j * wgrid[:, None, None] * sg[None, :, None] *
                   tau[None, None, :])                    # (nw, ns, m)
        F = np.linalg.det(np.eye(m) - E[..., :, None] * P[:, None])
        ph[:, i0:i0 + 64] = np.angle(F)

    def dphi(a, b):
        return np.angle(np.exp(1j * (b - a)))
    # counter-clockwise around the cell (w_i, s_j)-(w_i+1, s_j+1)
    wind = (dphi(ph[:-1, :-1], ph[1:, :-1]) + dphi(ph[1:, :-1], ph[1:, 1:])
            + dphi(ph[1:, 1:], ph[:-1, 1:]) + dphi(ph[:-1, 1:], ph[:-1, :-1]))
    cells = np.argwhere(np.abs(wind) > np.pi)
    out = []
    for i, j in cells:
        w0 = 0.5 * (wgrid[i] + wgrid[i + 1])
        s0 = 0.5 * (sgrid[j] + sgrid[j + 1])
        w, s, ok = _polish_crossing(lft, w0, s0)
        if ok and w > 0 and s > 0 and abs(w - w0) < 2 * (wgrid[i + 1] -
                                                         wgrid[i]) + 1e-9 \
                and abs(s - s0) < 2 * (sgrid[j + 1] - sgrid[j]) + 1e-9:
            out.append((w, s))
        else:
            out.append((w0, s0))
    return out


def delay_margin(sys, *, scale_max: float = 10.0, xeq=None, ueq=None,
                 params=None, omega_num: Optional[int] = None,
                 **kwargs) -> DelayMargin:
    """Smallest common scaling of all delays at which stability is lost.

    Parameters
    ----------
    sys : LinearDelaySystem, DelaySystem
        Continuous time.  A non-linear system is linearised at `xeq`,
        `ueq`.
    scale_max : float, optional
        Largest scaling searched when the system has several distinct
        delays (default 10).  With a single distinct delay every scaling is
        covered exactly and `scale_max` is not used.
    xeq, ueq, params : optional
        Operating point of a non-linear system.
    omega_num : int, optional
        Number of frequency samples of the search (default 4000 for one
        delay; chosen from the phase resolution for several).

    Returns
    -------
    DelayMargin
        `factor` (inf when none found), `frequency`, `critical_delays`,
        `delay` (seconds, single delay), and the `evidence`.

    Raises
    ------
    ValueError
        Discrete-time systems (use `allmargin` for loop delay margins in
        samples, or `stability_chart`), systems without delays, unknown
        keywords, a non-linear system without operating point.

    Notes
    -----
    Stability can only be lost when a root crosses the imaginary axis at
    some j omega, 0 < omega <= ||skew(A)|| + || |B2| |C2| || (the bound on
    |Im| of roots with Re >= 0, see `characteristic_roots`); at such a crossing ``det(I - diag(e^{-j omega
    s tau}) P22(j omega)) = 0`` with P22 the channel loop of the core.

    * One distinct delay: ``e^{j omega s tau}`` must be an eigenvalue of
      P22(j omega) on the unit circle.  The number of eigenvalues outside
      the unit circle is tracked on a frequency grid, its changes located by
      bisection, and each crossing polished by Newton in (omega, s).  All
      scalings are covered (crossings recur periodically in s).
    * Several delays: first the delay-independent test
      ``rho(|P22(j omega)|) < 1`` for all sampled omega (then no root can
      reach the axis for *any* delays, not only scalings: factor inf,
      bound inf).  Otherwise the zeros of the 2-D function above are
      located on an (omega, s) grid by their winding number, s in (0,
      scale_max], and polished by Newton.

    Both searches are on grids: two crossings within one cell can be
    missed, and crossings at omega below 1e-6 times the bound are not
    resolved.  Structural roots (lambda = 0 for every delay: consensus
    agreement modes) are ignored and counted in `n_structural`.  The system
    must be stable for vanishing delays (otherwise the factor is 0).
    Neutral systems are accepted when their difference part is strongly
    stable (else the factor is 0: arbitrarily small delay changes can
    destabilise them).
    """
    _check_kwargs(kwargs, "delay_margin")
    if not (np.isfinite(scale_max) and scale_max > 0):
        raise ValueError(f"delay_margin: scale_max must be finite and > 0, "
                         f"got {scale_max!r}")
    lft = _prepare(sys, xeq, ueq, params, "delay_margin")
    if lft.dt:
        raise ValueError(
            "delay_margin: the system is discrete-time (delays in whole "
            "samples cannot be scaled continuously); use allmargin(L) for the "
            "delay margin of a loop in samples, or stability_chart")
    if lft.m == 0:
        raise ValueError("delay_margin: the system has no delays to scale")
    tau = lft.tau.copy()
    nstruct = _structural(lft)
    h = np.unique(tau)

    def result(factor, w, bound, method, evidence, crossings=()):
        return DelayMargin(
            factor=float(factor), frequency=float(w), delays=tau,
            critical_delays=tau * factor, delay=float(h[0] * factor)
            if h.size == 1 else None, bound=float(bound), method=method,
            evidence=evidence, n_structural=nstruct,
            crossings=list(crossings))

    if lft.neutral:
        cD = _strong_abscissa(lft)
        if cD >= 0:
            return result(0.0, np.nan, np.inf, "strong stability test",
                          f"the difference part is not strongly stable "
                          f"(strong spectral abscissa {cD:.4g} >= 0)")
    # vanishing delays: the steady-state matrix
    ev0 = np.linalg.eigvals(lft.steady_state_matrix()) if lft.n else \
        np.zeros(0)
    scale = max(1.0, np.linalg.norm(lft.A, 2) if lft.n else 0.0)
    nonstruct = ev0[np.abs(ev0) > 1e-8 * scale]
    if nonstruct.size and nonstruct.real.max() >= -1e-12 * scale:
        k = int(np.argmax(nonstruct.real))
        return result(0.0, abs(nonstruct[k].imag), np.inf,
                      "zero-delay limit",
                      f"unstable for vanishing delays: A + B2 (I - D22)^-1 "
                      f"C2 has the eigenvalue {nonstruct[k]:.6g}")
    wmax = 1.02 * (_neutral_bound(lft, 0.0) if lft.neutral
                   else _box(lft, 0.0)[1])
    if lft.neutral:
        wmax = max(wmax, 10.0 * (np.linalg.norm(lft.A, 2) + 1))
    wmin = 1e-6 * wmax
    if h.size == 1:
        num = 4000 if omega_num is None else int(omega_num)
        wgrid = np.unique(np.concatenate([
            np.logspace(np.log10(wmin), np.log10(wmax), num // 2),
            np.linspace(wmin, wmax, num // 2)]))
        cr = _single_delay_crossings(lft, wgrid)
        if not cr:
            return result(np.inf, np.nan, np.inf,
                          "unit-circle eigenvalues of P22(j omega)",
                          f"no eigenvalue of the channel loop P22(j omega) "
                          f"crosses the unit circle for omega in "
                          f"[{wmin:.3g}, {wmax:.3g}] (beyond, no root can "
                          "lie on the imaginary axis): stable for every "
                          "value of the delay")
        w, s = min(cr, key=lambda c: c[1])
        return result(s, w, np.inf, "unit-circle eigenvalues of P22(j omega)",
                      f"{len(cr)} crossing frequencies in (0, {wmax:.3g}]; "
                      f"the first crossing at s = {s:.10g}", cr)
    # several delays: delay-independent certificate first
    num = 3000 if omega_num is None else int(omega_num)
    wc = np.unique(np.concatenate([
        np.logspace(np.log10(wmin), np.log10(wmax), num // 2),
        np.linspace(wmin, wmax, num // 2)]))
    P = _p22(lft, wc)
    rho = np.max(np.abs(np.linalg.eigvals(np.abs(P))), axis=-1)
    if np.all(rho < 1):
        return result(np.inf, np.nan, np.inf,
                      "delay-independent test rho(|P22(j omega)|) < 1",
                      f"max over {wc.size} frequencies in [{wmin:.3g}, "
                      f"{wmax:.3g}] of rho(|P22(j omega)|) = 1 - "
                      f"{1 - rho.max():.3g} < 1: no root can reach the "
                      "imaginary axis for any delay values (scalings or "
                      "not); beyond the range no root can lie on the axis")
    tmax = tau.max()
    step_w = 0.25 / (scale_max * tmax)
    step_s = 0.25 / (wmax * tmax)
    nw = int(min(3000, max(200, np.ceil((wmax - wmin) / step_w))))
    ns = int(min(3000, max(200, np.ceil(scale_max / step_s))))
    wgrid = np.unique(np.concatenate([
        np.linspace(wmin, wmax, nw),
        np.logspace(np.log10(wmin), np.log10(wmax), 100)]))
    sgrid = np.linspace(scale_max / ns / 10, scale_max, ns)
    cr = [c for c in _winding_crossings(lft, wgrid, sgrid)
          if 0 < c[1] <= scale_max * (1 + 1e-12)]
    if not cr:
        return result(np.inf, np.nan, scale_max,
                      "winding-number search on an (omega, s) grid",
                      f"no zero of det(I - diag(e^(-j omega s tau)) P22(j "
                      f"omega)) on a {wgrid.size} x {sgrid.size} grid, omega "
                      f"in [{wmin:.3g}, {wmax:.3g}], s in (0, {scale_max:g}]"
                      f"; rho(|P22|) reaches {rho.max():.4g} so no "
                      "delay-independent certificate")
    w, s = min(cr, key=lambda c: c[1])
    return result(s, w, scale_max, "winding-number search on an (omega, s) "
                  "grid + Newton", f"{len(cr)} crossing(s) with s <= "
                  f"{scale_max:g}; the first at s = {s:.10g}, omega = "
                  f"{w:.10g}", cr)


# ---------------------------------------------------------------------------
# stability chart
# ---------------------------------------------------------------------------

@dataclass(repr=False)
class StabilityChart:
    """Stability over a grid of two delays.

    Attributes
    ----------
    tau_i, tau_j : ndarray
        Grid values of the two delays (seconds; samples if discrete).
    abscissa : ndarray, shape (len(tau_j), len(tau_i))
        Spectral abscissa without structural roots (continuous time,
        clipped below at `floor`) or spectral radius - 1 (discrete).
    stable : ndarray of bool
        ``abscissa < 0``.
    channels : tuple
        Channel indices set by each axis.
    nominal : ndarray
        The nominal delays.
    n_structural : int
        Structural roots ignored.
    floor : float
        Lower clip of `abscissa` (the search region of each point).
    """
    tau_i: np.ndarray
    tau_j: np.ndarray
    abscissa: np.ndarray
    stable: np.ndarray
    channels: tuple
    nominal: np.ndarray
    n_structural: int = 0
    floor: float = -np.inf
    dt: float = 0

    def __repr__(self):
        return (f"StabilityChart({self.abscissa.shape[1]} x "
                f"{self.abscissa.shape[0]} grid over channels "
                f"{self.channels}: {int(self.stable.sum())} stable points, "
                f"{int((~self.stable).sum())} unstable"
                + (f"; {self.n_structural} structural root(s) ignored"
                   if self.n_structural else "") + ")")

    def plot(self, ax=None, **kwargs):
        """Filled map (stable / unstable), the boundary (abscissa = 0) and
        the nominal point; returns the matplotlib axes."""
        import matplotlib.pyplot as plt
        from matplotlib.colors import ListedColormap
        if ax is None:
            _, ax = plt.subplots()
        Ti, Tj = np.meshgrid(self.tau_i, self.tau_j)
        ax.contourf(Ti, Tj, self.stable.astype(float), levels=[-0.5, 0.5,
                                                              1.5],
                    cmap=ListedColormap(["#f4b6b6", "#b9e4b9"]), **kwargs)
        a = np.where(np.isfinite(self.abscissa), self.abscissa, -1e300)
        if a.min() < 0 < a.max():
            ax.contour(Ti, Tj, a, levels=[0.0], colors="k", linewidths=1.2)
        ci, cj = self.channels
        ni = self.nominal[np.atleast_1d(ci)[0]]
        nj = self.nominal[np.atleast_1d(cj)[0]]
        ax.plot([ni], [nj], "k*", ms=10, label="nominal")
        unit = "samples" if self.dt else "s"
        ax.set_xlabel(f"delay of channel(s) {ci} [{unit}]")
        ax.set_ylabel(f"delay of channel(s) {cj} [{unit}]")
        ax.set_title("Stability chart (green: stable)")
        return ax


def _channel_set(c, m, what):
    idx = np.atleast_1d(np.asarray(c))
    if idx.size == 0 or idx.dtype.kind not in "iu":
        raise TypeError(f"stability_chart: {what} must be a channel index or "
                        f"a sequence of channel indices, got {c!r}")
    if np.any(idx < 0) or np.any(idx >= m):
        raise ValueError(f"stability_chart: {what} = {c!r} is out of range; "
                         f"the system has {m} channels (0..{m - 1})")
    return idx


def stability_chart(sys, channels, grid, *, xeq=None, ueq=None,
                    params=None, **kwargs) -> StabilityChart:
    """Stability map over two delays (the others held at their values).

    Parameters
    ----------
    sys : LinearDelaySystem or DelaySystem
    channels : (int or sequence, int or sequence)
        Channel(s) whose delay is set by the first and by the second grid
        axis (a sequence sets several channels to the same value).
    grid : (array_like, array_like)
        Delay values of the two axes (>= 0; whole samples if discrete).
    xeq, ueq, params : optional
        Operating point of a non-linear system.

    Returns
    -------
    StabilityChart
        With `.plot()`.

    Notes
    -----
    Each grid point is decided by the characteristic roots with ``Re >=
    -1/tau_max`` (exhaustive there, see `characteristic_roots`);
    structural roots are ignored.  The boundary drawn by `plot` is the
    interpolated zero level of the abscissa, so it is only as fine as the
    grid.
    """
    _check_kwargs(kwargs, "stability_chart")
    lft = _lft_data(sys, xeq=xeq, ueq=ueq, params=params)
    try:
        ci, cj = channels
    except (TypeError, ValueError):
        raise TypeError("stability_chart: channels must be a pair (i, j) of "
                        "channel indices") from None
    ci = _channel_set(ci, lft.m, "channels[0]")
    cj = _channel_set(cj, lft.m, "channels[1]")
    if np.intersect1d(ci, cj).size:
        raise ValueError("stability_chart: the two axes set the same "
                         "channel")
    try:
        gi, gj = grid
    except (TypeError, ValueError):
        raise TypeError("stability_chart: grid must be a pair of arrays of "
                        "delay values") from None
    from .lft import _check_delays
    gi = _check_delays(gi, lft.dt, "stability_chart: grid[0]")
    gj = _check_delays(gj, lft.dt, "stability_chart: grid[1]")
    A = np.empty((gj.size, gi.size))
    nominal = lft.tau.copy()
    tall = np.concatenate([gi, gj, nominal])
    floor = -1.0 / max(tall.max(), 1e-300) if not lft.dt else -1.0
    nstruct = 0
    for b, tj in enumerate(gj):
        for a, ti in enumerate(gi):
            tau = nominal.copy()
            tau[ci] = ti
            tau[cj] = tj
            l2 = lft.with_delays(tau).fold_zero_delays()
            nstruct = max(nstruct, _structural(l2))
            if l2.dt:
                r = _roots_discrete(l2, None, None)
                A[b, a] = r.abscissa_nonstructural - 1.0
                continue
            if l2.m == 0:
                ev = np.linalg.eigvals(l2.A)
                ok = np.abs(ev) > 1e-8 * max(1, np.linalg.norm(l2.A, 2)) \
                    if _structural(l2) else np.ones(ev.size, bool)
                A[b, a] = max(ev[ok].real.max() if ok.any() else floor,
                              floor)
                continue
            fl = -1.0 / l2.tau.max()
            if l2.neutral:
                sa = _strong_abscissa(l2)
                fl = max(fl, sa + 0.1 / l2.tau.max()) if np.isfinite(sa) \
                    else fl
                if np.isfinite(sa) and sa >= 0:
                    A[b, a] = sa
                    continue
            r = _roots_continuous(l2, fl, None, None, _DENSE_MAX)
            A[b, a] = max(r.abscissa_nonstructural, floor)
    return StabilityChart(
        tau_i=gi, tau_j=gj, abscissa=A, stable=A < 0,
        channels=(ci.tolist() if ci.size > 1 else int(ci[0]),
                  cj.tolist() if cj.size > 1 else int(cj[0])),
        nominal=nominal, n_structural=nstruct, floor=floor,
        dt=lft.dt if lft.dt else 0)
