"""The stepper of the shared stepping loop: the state of one integration
(t, x, the first stage, the channel entries, the method and its caches)
and its `step`.

`Stepper.step` makes one accepted step: it asks the `StepController` for
a length, the `BreakpointSchedule` where to land, the method
(`Method.attempt`) for the step, the kink sub-steps for the blocks with a
kink inside it (`kinks.KinkSplitter`), and the delay lines
(`delayed.StepReads`) for the step's channel piece; it measures the
error, and retries shorter until the step is accepted (or cannot be
made).  `Stepper.advance` moves the state on to the accepted step's end.
The loop (`integrator.integrate`) hands each accepted step to the
`OutputSampler` in between.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .dopri import DormandPrince54
from .sampler import AcceptedStep

__all__ = ["LoopProblem", "Stepper", "KinkSteps"]

_EPS = np.finfo(float).eps


@dataclass
class LoopProblem:
    """What does not change during one integration."""
    # (t, x, u, w, want_out=True) -> (xdot, yz); (t, x, u, w) -> yz
    rhs_out: Callable[..., Any]
    out: Callable[..., Any]
    u_of_t: Callable[[float], np.ndarray]
    nx: int
    ny: int
    tau: np.ndarray             # channel delays
    t0: float
    t_end: float
    atol: float
    rtol: float
    norm: Callable[[np.ndarray], float]
    fixed: bool                 # fixed steps (no error control)
    need_out: bool              # the outputs at step ends are needed
    # times where the core switches (steps landing there end on its left
    # limit)
    core_switches: frozenset = frozenset()
    nd: int = field(init=False)     # number of channels (tau.size)

    def __post_init__(self):
        self.nd = self.tau.size


class KinkSteps:
    """The kink sub-steps of one integration: the splitter, the core's
    rhs it re-integrates, the reads of its sub-steps and, with a
    `delayed_input_map`, the core's rhs of the sums M @ w
    (`kinks.ReducedValues`, for stages read as those sums)."""

    def __init__(self, splitter, core_rhs, read_sub, reduced=None):
        self.splitter = splitter
        self.core_rhs = core_rhs
        self.read_sub = read_sub
        self.reduced = reduced

    def split(self, t, t_new, x, K, W, atol, rtol, reduced=False):
        """The blocks with a kink inside (t, t_new) re-integrated from the
        stages K (None: no stages, no split); `reduced`: W holds the sums
        M @ w."""
        if K is None:
            return None
        tab = DormandPrince54
        return self.splitter.split(t, t_new, x, K, W, self.core_rhs,
                                   self.read_sub, A=tab.A, B=tab.B, C=tab.C,
                                   E=tab.E, P=tab.P, atol=atol, rtol=rtol,
                                   with_values=self.reduced if reduced
                                   else None)


class Stepper:
    """The state of one integration and its steps.

    Parameters
    ----------
    problem : LoopProblem
    method : Method
        The integration method (replaced when ``'auto'`` switches).
    reads : delayed.StepReads
        The delay lines' reads and pieces.
    controller : control.StepController
    schedule : breakpoints.BreakpointSchedule
    x0, k1 : ndarray
        States and their derivative at t0.
    z_t : ndarray
        Channel entries at t0.
    kinks : KinkSteps, optional
        The kink sub-steps.
    jumps : jumps.JumpFinder, optional
        Finds the jumps of a callable input inside rejected steps (landed
        on from then on).

    Attributes
    ----------
    t, x, k1, z_t
        The current time, states, first stage and channel entries.
    at_breakpoint : bool
        The last step ended on a breakpoint: the next one starts from the
        right-hand values (`right_limits`).
    nfev : int
        Core evaluations so far (the method's Jacobian's apart).
    failure : str
        Why the last `step` returned None.
    """

    def __init__(self, problem: LoopProblem, method, reads, controller,
                 schedule, x0, k1, z_t, kinks: KinkSteps | None = None,
                 jumps=None):
        self.problem = problem
        self.method = method
        self.reads = reads
        self.controller = controller
        self.schedule = schedule
        self.kinks = kinks
        self.jumps = jumps
        self.t = problem.t0
        self.x, self.k1, self.z_t = x0, k1, z_t
        self.at_breakpoint = False
        self.nfev = 0
        self.failure = ""

    # -- at a breakpoint ------------------------------------------------
    def right_limits(self) -> np.ndarray:
        """Right-hand values at a breakpoint: the first stage evaluated
        again, and the jumps of the entries found there sent down their
        lines; returns the core's outputs there.  Where the inputs jump
        they are taken an ulp after t (their right limit, whichever side
        of t the input's own definition puts the jump on)."""
        p, t, x = self.problem, self.t, self.x
        k1, yz = p.rhs_out(t, x, p.u_of_t(self.schedule.right_of(t)),
                           self.reads.lookup(t, 0.0, self.controller.h))
        self.nfev += 1
        self.k1 = k1
        self.schedule.push_jumps(t, self.z_t, yz[p.ny:])
        self.z_t = yz[p.ny:]
        self.at_breakpoint = False
        return yz

    # -- one step -------------------------------------------------------
    def _reject(self) -> None:
        self.reads.abandon()
        self.method.rejected()

    def _retry(self, shrink: float) -> bool:
        """Reject the attempt; True when a shorter one is to be tried."""
        self._reject()
        return self.controller.retry(shrink, self.t)

    def _attempt(self, h, t_new, lands, inside):
        """The method's attempt, with the kink sub-steps merged in:
        (attempt, split, x_new, yz_new, k_end); `inside`: the step may
        read its own continuous extension."""
        p, t, x = self.problem, self.t, self.x
        self.reads.begin(t, h, self.z_t, allow_inside=inside, t_new=t_new)
        att = self.method.attempt(t, x, self.k1, h, t_new, self.reads,
                                  left=lands and (
                                      t_new in p.core_switches
                                      or self.schedule.left_at(t_new)))
        self.nfev += att.nfev
        if att.failed is not None:
            return att, None, None, None, None
        x_new, K, yz_new, k_end = att.x_new, att.K, att.yz_end, att.k_end
        split = None
        if self.kinks is not None and np.isfinite(x_new).all():
            # blocks with a kink inside the step: sub-steps at the kinks
            split = self.kinks.split(t, t_new, x, K, att.W, p.atol, p.rtol,
                                     att.reduced)
            if split is not None:
                # a split is made only from the stages (K, W)
                assert K is not None and att.W is not None
                x_new[split.states] = split.x_end
                K[6, split.states] = split.k_end
                k_end = K[6].copy()
                # (the stages are dopri5's: its stage arithmetic)
                att.Qh = self.method.arith.dense(h, DormandPrince54.P, K)
                if p.need_out:
                    yz_new = p.out(t_new, x_new, p.u_of_t(t_new), att.W[4])
                    self.nfev += 1
                self.nfev += split.nfev
        return att, split, x_new, yz_new, k_end

    def _error(self, att, split, x_new, yz_new):
        """(scaled error, channel piece coefficients) of an attempt."""
        p = self.problem
        if att.err is not None and p.nx:
            ev = att.err
            if split is not None:
                ev[split.states] = split.err
            err = p.norm(ev) + att.iteration
        else:
            err = 0.0
        zcoef = None
        if p.nd and math.isfinite(err):
            if att.piece is not None and split is None:
                zcoef, zerr = att.piece
            else:
                zcoef, zerr = self.reads.piece(self.x, att.Qh, x_new, yz_new)
                self.nfev += self.reads.piece_nfev
            if not p.fixed:
                err = max(err, zerr)
        return err, zcoef

    def step(self) -> AcceptedStep | None:
        """One accepted step from (t, x), its piece stored in the delay
        lines; None (with `failure` set) when it cannot be made."""
        t, ctl, land = self.t, self.controller, self.schedule.land
        fixed = self.problem.fixed
        inside = ctl.reads_inside(t)
        floor = 10 * _EPS * max(1.0, abs(t))
        while True:
            # the length asked for, shortened to land on a breakpoint
            h_try = ctl.proposal(t)
            lands, h, t_new = land(t, h_try, fixed)
            ctl.attempt(h, h_try)
            if h <= floor:
                self.failure = (f"step size underflow at t = {t:.6g}: the "
                                "solution is likely singular or too stiff "
                                "for this method" + (
                                    "" if self.jumps is None else
                                    " (if the inputs jump there, give the "
                                    "times as input_breakpoints=)"))
                return None
            att, split, x_new, yz_new, k_end = self._attempt(h, t_new, lands,
                                                             inside)
            if att.failed is not None:
                if self.reads.inside:
                    ctl.iteration_failed()
                if self._retry(0.5):
                    continue
                self.failure = f"{att.failed} at t = {t:.6g} (step {h:.3g})"
                return None
            err, zcoef = self._error(att, split, x_new, yz_new)
            if not math.isfinite(err) or not np.isfinite(x_new).all():
                if self._retry(0.2):
                    continue
                self.failure = _not_finite_message(t, t_new, self.x, h,
                                                   att.K, DormandPrince54)
                return None
            if err > 1.0:
                self._reject()
                ctl.reject(self.method.factor(err, att, False))
                if self.jumps is not None:
                    # a jump of the inputs inside the step: landed on
                    tb = self.jumps.rejected(t, t_new, err)
                    if tb is not None and tb - t > floor:
                        self.schedule.push_input_jump(tb)
                    elif tb is not None:
                        # reached up to rounding: restart from its right
                        self.schedule.jump_reached(t, tb)
                        self.right_limits()
                continue
            self.reads.accept(t, t_new, zcoef,
                              None if split is None else split.sub)
            return AcceptedStep(t, t_new, h, self.x, x_new, att.Qh,
                                yz_new, k_end, err, lands, att, split)

    def advance(self, step: AcceptedStep) -> bool:
        """Move on to the accepted step's end (after its outputs were
        sampled); True when the method finds the problem stiff."""
        p = self.problem
        self.reads.advance(step.t_new)
        self.at_breakpoint = bool(step.t_new < p.t_end and (
            p.nd and (step.lands or self.schedule.due(step.t_new))
            or step.lands and self.schedule.left_at(step.t_new)))
        stiff = self.method.accepted(step.t, step.x, step.h, step.attempt)
        self.t, self.x, self.k1 = step.t_new, step.x_new, step.k_end
        if p.need_out:
            assert step.yz_new is not None
            self.z_t = step.yz_new[p.ny:]
        return stiff


def _not_finite_message(t, t_new, x, h, K, tab):
    """Why a step could not be made finite: the update function returned
    a non-finite derivative at finite states (named, with the time), or the
    solution itself blew up."""
    if K is not None:
        A, C = tab.A, tab.C
        for i in range(K.shape[0] - 1):
            xi = x + h * (A[i, :i] @ K[:i])
            if np.all(np.isfinite(xi)) and not np.all(np.isfinite(K[i])):
                return (f"the core's update function returned a non-finite "
                        f"derivative at t = {t + C[i] * h:.6g} with finite "
                        "states and inputs (a NaN or an overflow in it)")
    return f"solution is not finite at t = {t_new:.6g}: it blew up"
