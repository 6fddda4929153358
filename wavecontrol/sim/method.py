"""What an integration method is to the shared stepping loop.

A method is a small class: its coefficients, order and error estimator as
class attributes, and one `attempt` that makes a step of a given length
from (t, x) and returns a `StepAttempt`: the end state, the dense output
over the step as coefficients of theta .. theta^4 (which becomes the
step's piece of the state history, and through the core's outputs the
delay lines'), and the scaled error estimate.  Everything else (step-size
bookkeeping, breakpoints, the delay lines, outputs) is the loop's
(`integrator`), so adding a method is adding a file.

The delayed values a step needs come from its `StepReads` (`delayed`);
when the step is longer than a delay, some of them fall inside the step
itself and come from the step's own continuous extension: the method then
iterates (fixed point for explicit methods, inside the Newton iteration for
implicit ones) and reports the iteration's last change, which the error
control adds to its estimate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np

if TYPE_CHECKING:
    from .jacobian import CoreJacobian

__all__ = ["Method", "StepAttempt", "StepProblem", "StiffnessWarning",
           "LongRunWarning", "METHOD_NAMES"]

#: the iteration on a step's own delayed values has converged when a new
#: read changes them by at most this fraction of the tolerance
ITERATION_TOL = 0.05
#: and it may take at most this many rounds
ITERATION_MAX = 12

METHOD_NAMES = ("auto", "dopri5", "radau5")


class StiffnessWarning(UserWarning):
    """The explicit method's stiffness test fired: the step size is held
    by stability, not accuracy (use ``method='radau5'`` or ``'auto'``)."""


class LongRunWarning(UserWarning):
    """A run will take very many steps for a reason the user can change
    (a step limit, a tiny delay in a neutral loop)."""


@dataclass
class StepProblem:
    """What every method needs of the problem."""
    # (t, x, u, w, want_out) -> (xdot, yz)
    rhs_out: Callable[..., tuple[np.ndarray, np.ndarray | None]]
    u_of_t: Callable[[float], np.ndarray]   # t -> u
    nx: int
    need_out: bool              # the outputs at the step end are needed
    rtol: float
    atol: float
    norm: Callable[[np.ndarray], float]     # scaled vector -> float
    fixed: bool                 # fixed-step mode (no error control)
    jacobian: CoreJacobian | None = None    # (implicit methods)
    # (t, x, u, v, want_out) -> (xdot, None) from the sums v = M @ w of a
    # `delayed_input_map`, read by `StepReads.stages(c, reduced=True)`
    # (explicit steps that do not read inside themselves), or None
    reduced: Callable[..., tuple[np.ndarray, None]] | None = None


@dataclass(slots=True)
class StepAttempt:
    """One attempted step."""
    x_new: np.ndarray
    k_end: np.ndarray | None    # f(t_new, x_new, w(t_new)) (next k1)
    yz_end: np.ndarray | None   # outputs at t_new (when needed)
    Qh: np.ndarray | None       # (nx, 4): x(t + th h) = x + Qh @ th^[1..4]
    err: np.ndarray | None      # scaled error estimate per state
    nfev: int
    iteration: float = 0.0      # last change of the step's own reads
    piece: tuple | None = None  # (zcoef, zerr) built by the iteration
    K: np.ndarray | None = None         # stages (explicit methods)
    W: np.ndarray | None = None         # the stage reads used
    reduced: bool = False       # W holds the sums M @ w (`StepProblem`)
    failed: str | None = None   # why the step could not be made


class Method:
    """Base class: a method's data and its step.

    Subclasses set `name`, `order`, `implicit`, `nodes` (the stage
    abscissae at which delayed values are read, the last one 1) and
    implement `attempt`; `factor` is the step-size controller.
    """
    name = "method"
    order = 0
    error_exponent = 0.2
    implicit = False
    nodes = np.array([1.0])

    def __init__(self, problem: StepProblem):
        self.problem = problem

    def attempt(self, t, x, k1, h, t_new, reads, left=False
                ) -> StepAttempt:
        """One step from (t, x) with first stage k1 to t_new (= t + h, or
        a breakpoint); `left`: the step lands on a switch of the core, and
        its end stages take the core's left limit there."""
        raise NotImplementedError

    def factor(self, err: float, attempt: StepAttempt,
               accepted: bool) -> float:
        """Factor of the next step length after an error `err` (scaled,
        1 = the tolerance)."""
        if err == 0:
            return 10.0
        return 0.9 * err ** -self.error_exponent

    def accepted(self, t, x, h, attempt) -> bool:
        """Bookkeeping after an accepted step; True when the method finds
        the problem stiff (explicit methods)."""
        return False

    def rejected(self) -> None:
        """Bookkeeping after a rejected step."""
