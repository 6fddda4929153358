"""Dormand-Prince 5(4) with Shampine's quartic continuous extension, as a
`Method` of the shared stepping loop, with Hairer's stiffness test."""

from __future__ import annotations

import numpy as np

from .method import ITERATION_MAX, ITERATION_TOL, Method, StepAttempt
from .stage_kernels import arithmetic

__all__ = ["DormandPrince54"]


class DormandPrince54(Method):
    """Butcher tableau, error weights and dense output of DOPRI5 (FSAL).

    With delays shorter than the step, the delayed values inside the step
    are iterated: stages from the current reads, the step's piece from
    their continuous extension, reads again, until the reads change by at
    most `ITERATION_TOL` of the tolerance (a step whose reads stop
    contracting is failed, and the loop shortens it).
    """

    name = "dopri5"
    order = 5
    error_estimator_order = 4
    error_exponent = 1 / 5
    n_stages = 6
    C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1])
    A = np.array([
        [0, 0, 0, 0, 0],
        [1 / 5, 0, 0, 0, 0],
        [3 / 40, 9 / 40, 0, 0, 0],
        [44 / 45, -56 / 15, 32 / 9, 0, 0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
    B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
    E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200,
                  -22 / 525, 1 / 40])
    # x(t + theta h) = x + h K^T (P [theta, theta^2, theta^3, theta^4])
    P = np.array([
        [1, -8048581381 / 2820520608, 8663915743 / 2820520608,
         -12715105075 / 11282082432],
        [0, 0, 0, 0],
        [0, 131558114200 / 32700410799, -68118460800 / 10900136933,
         87487479700 / 32700410799],
        [0, -1754552775 / 470086768, 14199869525 / 1410260304,
         -10690763975 / 1880347072],
        [0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632],
        [0, -282668133 / 205662961, 2019193451 / 616988883,
         -1453857185 / 822651844],
        [0, 40617522 / 29380423, -110615467 / 29380423,
         69997945 / 29380423]])
    #: stages 2..7 read the delay lines (stage 7, c = 1, is the step end)
    nodes = C[1:]
    #: Hairer's stiffness test: h |lambda| above this for 15 accepted
    #: steps (reset by 6 steps below it)
    STIFF_HLAMBDA = 3.25
    STIFF_EVERY = 8

    def __init__(self, problem):
        super().__init__(problem)
        self.K = K = np.empty((7, problem.nx))
        # per stage 2..6: its node (a float), its row of A and the earlier
        # stages (views of K, made once: the step's own products are
        # unchanged)
        self._stages = [(i, float(self.C[i]), self.A[i, :i], K[:i])
                        for i in range(1, 6)]
        self._K6 = K[:6]
        # (1-d: the compiled error estimate takes one value or one a state)
        self._atol = np.array(problem.atol, dtype=float).reshape(-1)
        self._rtol = np.array(problem.rtol, dtype=float).reshape(-1)
        #: the stage products, compiled or numpy (`stage_kernels`)
        self.arith = arithmetic(problem.nx)
        self._stiff = 0
        self._nonstiff = 0
        self._count = 0

    def attempt(self, t, x, k1, h, t_new, reads, left=False
                ) -> StepAttempt:
        p = self.problem
        rhs_out, u_of_t, need_out = p.rhs_out, p.u_of_t, p.need_out
        # a step landing on a switch of the core: its end stages take the
        # left limit (the core evaluated an ulp before the switch)
        te = np.nextafter(t_new, -np.inf) if left else t_new
        K, stages, B, K6, P = (self.K, self._stages, self.B, self._K6,
                               self.P)
        combine, dense = self.arith.combine, self.arith.dense
        # (the sums of a delayed_input_map read straight from the lines,
        # unless the step reads inside itself)
        red = None if reads.inside else p.reduced
        if red is not None:
            rhs_out = red
        W = reads.stages(self.nodes, reduced=red is not None)
        nfev = 0
        change = 0.0
        piece = None
        previous = np.inf
        for rounds in range(ITERATION_MAX):
            K[0] = k1
            for i, c, a, Ki in stages:
                ti = te if left and c == 1.0 else t + c * h
                K[i] = rhs_out(ti, combine(x, h, a, Ki), u_of_t(ti),
                               W[i - 1], False)[0]
            x_new = combine(x, h, B, K6)
            k7, yz_new = rhs_out(te, x_new, u_of_t(te), W[4], need_out)
            K[6] = k7
            nfev += 6
            Qh = dense(h, P, K)
            if not reads.inside:
                break
            if not np.isfinite(Qh).all():
                return self._failed(x_new, nfev, "the step blew up while "
                                    "iterating its own delayed values")
            # (the piece's check only for the round that converges)
            piece = reads.piece(x, Qh, x_new, yz_new, check=False)
            nfev += reads.piece_nfev
            W_new, change = reads.settle(W)
            if change <= ITERATION_TOL:
                if piece[1] is None:
                    piece = (piece[0], reads.check_error())
                    nfev += 1
                break
            if change >= previous and rounds >= 2:
                return self._failed(x_new, nfev, "the delayed values inside "
                                    "the step do not converge")
            previous = change
            W = W_new
        else:
            return self._failed(x_new, nfev, "the delayed values inside the "
                                "step did not converge")
        ev = None
        if not p.fixed:
            ev = self.arith.error(h, self.E, K, x, x_new, self._atol,
                                  self._rtol)
        return StepAttempt(x_new, k7, yz_new, Qh, ev, nfev,
                           iteration=change, piece=piece, K=K, W=W,
                           reduced=red is not None)

    @staticmethod
    def _failed(x_new, nfev, why):
        return StepAttempt(x_new, None, None, None, None, nfev, failed=why)

    def accepted(self, t, x, h, attempt) -> bool:
        """Hairer's test: h |lambda| ~ h |k7 - k6| / |x_new - x6| (stages 6
        and 7 are both at the step end, with the same delayed values);
        made every `STIFF_EVERY` accepted steps, and at every step while
        it is positive."""
        self._count += 1
        if self._stiff == 0 and self._count % self.STIFF_EVERY:
            return False
        K = attempt.K
        arith = self.arith
        den = arith.distance2(attempt.x_new, arith.combine(x, h, self.A[5], K))
        if den <= 0.0:
            return False
        num = arith.distance2(K[6], K[5])
        if h * np.sqrt(num / den) > self.STIFF_HLAMBDA:
            self._nonstiff = 0
            self._stiff += 1
            return self._stiff >= 15
        self._nonstiff += 1
        if self._nonstiff >= 6:
            self._stiff = 0
        return False
