"""Bounds on the characteristic roots of a linear delayed system.

- a-priori bounds on the roots in a half plane ``Re >= r``: the norm bound
  on their modulus (`_row_bound`) and the box ``r <= Re <= x*``, ``|Im| <=
  y*`` from the Rayleigh quotient of ``Delta(lambda) v = 0`` (`_box`, as in
  Wu & Michiels, J. Comput. Appl. Math. 236, 2012), and a heuristic bound
  for neutral systems (`_neutral_bound`);
- a tighter box from the loop gain (`_tight_box`: Hamiltonian crossings of
  ``||diag(e^{-x tau}) C2 (s - A)^-1 B2|| = 1`` on vertical lines, Boyd,
  Balakrishnan & Kabamba 1989), for when the norm box is too coarse (a fast
  pole or mode far from the rightmost roots);
- the strong spectral abscissa of the delay-difference part of a neutral
  system (`_strong_abscissa`), to whose left its root chains accumulate.

The degree of the discretisation (`discretization`) is chosen from these
boxes; the delay margin (`margin`), the stability chart (`chart`) and the
solvers (`spectrum`) use them directly.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

__all__: list = []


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
            try:
                xmax = brentq(f, r, xmax + 1e-12,
                              xtol=1e-12 * max(1, abs(r)), maxiter=500)
            except RuntimeError:          # keep the (valid) looser bound
                pass
            xmax += 1e-9 * max(1.0, abs(xmax))
    radius = math.hypot(max(abs(r), abs(xmax)), ymax)
    return xmax, ymax, min(radius, _row_bound(lft, r))


def _crossings(A, B, C):
    """Frequencies w >= 0 at which a singular value of C (jw - A)^-1 B
    equals 1: the imaginary eigenvalues of the Hamiltonian [[A, B B^H],
    [-C^H C, -A^H]] (Boyd, Balakrishnan & Kabamba, Math. Control Signals
    Systems 2, 1989).  Eigenvalues within 1e-7 (relative) of the axis are
    taken as imaginary: more crossings, a larger (safe) bound."""
    Hm = np.block([[A, B @ B.conj().T], [-C.conj().T @ C, -A.conj().T]])
    if not np.all(np.isfinite(Hm)):
        return None
    ev = np.linalg.eigvals(Hm)
    scale = max(1.0, float(np.abs(ev).max()) if ev.size else 1.0)
    on = np.abs(ev.real) <= 1e-7 * scale
    return np.abs(ev.imag[on])


def _tight_box(lft, r, box=None):
    """Box ``r <= Re <= x*``, ``|Im| <= y*`` of the roots with Re >= r
    (retarded), from the loop gain: a root needs ``||G(s)|| >= 1``, ``G(s)
    = diag(e^{-s tau}) C2 (s - A)^-1 B2`` (analytic off eig(A), -> 0).
    x*: bisection for a line Re = x > alpha(A) without Hamiltonian
    crossings (maximum modulus: no root right of it).  y*: above the
    crossings on Re = r and Re = x* and eig(A) in the strip; the sides Im =
    +-y* are checked on 257 samples (the heuristic part).  Returns (x*, y*,
    radius) like `_box`, or None."""
    box = box or _box(lft, r)
    if not all(np.isfinite(box)) or lft.m == 0:
        return None
    A, B2, C2, tau = lft.A, lft.B2, lft.C2, lft.tau
    n = lft.n
    eA = np.linalg.eigvals(A)
    alpha = float(eA.real.max())

    def cross(x):
        with np.errstate(over="ignore"):
            D = np.exp(-x * tau)
        if not np.all(np.isfinite(D)):
            return None
        return _crossings(A - x * np.eye(n), B2, D[:, None] * C2)

    lo = max(r, alpha + 1e-9 * max(1.0, abs(alpha)))
    hi = box[0]
    if hi <= lo:
        xmax = max(hi, r)
    else:
        c = cross(lo)
        if c is None:
            return None
        if c.size == 0:
            xmax = lo
        else:
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                c = cross(mid)
                if c is None:
                    return None
                if c.size:
                    lo = mid
                else:
                    hi = mid
                if hi - lo <= 1e-9 * max(1.0, abs(hi)):
                    break
            xmax = hi
    xmax = min(xmax, box[0]) if xmax > r else xmax
    c, c2 = cross(r), cross(max(xmax, r))
    if c is None or c2 is None:
        return None
    c = np.concatenate([c, c2])
    strip = eA[(eA.real >= r - 1e-9) & (eA.real <= xmax + 1e-9)]
    y = max([0.0] + list(c) + list(np.abs(strip.imag)))
    y = y * (1 + 1e-6) + 1e-6 / tau.max()
    xs = np.linspace(r, max(xmax, r), 257)
    with np.errstate(over="ignore"):
        Ds = np.exp(-np.outer(xs, tau))
    if not np.all(np.isfinite(Ds)):
        return None
    eye = np.eye(n)
    for _ in range(40):
        if y >= box[1]:
            return box
        S = (xs + 1j * y)[:, None, None] * eye - A          # (257, n, n)
        try:
            Hs = np.linalg.solve(S, np.broadcast_to(B2, (xs.size,) +
                                                    B2.shape))
        except np.linalg.LinAlgError:
            y *= 1.25
            continue
        G = (Ds[:, :, None] * C2) @ Hs
        if np.all(np.isfinite(G)) and \
                np.linalg.svd(G, compute_uv=False)[:, 0].max() < 0.999:
            break
        y *= 1.25
    else:
        return box
    y = min(y, box[1])
    radius = math.hypot(max(abs(r), abs(xmax)), y)
    return xmax, y, min(radius, box[2])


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
