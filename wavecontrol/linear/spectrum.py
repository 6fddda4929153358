"""Characteristic roots and stability of linear delayed systems.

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

Here: `CharacteristicRoots`, the characteristic matrix with its Newton
refinement, the solvers, and `characteristic_roots`, `spectral_abscissa`,
`is_stable`; the discretisation internals are in `discretization`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .lft import _LFT, _lft_data, _check_kwargs
from .discretization import (_ig_eigenvalues, _lifted_discrete,
                             _strong_abscissa)

__all__ = ["characteristic_roots", "spectral_abscissa", "is_stable",
           "CharacteristicRoots"]

_DENSE_MAX = 1000      # largest discretised generator solved densely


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
# characteristic matrix and Newton refinement
# ---------------------------------------------------------------------------

class _CharFun:
    """Characteristic matrix of the autonomous LFT (continuous or discrete)
    with derivative and backward-error scaling."""

    def __init__(self, lft: _LFT):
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

