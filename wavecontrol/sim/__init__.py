"""Time responses: `simulate`, its stepping loop (`integrator`) and methods
(`dopri`, its stage arithmetic compiled in `_stages.c` when built,
`stage_kernels`; `radau`; described to the loop by `method`; the implicit
method's Jacobian in `jacobian`; the reads of a step in `delayed`; exact
discrete-time stepping in `discrete`),
the dense delay-line history and its compiled reads (`history`,
`kernels`, `_reads.c`), the kink sub-steps (`kinks`), the fast core
evaluator (`evaluator`), the simulation's arguments (`problem`) and
consistent line contents for reflecting channels (`rest`), and the time
responses (`responses`, `step_info`), their traces (`traces`) and
automatic horizon (`horizon`)."""

from .simulate import simulate
from .method import LongRunWarning, StiffnessWarning
from .rest import RestHistory, rest_history
from .responses import (default_timepts, forced_response, impulse_response,
                        initial_response, step_response)
from .step_info import step_info

__all__ = ["simulate", "RestHistory", "rest_history", "StiffnessWarning",
           "LongRunWarning"]
__all__ += ["step_response", "impulse_response", "initial_response",
            "forced_response", "step_info", "default_timepts"]
