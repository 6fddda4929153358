"""Discretisation internals of the spectrum solver (`spectrum`).

The rightmost characteristic roots are eigenvalues of the infinitesimal
generator of the solution semigroup, discretised by Chebyshev collocation on
[-tau_max, 0] (Breda, Maset & Vermiglio, SIAM J. Sci. Comput. 27, 2005).
This module holds what that needs and nothing else:

- Chebyshev points, differentiation and interpolation matrices, and the
  degree that resolves the exponentials of a disc of roots;
- the discretised generator, dense (a generalised eigenproblem for neutral /
  delay-algebraic systems) or as a shift-invert operator for ARPACK, and the
  eigenvalues of it that resolve a half plane (`_ig_eigenvalues`): one
  discretisation when it fits, else (retarded) dense discretisations of the
  frequency-shifted system ``y = e^{-sigma t} x`` tiling the root box along
  the imaginary axis (`_frequency_tiles`), else the largest discretisation
  allowed with the part of the half plane it resolves reported.  Every
  loop is bounded (tile count, shifts, bisections) and honours a deadline;
- the exact lifted (shift-register) state matrix in discrete time.

The degree N is chosen from the a-priori root boxes of `root_bounds` (a
tighter loop-gain box when the norm box asks for too large a degree).
Newton refinement is in `newton`, the result type in `roots_result`, the
public functions in `spectrum`.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.special import ive

from .root_bounds import _box, _neutral_bound, _row_bound, _tight_box

__all__: list = []

_N_CAP_DENSE = 160     # largest Chebyshev degree of one dense generator
_N_CAP_SPARSE = 80     # ... of one ARPACK (shift-invert) generator
_N_TILES = (48, 64, 96, 128, 160)   # degrees tried for frequency tiles
_MAX_TILES = 400       # frequency-shifted tiles per half plane (60: ARPACK)
_TIGHT_MAX = 300       # largest n, m for the loop-gain box (Hamiltonian)
_MAX_SIZE = 200_000    # default largest dimension of a discretised generator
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


def _log_iv(nu, x):
    """log I_nu(x) for x > 0: from `ive` while it does not underflow, else
    Debye's uniform asymptotic expansion (relative error O(1/nu), far below
    what the degree choice needs)."""
    with np.errstate(all="ignore"):
        v = float(ive(nu, x))
    if v > 1e-290:
        return math.log(v) + x
    z = x / nu
    sq = math.sqrt(1.0 + z * z)
    eta = sq + math.log(z / (1.0 + sq))
    return nu * eta - 0.5 * math.log(2 * math.pi * nu) - 0.5 * math.log(sq)


def _degree_for_radius(R, cap):
    """Smallest Chebyshev degree resolving e^{c t}, |c| <= R, on [-1, 1]:
    the Chebyshev coefficients of e^{ct} are bounded by 2 I_k(|c|).
    Returns cap + 1 when no degree <= cap does."""
    if R <= 0:
        return 4
    target = math.log(_IG_TOL) - math.log(2)
    # below N + 1 = R the coefficients are far above the target
    # (log I_R(R) > 0.53 R - log(2 pi R) / 2 > -23), so start there
    for N in range(max(6, int(R) - 1), int(cap) + 1):
        if _log_iv(N + 1, R) < target:
            return max(N + 2, 8)
    return int(cap) + 1


def _radius_for_degree(N):
    """Largest R (up to 1e-6 relative) with `_degree_for_radius(R) <= N`:
    the radius, in units of 2 / tau_max, of the disc of exponents e^{lam
    theta} that the degree-N collocation resolves (0 if none)."""
    if _degree_for_radius(1e-9, N) > N:
        return 0.0
    lo, hi = 0.0, float(N)
    if _degree_for_radius(hi, N) <= N:
        return hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _degree_for_radius(mid, N) <= N:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-6 * hi:
            break
    return lo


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
    dtype = np.result_type(lft.A, lft.B2, lft.C2, lft.D22, float)
    if not lft.neutral:
        dim = n * (N + 1)
        L = np.zeros((dim, dim), dtype=dtype)
        for j in range(N + 1):
            L[:n, j * n:(j + 1) * n] = (lft.B2 * Lc[:, j]) @ lft.C2
        L[:n, :n] += lft.A
        L[n:, :] = np.kron(Dt[1:, :], np.eye(n))
        return L, None
    q = n + m
    dim = q * (N + 1)
    L = np.zeros((dim, dim), dtype=dtype)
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


# ---------------------------------------------------------------------------
# the eigenvalues that resolve a half plane
# ---------------------------------------------------------------------------

class _Deadline:
    """Wall-clock limit of one root search (`timeout` seconds, or none)."""

    def __init__(self, timeout=None):
        self.timeout, self.hit = timeout, False
        self.t_end = None if timeout is None else time.monotonic() + timeout

    def passed(self):
        return self.t_end is not None and time.monotonic() > self.t_end


@dataclass
class _IGResult:
    """Eigenvalues `ev` (degree `N`) resolving ``Re >= region``, ``|Im| <=
    imag_max``; `complete` (else `reason`) and `method`."""
    ev: np.ndarray
    N: int
    region: float
    complete: bool
    method: str
    reason: str = ""
    imag_max: float = math.inf


def _shift_lft(lft, sigma):
    """The system of y = e^{-sigma t} x: its roots are those of `lft` minus
    sigma, exactly (y' = (A - sigma) y + B2 e^{-sigma tau} C2 y(t - tau);
    for D22 != 0 the channel rows are scaled instead)."""
    with np.errstate(over="ignore"):
        e = np.exp(-sigma * lft.tau)
    A = lft.A - sigma * np.eye(lft.n)
    if lft.neutral:
        return replace(lft, A=A, C2=e[:, None] * lft.C2,
                       D22=e[:, None] * lft.D22)
    return replace(lft, A=A, B2=lft.B2 * e)


def _dense_eigs(lft, N):
    L, M = _ig_dense(lft, N)
    if not np.all(np.isfinite(L)):
        return np.zeros(0, complex)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ev = sla.eigvals(L, M, check_finite=False) if M is not None \
            else sla.eigvals(L, check_finite=False)
    return ev[np.isfinite(ev)]


def _ig_eigenvalues(lft, region, N, dense_max, num, strong,
                    max_size=_MAX_SIZE, deadline=None, partial=True):
    """Eigenvalues of the discretised generator resolving Re >= region.

    One dense discretisation when the degree the a-priori bound asks for
    fits (dimension <= dense_max), one ARPACK shift-invert discretisation
    when it fits `max_size` (large retarded systems), else (retarded)
    frequency-shifted dense tiles along the imaginary axis, else the largest
    discretisation allowed with the resolved part of the region reported.
    Every loop is bounded.  Returns an `_IGResult`."""
    tmax = lft.tau.max()
    neutral = lft.neutral
    bound = _neutral_bound if neutral else _row_bound
    n_eq = lft.n + (lft.m if neutral else 0)
    deadline = deadline or _Deadline()
    kind = "DDAE" if neutral else "DDE"

    boxes = {}

    def boxf(r):                      # the tighter box once one is needed
        if tight and r not in boxes:
            b = _box(lft, r)
            boxes[r] = _tight_box(lft, r, b) or b
        return boxes[r] if tight else _box(lft, r)
    tight = False

    def degree(r, cap):
        rho = bound(lft, r) if neutral else boxf(r)[2]
        if not np.isfinite(rho):
            return None
        return _degree_for_radius(rho * tmax / 2, cap)

    def resolved(Nd):                 # radius of |lambda| resolved by Nd
        return 2.0 * _radius_for_degree(Nd) / tmax

    def use_sparse(Nd):
        dim = n_eq * (Nd + 1)
        return (not neutral) and dim > dense_max and dim > 60

    def one(Nd, r, complete, reason="", imag_max=math.inf):
        dim = n_eq * (Nd + 1)
        if use_sparse(Nd):
            return _arpack_tiles(lft, Nd, r, num, complete, reason,
                                 imag_max, deadline, boxf(r))
        ev = _dense_eigs(lft, Nd)
        return _IGResult(ev, Nd, r, complete,
                         f"Chebyshev collocation of the {kind} generator "
                         f"(dense, dim {dim}) + Newton", reason, imag_max)

    if N is not None:
        N = int(N)
        if n_eq * (N + 1) > max_size:
            raise ValueError(
                f"characteristic_roots: N = {N} gives a discretised "
                f"generator of dimension {n_eq * (N + 1)} > max_size = "
                f"{max_size}; lower N or raise max_size")
        Nreq = degree(region, 10 ** 6)
        complete = Nreq is not None and N >= Nreq
        reason = "" if complete else (
            f"N = {N} is below the degree "
            f"{'(unbounded)' if Nreq is None else Nreq} that the a-priori "
            f"bound asks for to resolve every root with Re >= {region:.4g};"
            f" only roots with |lambda| <= {resolved(N):.4g} are resolved")
        return one(N, region, complete, reason,
                   math.inf if complete else resolved(N))
    ncap_d = min(_N_CAP_DENSE, dense_max // n_eq - 1)
    ncap_s = min(_N_CAP_SPARSE, max_size // n_eq - 1)
    Nreq = degree(region, max(ncap_d, ncap_s, 8))
    if (Nreq is None or Nreq > max(ncap_d, ncap_s)) and not neutral and \
            lft.n <= _TIGHT_MAX and lft.m <= _TIGHT_MAX:
        tight = True                  # norms too coarse: the loop-gain box
        Nreq = degree(region, max(ncap_d, ncap_s, 8))
    if Nreq is not None and Nreq <= ncap_d:
        return one(Nreq, region, True)
    if Nreq is not None and Nreq <= ncap_s and use_sparse(Nreq):
        return one(Nreq, region, True)
    if not neutral:
        nts = [d for d in _N_TILES if n_eq * (d + 1) <= min(dense_max,
                                                            max_size)]
        if nts:
            return _frequency_tiles(lft, region, nts, deadline, partial,
                                    boxf)
        nts = [d for d in _N_TILES[:2] if n_eq * (d + 1) <= max_size]
        if nts and n_eq * (nts[0] + 1) > 60:
            return _frequency_tiles(lft, region, nts, deadline, partial,
                                    boxf, sparse=True, num=num)
    # the largest single discretisation allowed, the region it resolves
    cap = ncap_d if (neutral or n_eq * (ncap_d + 1) >= n_eq * (ncap_s + 1)
                     or ncap_s < 8) else ncap_s
    if cap < 4:
        raise ValueError(
            f"characteristic_roots: a discretised generator of this system "
            f"({n_eq} equations) needs dimension >= {5 * n_eq}; raise "
            f"{'dense_max' if neutral or ncap_s < 8 else 'max_size'} (now "
            f"{dense_max if neutral or ncap_s < 8 else max_size})")
    rho_cap = resolved(cap)
    step, hi = 1.0 / tmax, None
    for _ in range(64):               # bounded: the box grows with |r| too
        d = degree(region + step, cap)
        if d is not None and d <= cap:
            hi = region + step
            break
        if region + step > rho_cap:
            break
        step *= 2
    if hi is not None:
        lo = region + step / 2 if step > 1.0 / tmax else region
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            d = degree(mid, cap)
            if d is None or d > cap:
                lo = mid
            else:
                hi = mid
        return one(cap, hi, False,
                   f"the largest discretisation allowed (N = {cap}) "
                   f"resolves only Re >= {hi:.4g}, not the requested "
                   f"Re >= {region:.4g}")
    rho = bound(lft, region) if neutral else boxf(region)[2]
    return one(cap, region, False,
               f"the a-priori bound on |lambda| for Re >= {region:.4g} "
               f"({rho:.4g}) exceeds what the largest discretisation "
               f"allowed (N = {cap}) resolves; only roots with |lambda| <= "
               f"{rho_cap:.4g} are resolved", rho_cap)


def _frequency_tiles(lft, region, degrees, deadline, partial=True,
                     boxf=None, sparse=False, num=None):
    """Retarded systems whose root box is too tall for one discretisation:
    tile the box ``region <= Re <= x*``, ``0 <= Im <= y*`` with discs
    around sigma_j = c + j y_j, each the dense discretisation (degree from
    `degrees`) of the frequency-shifted system `_shift_lft(lft, sigma_j)`,
    whose eigenvalues near 0 are the roots near sigma_j (`sparse`: the k
    eigenvalues nearest 0 by ARPACK shift-invert, the disc cut to the
    k-th of them, k doubled up to 800; at most 60 tiles).  With `partial`
    False, a box needing too many tiles is not searched (empty result)."""
    tmax = lft.tau.max()
    boxf = boxf or (lambda rr: _box(lft, rr))
    reason = ""
    complete = True
    r = region
    xmax, ymax, _ = boxf(r)
    rad = {d: 2.0 * _radius_for_degree(d) / tmax for d in degrees}
    Nt = next((d for d in degrees
               if np.isfinite(xmax) and rad[d] >= 1.25 * 0.5 *
               (max(xmax, r + 0.1 / tmax) - r)), degrees[-1])
    rho = rad[Nt]

    def fits(rr):
        xm, ym, _ = boxf(rr)
        return np.isfinite(ym) and \
            0.5 * (max(xm, rr + 0.1 / tmax) - rr) <= rho / 1.25
    if not fits(r):                   # too wide: shrink (bounded search)
        step, hi = 1.0 / tmax, None
        for _ in range(64):
            if fits(region + step):
                hi = region + step
                break
            step *= 2
        if hi is None:
            return _IGResult(np.zeros(0, complex), Nt, region, False,
                             "frequency tiles (none fitted)",
                             "no frequency tile fits the root box", 0.0)
        lo = region + step / 2 if step > 1.0 / tmax else region
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if fits(mid) else (mid, hi)
        r = hi
        complete = False
        reason = (f"frequency tiles of degree {Nt} resolve only "
                  f"Re >= {r:.4g}, not the requested Re >= {region:.4g}")
        xmax, ymax, _ = boxf(r)
    xmax = max(xmax, r + 0.1 / tmax)
    c = 0.5 * (r + xmax)
    h = 0.5 * (xmax - r)
    hh = math.sqrt(rho * rho - h * h)
    need = 1 + max(0, math.ceil((ymax - hh) / (1.9 * hh)))
    cap = 60 if sparse else _MAX_TILES
    if need > cap and not partial:
        return _IGResult(np.zeros(0, complex), Nt, r, False,
                         "frequency tiles (not run)",
                         f"covering the root box of Re >= {r:.4g} (|Im| <= "
                         f"{ymax:.4g}) needs {need} tiles > {cap}",
                         0.0)
    found, y, covered, ntile = [], 0.0, 0.0, 0
    dim = lft.n * (Nt + 1)
    k = min(dim - 2, max(30, 2 * (num or 20)))
    kmax = min(dim - 2, 800)
    stuck = ""
    while covered < ymax:
        if ntile >= cap or deadline.passed():
            break
        sigma = complex(c, y) if y else c
        sl = _shift_lft(lft, sigma)
        if not sparse:
            mu = _dense_eigs(sl, Nt)
            rad, half_h = rho, hh
        else:
            op = _IGShiftInvert(sl, Nt, 0.0)
            lop = spla.LinearOperator(op.shape, matvec=op.matvec,
                                      dtype=complex if y else float)
            try:
                nu = spla.eigs(lop, k=k, which="LM",
                               return_eigenvectors=False, tol=1e-9,
                               ncv=min(dim - 1, 2 * k + 1), maxiter=5000,
                               v0=start_vector(dim))
            except spla.ArpackNoConvergence:
                stuck = "ARPACK did not converge"
                break
            mu = 1.0 / nu
            rad = min(rho, float(np.max(np.abs(mu))) * (1 - 1e-12))
            gap = rad <= 1.01 * h or \
                (y and y - math.sqrt(rad * rad - h * h) > covered)
            if gap:                   # disc too small: more eigenvalues
                if k < kmax:
                    k = min(kmax, 2 * k)
                    continue
                stuck = f"ARPACK's k reached its cap {kmax}"
                break
            half_h = math.sqrt(rad * rad - h * h)
        lam = sigma + mu
        keep = np.abs(mu) <= rad
        if y:
            keep &= lam.imag >= covered
        found.append(lam[keep])
        covered = y + half_h
        ntile += 1
        y = covered + 0.9 * half_h
    ev = np.concatenate(found) if found else np.zeros(0, complex)
    imag_max = math.inf
    if covered < ymax:
        complete = False
        why = (f"the timeout ({deadline.timeout:g} s) was reached"
               if deadline.passed() else
               stuck if stuck else
               f"the tile cap ({cap}) was reached")
        reason = ((reason + "; ") if reason else "") + (
            f"every root with Re >= {r:.4g} has |Im| <= {ymax:.4g}, but "
            f"only |Im| <= {covered:.4g} was searched: {why}")
        imag_max = covered
    method = (f"Chebyshev collocation of the frequency-shifted DDE "
              f"generator ({ntile} {'ARPACK' if sparse else 'dense'} "
              f"tiles of dim {dim} along Im in [0, {covered:.4g}]) + "
              "Newton")
    return _IGResult(ev, Nt, r, complete, method, reason, imag_max)


def _arpack_tiles(lft, N, region, num, complete, reason, imag_max,
                  deadline, box=None):
    """ARPACK shift-invert, tiling the box that holds every root with
    Re >= region (cut at |Im| <= imag_max) by disks {|lam - sigma_j| <=
    d_j} of the k eigenvalues nearest each shift (upper half plane; the
    spectrum is symmetric).  k is doubled up to 800, at most 60 shifts."""
    tmax = lft.tau.max()
    n_eq = lft.n
    dim = n_eq * (N + 1)
    xmax, ymax, _ = box or _box(lft, region)
    ymax = min(ymax, imag_max)
    xmax = max(xmax, region + 0.1 / tmax)
    c = 0.5 * (region + xmax)
    half = 0.5 * (xmax - region) * 1.001 + 1e-12
    k = min(dim - 2, max(30, 2 * (num or 20)))
    kmax = min(dim - 2, 800)
    found, y, covered, shifts = [], 0.0, 0.0, 0
    op0 = None
    why = ""
    while True:                       # bounded: k <= kmax, shifts <= 60
        if deadline.passed():
            why = f"the timeout ({deadline.timeout:g} s) was reached"
            break
        sigma = c + 1j * y
        if y == 0:
            op0 = op0 or _IGShiftInvert(lft, N, c)
            op = op0
            lop = spla.LinearOperator(op.shape, matvec=op.matvec,
                                      dtype=float)
        else:
            op = _IGShiftInvert(lft, N, sigma)
            lop = spla.LinearOperator(op.shape, matvec=op.matvec,
                                      dtype=complex)
        try:
            mu = spla.eigs(lop, k=k, which="LM", return_eigenvectors=False,
                           tol=1e-9, ncv=min(dim - 1, 2 * k + 1),
                           maxiter=5000, v0=start_vector(dim))
        except spla.ArpackNoConvergence:
            why = "ARPACK did not converge"
            break
        shifts += 1
        ev = sigma + 1.0 / mu
        d = float(np.max(np.abs(ev - sigma)))
        if d <= half or (y > 0 and y - math.sqrt(max(d * d - half * half,
                                                      0)) > covered):
            if k < kmax:                   # disk too small: more of them
                k = min(kmax, 2 * k)
                continue
            why = f"k reached its cap {kmax}"
            break
        h = math.sqrt(d * d - half * half)
        # keep each eigenvalue once: the part of this disk above `covered`
        inside = np.abs(ev - sigma) < d * (1 - 1e-12)
        keep = inside & ((np.abs(ev.imag) >= covered) if y > 0 else True)
        found.append(ev[keep])
        covered = y + h
        if covered >= ymax:
            break
        if shifts >= 60:
            why = "60 shifts were used"
            break
        y = covered + 0.9 * h
    ev = np.concatenate(found) if found else np.zeros(0, complex)
    if covered < ymax:
        complete = False
        reason = ((reason + "; ") if reason else "") + (
            f"the shift-invert tiling covered |Im| <= {covered:.4g} of "
            f"{ymax:.4g} only: {why}")
        imag_max = min(imag_max, covered)
    method = (f"Chebyshev collocation of the DDE generator (ARPACK "
              f"shift-invert, {shifts} shifts, k = {k}, tiling Re in "
              f"[{region:.3g}, {xmax:.3g}], Im in [0, {covered:.3g}]; dim "
              f"{dim}) + Newton")
    return _IGResult(ev, N, region, complete, method, reason, imag_max)


def start_vector(dim):
    """ARPACK's start vector: fixed (seeded), so that the same system gives
    the same roots in every run (scipy's default draws it from the
    operating system's randomness)."""
    return np.random.default_rng(20261216).standard_normal(dim)
