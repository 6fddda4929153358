"""Independent reference solutions of delay equations for the method tests.

Nothing here calls wavecontrol: the references are closed forms (method of
steps), matrix exponentials of the method-of-steps ODE system, or scipy's
Radau on that system.

Method of steps for x'(t) = f(t, x(t), x(t - tau)), x = phi (constant) for
t <= 0: on segment n, s in [0, tau], the copies c_j(s) = x(j tau + s),
j = 0..n, satisfy the ODE system

    c_j'(s) = f(j tau + s, c_j(s), c_{j-1}(s)),     c_{-1} = phi,

with the known initial values c_j(0) = x(j tau) (the end values of the
segments before).  Each segment is one initial value problem; segment n
re-integrates copies 0..n together, so no interpolation of a computed
solution enters the reference.
"""

from __future__ import annotations

import math
from decimal import Decimal, getcontext

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm

__all__ = ["exact_minus_delayed", "exact_minus_delayed_decimal",
           "linear_dde_expm", "method_of_steps_radau",
           "method_of_steps_two_delays",
           "stiff_loop_matrices", "robertson_dde_rhs", "robertson_dde_jac",
           "ROBERTSON_DDE"]


# --------------------------------------------------------------------------
# x'(t) = -x(t - tau), x = 1 for t <= 0: closed form
# --------------------------------------------------------------------------
def _segment(t: float, tau: float) -> int:
    """n with (n - 1) tau <= t < n tau (n >= 1 for t >= 0)."""
    return int(math.floor(t / tau)) + 1


def exact_minus_delayed(t, tau: float) -> np.ndarray:
    """x(t) = sum_{k=0}^{n} (-1)^k (t - (k-1) tau)^k / k!, (n-1) tau <= t < n tau.

    The terms are formed as exp(k log b - lgamma(k + 1)) (no overflow of
    b^k or k!; the relative error of a term, ~ eps (k |log b| + lgamma),
    is large only for terms far below 1e-16) and summed exactly rounded
    with `math.fsum`; the terms of size O(1) are those of small k, so for
    t <= 10 the result is good to ~1e-13 even for tau = 1e-3 (n = 2000
    terms, with some cancellation between them).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    out = np.empty_like(t)
    for i, tt in enumerate(t):
        if tt <= 0:
            out[i] = 1.0
            continue
        n = _segment(tt, tau)
        terms = [1.0]
        for k in range(1, n + 1):
            b = tt - (k - 1) * tau          # >= 0 for k <= n
            if b <= 0.0:
                continue
            p = math.exp(k * math.log(b) - math.lgamma(k + 1))
            terms.append(-p if k % 2 else p)
        out[i] = math.fsum(terms)
    return out


def exact_minus_delayed_decimal(t: float, tau: float, digits: int = 60
                                ) -> float:
    """The same closed form in `digits`-digit decimal arithmetic (a check
    of the float version; tau is taken as the exact decimal of its repr)."""
    getcontext().prec = digits
    T, TAU = Decimal(repr(float(t))), Decimal(repr(float(tau)))
    if T <= 0:
        return 1.0
    n = int((T / TAU).to_integral_value(rounding="ROUND_FLOOR")) + 1
    s, fact = Decimal(0), Decimal(1)
    for k in range(n + 1):
        if k:
            fact *= k
        s += (-1) ** k * (T - (k - 1) * TAU) ** k / fact
    return float(s)


# --------------------------------------------------------------------------
# linear constant-coefficient DDEs: matrix exponential of the copies system
# --------------------------------------------------------------------------
def stiff_loop_matrices(fast: float = 1e4, gain: float = 2.0):
    """x' = -fast (x - y) (a fast actuator following y),
    y' = -y - gain x(t - tau) (a slow loop through the delay):
    state (x, y), xdot = A state + B state(t - tau)."""
    A = np.array([[-fast, fast], [0.0, -1.0]])
    B = np.array([[0.0, 0.0], [-gain, 0.0]])
    return A, B


def _copies_matrix(A, B, n):
    """Z = [phi; c_0; ...; c_n], Z' = M Z (phi constant)."""
    m = A.shape[0]
    M = np.zeros(((n + 2) * m, (n + 2) * m))
    for j in range(n + 1):
        r = (j + 1) * m
        M[r:r + m, r:r + m] = A
        M[r:r + m, r - m:r] = B
    return M


def linear_dde_expm(A, B, tau: float, phi, t) -> np.ndarray:
    """x' = A x + B x(t - tau), x = phi (constant) for t <= 0, at times t
    (array, >= 0): states of shape (nstates, len(t)), by the exact matrix
    exponential of the method-of-steps system, segment by segment."""
    A, B = np.asarray(A, float), np.asarray(B, float)
    m = A.shape[0]
    phi = np.broadcast_to(np.asarray(phi, float), (m,)).copy()
    t = np.atleast_1d(np.asarray(t, dtype=float))
    nseg = _segment(float(t.max()), tau)
    starts = [phi.copy()]                      # x(j tau), j = 0, 1, ...
    out = np.empty((m, t.size))
    for n in range(nseg):
        M = _copies_matrix(A, B, n)
        Z0 = np.concatenate([phi] + starts[:n + 1])
        sel = np.nonzero((t >= n * tau) & (t < (n + 1) * tau))[0] \
            if n < nseg - 1 else np.nonzero(t >= n * tau)[0]
        for i in sel:
            s = t[i] - n * tau
            out[:, i] = (expm(M * s) @ Z0)[-m:]
        starts.append((expm(M * tau) @ Z0)[-m:])
    return out


# --------------------------------------------------------------------------
# nonlinear DDEs: scipy's Radau on the copies system
# --------------------------------------------------------------------------
def method_of_steps_radau(f, jac, tau: float, phi, t, rtol=1e-12,
                          atol=1e-14):
    """x' = f(t, x, xd), xd = x(t - tau), x = phi (constant) for t <= 0, at
    times t (array, >= 0), by scipy's Radau on the method-of-steps system.

    ``jac(t, x, xd) -> (dfdx, dfdxd)``.  `atol` may be a scalar or one
    value per state.  Returns states of shape (nstates, len(t)).
    """
    phi = np.asarray(phi, float)
    m = phi.size
    t = np.atleast_1d(np.asarray(t, dtype=float))
    nseg = _segment(float(t.max()), tau)
    starts = [phi.copy()]
    out = np.full((m, t.size), np.nan)
    atol_m = np.broadcast_to(np.asarray(atol, float), (m,))
    for n in range(nseg):
        nc = n + 1

        def rhs(s, Z, n=n, nc=nc):
            C = Z.reshape(nc, m)
            D = np.empty_like(C)
            for j in range(nc):
                prev = C[j - 1] if j else phi
                D[j] = f(j * tau + s, C[j], prev)
            return D.ravel()

        def jacobian(s, Z, n=n, nc=nc):
            C = Z.reshape(nc, m)
            J = np.zeros((nc * m, nc * m))
            for j in range(nc):
                prev = C[j - 1] if j else phi
                Jx, Jd = jac(j * tau + s, C[j], prev)
                J[j * m:(j + 1) * m, j * m:(j + 1) * m] = Jx
                if j:
                    J[j * m:(j + 1) * m, (j - 1) * m:j * m] = Jd
            return J
        sel = np.nonzero((t >= n * tau) & (t < (n + 1) * tau))[0] \
            if n < nseg - 1 else np.nonzero(t >= n * tau)[0]
        s_eval = np.clip(t[sel] - n * tau, 0.0, tau)
        Z0 = np.concatenate(starts[:nc])
        sol = solve_ivp(rhs, (0.0, tau), Z0, method="Radau", jac=jacobian,
                        rtol=rtol, atol=np.tile(atol_m, nc), dense_output=True)
        if not sol.success:
            raise RuntimeError(f"reference failed on segment {n}: "
                               f"{sol.message}")
        if sel.size:
            out[:, sel] = sol.sol(s_eval)[-m:]
        starts.append(sol.y[-m:, -1].copy())
    return out


def method_of_steps_two_delays(f, tau: float, phi: float, t, rtol=1e-12,
                               atol=1e-14):
    """Scalar x' = f(t, x, x(t - tau), x(t - 2 tau)), x = phi for t <= 0,
    at times t (array, >= 0), by scipy's DOP853 on the method-of-steps
    system: copy j reads copies j - 1 and j - 2 (phi before the start),
    vectorised over the copies (f must take arrays)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    nseg = _segment(float(t.max()), tau)
    starts = [float(phi)]
    out = np.full(t.size, np.nan)
    for n in range(nseg):
        nc = n + 1
        offs = np.arange(nc) * tau

        def rhs(s, C, offs=offs):
            d1 = np.concatenate([[phi], C[:-1]])
            d2 = np.concatenate([[phi, phi], C[:-2]])[:C.size]
            return f(offs + s, C, d1, d2)
        sel = np.nonzero((t >= n * tau) & (t < (n + 1) * tau))[0] \
            if n < nseg - 1 else np.nonzero(t >= n * tau)[0]
        sol = solve_ivp(rhs, (0.0, tau), np.array(starts), method="DOP853",
                        rtol=rtol, atol=atol, dense_output=True)
        if not sol.success:
            raise RuntimeError(f"reference failed on segment {n}: "
                               f"{sol.message}")
        if sel.size:
            out[sel] = sol.sol(np.clip(t[sel] - n * tau, 0.0, tau))[-1]
        starts.append(float(sol.y[-1, -1]))
    return out


# --------------------------------------------------------------------------
# RADAR5's delayed Robertson problem (Guglielmi & Hairer 2001)
# --------------------------------------------------------------------------
#: u1' = -a u1 + b u2(t - tau) u3, u2' = a u1 - b u2(t - tau) u3 - c u2^2,
#: u3' = c u2^2, u = (1, 0, 0) for t <= 0 (RADAR5 driver; N. Guglielmi and
#: E. Hairer, "Implementing Radau IIA methods for stiff delay differential
#: equations", Computing 67 (2001) 1-12; as in SciML DDEProblemLibrary
#: prob_dde_RADAR5_robertson)
ROBERTSON_DDE = dict(a=0.04, b=1e4, c=3e7, tau=0.01, phi=(1.0, 0.0, 0.0))


def robertson_dde_rhs(t, u, ud, a=0.04, b=1e4, c=3e7):
    x = a * u[0] - b * ud[1] * u[2]
    y = c * u[1] ** 2
    return np.array([-x, x - y, y])


def robertson_dde_jac(t, u, ud, a=0.04, b=1e4, c=3e7):
    """(d f / d u, d f / d ud)."""
    Jx = np.array([[-a, 0.0, b * ud[1]],
                   [a, -2 * c * u[1], -b * ud[1]],
                   [0.0, 2 * c * u[1], 0.0]])
    Jd = np.zeros((3, 3))
    Jd[:, 1] = [b * u[2], -b * u[2], 0.0]
    return Jx, Jd
