"""Radau IIA of order 5 (three-stage collocation, stiffly accurate, L-stable)
as a `Method` of the shared stepping loop.

The stage equations are solved by a simplified Newton iteration with the
core's Jacobian, reused across steps: the 3 nx system is split by the
eigenvectors of the method's matrix into one real and one complex system
of size nx (Hairer and Wanner's transformation), whose LU factors are kept
while the step length stays.  The Jacobian is recomputed when Newton
converges slowly or fails with an old one; the step is shortened when it
fails with a fresh one.  The error estimate is Hairer's embedded formula
(filtered by the real factor, and once more after a rejection), the
continuous extension the collocation polynomial (cubic, exact at the
stages), which is also the step's piece of the delay lines.

Delayed values inside the step (delays shorter than the step) are read
from the current collocation polynomial after every Newton iteration, so
the iteration converges on them too.

The coefficients are derived here from the collocation nodes (c = (4 -
sqrt 6)/10, (4 + sqrt 6)/10, 1), not tabulated.
"""

from __future__ import annotations

import numpy as np

from .jacobian import Factorised
from .method import ITERATION_MAX, ITERATION_TOL, Method, StepAttempt

__all__ = ["RadauIIA5"]


def _coefficients():
    s6 = np.sqrt(6.0)
    c = np.array([(4 - s6) / 10, (4 + s6) / 10, 1.0])
    # a_ij = integral over [0, c_i] of the Lagrange polynomial l_j
    V = np.vander(c, 3, increasing=True)             # V[i, k] = c_i^k
    L = np.linalg.inv(V)                             # l_j = sum_k L[k, j] s^k
    powers = np.array([[ci ** (k + 1) / (k + 1) for k in range(3)]
                       for ci in c])
    A = powers @ L
    lam, vec = np.linalg.eig(np.linalg.inv(A))
    r = int(np.argmin(np.abs(lam.imag)))
    k = int(np.argmax(lam.imag))                      # one of the pair
    v_r = vec[:, r].real / vec[2, r].real
    v_c = vec[:, k] / vec[2, k]
    T = np.column_stack([v_r, v_c.real, v_c.imag])
    TI = np.linalg.inv(T)
    mu_real = float(lam[r].real)
    mu_complex = complex(np.conj(lam[k]))
    # error estimate (Hairer): (mu_real/h - J)^-1 (f0 + sum e_i Z_i / h)
    E = np.array([-13 - 7 * s6, -13 + 7 * s6, -1.0]) / 3
    # x(t + th h) - x = sum_k Q_k th^k, k = 1..3, through the stages
    Vc = np.column_stack([c, c ** 2, c ** 3])
    P = np.linalg.inv(Vc).T                          # Q = Z^T P
    return c, A, T, TI, mu_real, mu_complex, E, P


class RadauIIA5(Method):
    """Three-stage Radau IIA (order 5) with a reused Jacobian."""

    name = "radau5"
    order = 5
    error_exponent = 1 / 4
    implicit = True
    (C, A, T, TI, MU_REAL, MU_COMPLEX, E, P) = _coefficients()
    nodes = C
    NEWTON_MAXITER = 6

    def __init__(self, problem):
        super().__init__(problem)
        self._left = False
        self.J = None
        self.J_current = False
        self.lu_h = None
        self.prev = None            # (h, x, Q) of the last accepted step
        self.was_rejected = False
        self.tol = max(10 * np.finfo(float).eps / problem.rtol,
                       min(0.03, problem.rtol ** 0.5))
        self.TI_REAL = self.TI[0]
        self.TI_COMPLEX = self.TI[1] + 1j * self.TI[2]
        self.niter = 0
        self.rate = None

    def _jacobian(self, t, x):
        p = self.problem
        w = self._reads.lookup_at(t)
        self.J = p.jacobian(t, x, p.u_of_t(t), w)
        self.J_current = True
        self.lu_h = None

    def _factor(self, h):
        self.lu_real = Factorised(self.J, self.MU_REAL / h)
        self.lu_complex = Factorised(self.J, self.MU_COMPLEX / h)
        self.lu_h = h

    def _guess(self, t, x, h):
        if self.prev is None:
            return np.zeros((3, x.size))
        hp, xp, Q = self.prev
        th = 1.0 + self.C * h / hp
        pw = np.stack([th, th ** 2, th ** 3])
        return (xp[:, None] + Q @ pw).T - x

    def attempt(self, t, x, k1, h, t_new, reads, left=False
                ) -> StepAttempt:
        p = self.problem
        # a step landing on a switch of the core: its end node takes the
        # left limit
        self._left = left
        if left:
            t_new = np.nextafter(t_new, -np.inf)
        self._reads = reads
        jac = p.jacobian
        if jac is None:
            raise ValueError("the implicit method needs the problem's "
                             "Jacobian")
        nfev0 = jac.nfev
        if self.J is None:
            self._jacobian(t, x)
        nfev = 0
        while True:
            if self.lu_h != h:
                self._factor(h)
            ok, Z, W, change, n = self._newton(t, x, h, t_new, reads)
            nfev += n
            if ok:
                break
            if not self.J_current:
                self._jacobian(t, x)
                reads.restart()
                continue
            return StepAttempt(x + Z[2], None, None, None, None,
                               nfev + jac.nfev - nfev0,
                               failed=self._why)
        x_new = x + Z[2]
        k_end, yz_new = p.rhs_out(t_new, x_new, p.u_of_t(t_new), W[2],
                                  p.need_out)
        nfev += 1
        Q = Z.T @ self.P
        Qh = np.zeros((x.size, 4))
        Qh[:, :3] = Q
        ev = None
        if not p.fixed:
            scale = p.atol + p.rtol * np.maximum(np.abs(x), np.abs(x_new))
            ZE = Z.T @ self.E / h
            err = self.lu_real.solve(k1 + ZE)
            ev = err / scale
            if self.was_rejected and p.norm(ev) > 1:
                w0 = reads.lookup_at(t)
                f1, _ = p.rhs_out(t, x + err, p.u_of_t(t), w0, False)
                nfev += 1
                ev = self.lu_real.solve(f1 + ZE) / scale
        self._Q = Q
        return StepAttempt(x_new, k_end, yz_new, Qh, ev,
                           nfev + jac.nfev - nfev0,
                           iteration=change, piece=self._piece, W=W)

    def _newton(self, t, x, h, t_new, reads):
        p = self.problem
        rhs_out, u_of_t = p.rhs_out, p.u_of_t
        nx = x.size
        M_real, M_complex = self.MU_REAL / h, self.MU_COMPLEX / h
        Z = self._guess(t, x, h)
        Wt = self.TI @ Z
        W = reads.stages(self.nodes)
        F = np.empty((3, nx))
        ch = t + h * self.C
        if self._left:
            ch[2] = t_new
        u = [u_of_t(ti) for ti in ch]
        scale = p.atol + p.rtol * np.abs(x)
        old = None
        rate = None
        change = 0.0
        self._piece = None
        nfev = 0
        # reading the step's own delayed values makes the iteration a
        # simplified Newton on stages and reads together: it may take more
        # rounds while the reads settle
        maxit = ITERATION_MAX if reads.inside else self.NEWTON_MAXITER
        for k in range(maxit):
            for i in range(3):
                F[i], _ = rhs_out(ch[i], x + Z[i], u[i], W[i], False)
            nfev += 3
            if not np.all(np.isfinite(F)):
                self._why = "the Newton iteration met a non-finite derivative"
                break
            f_real = F.T @ self.TI_REAL - M_real * Wt[0]
            f_complex = F.T @ self.TI_COMPLEX - M_complex * (Wt[1]
                                                             + 1j * Wt[2])
            d_real = self.lu_real.solve(f_real)
            d_complex = self.lu_complex.solve(f_complex)
            dW = np.stack([d_real, d_complex.real, d_complex.imag])
            dnorm = p.norm(dW / scale)
            if old is not None:
                rate = dnorm / old
            if rate is not None and (rate >= 1 or rate ** (
                    maxit - k) / (1 - rate) * dnorm > self.tol):
                self._why = "the Newton iteration does not converge"
                break
            Wt += dW
            Z = self.T @ Wt
            done = dnorm == 0 or (rate is not None
                                  and rate / (1 - rate) * dnorm < self.tol)
            if reads.inside:
                # the step's own delayed values from the new polynomial
                Qh = np.zeros((nx, 4))
                Qh[:, :3] = Z.T @ self.P
                x_end = x + Z[2]
                yz = None
                if p.need_out:
                    _, yz = rhs_out(t_new, x_end, u[2], W[2], True)
                    nfev += 1
                self._piece = reads.piece(x, Qh, x_end, yz)
                nfev += reads.piece_nfev
                W, change = reads.settle(W)
                if change > ITERATION_TOL:
                    # the reads moved: the next increment measures them,
                    # not Newton's rate
                    old = None
                    continue
            if done:
                self.niter, self.rate = k + 1, rate
                return True, Z, W, change, nfev
            old = dnorm
        else:
            self._why = f"the Newton iteration did not converge in {maxit} " \
                "iterations"
        return False, Z, W, change, nfev

    def factor(self, err, attempt, accepted):
        safety = 0.9 * (2 * self.NEWTON_MAXITER + 1) / (
            2 * self.NEWTON_MAXITER + self.niter)
        if err == 0:
            f = 10.0
        else:
            f = safety * err ** -self.error_exponent
        if accepted and 1.0 <= f < 1.2 and not self._recompute:
            return 1.0                   # keep h: the factors stay valid
        return f

    def accepted(self, t, x, h, attempt):
        self.was_rejected = False
        self.prev = (h, x, self._Q)
        # a slowly converging Newton asks for a fresh Jacobian next step
        self._recompute = (not self.problem.jacobian.exact
                           and self.niter > 2 and self.rate is not None
                           and self.rate > 1e-3)
        if self._recompute:
            self.J = None
        self.J_current = False
        return False

    def rejected(self):
        self.was_rejected = True

    _recompute = False
