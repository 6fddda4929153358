"""Step-size control of the shared stepping loop.

`StepController` holds the step length and decides the next one: the
proposal (within ``max_step``, within the smallest delay for neutral
systems and while kink sub-steps remain, a fixed length in fixed-step
mode), the shrink after a failed or rejected attempt, the growth after an
accepted one (by the method's own factor, `Method.factor`).
`StiffnessSwitch` is what ``method='auto'`` does when the explicit method's
stiffness test fires (go on with radau5), and what an explicit method does
then (warn once).  `initial_step` and `warn_many_steps` are the checks
before the run.
"""

from __future__ import annotations

import warnings

import numpy as np

from .method import LongRunWarning, StiffnessWarning

__all__ = ["StepController", "StiffnessSwitch", "initial_step",
           "initial_steps", "warn_many_steps", "warn_pace", "INSIDE_FROM",
           "MANY_STEPS", "PACE_STEPS"]

#: steps longer than the smallest delay (whose reads inside the step are
#: iterated) are taken when the step control asks for more than this many
#: times the delay
INSIDE_FROM = 2.0
#: a run whose step limits alone give more steps than this warns
MANY_STEPS = 200_000
#: the largest growth of the step after an accepted step (1 right after a
#: rejection)
FAC_MAX = 10.0
#: the smallest factor of a step length after an accepted or a rejected
#: step
FAC_MIN = 0.2
#: shrink factors after an attempt that failed (no converged iteration)
#: and after one that was not finite
SHRINK_FAILED = 0.5
SHRINK_NOT_FINITE = 0.2
#: when the iteration on a step's own delayed values fails again at a
#: length h after accepted steps (the step control grew back to where it
#: failed), proposals stay below ITERATION_BACKOFF * h, a bound that grows
#: by ITERATION_RELAX at every accepted step (so that it is tried again)
ITERATION_BACKOFF = 0.75
ITERATION_RELAX = 1.01


def _rms(v):
    if not v.size:
        return 0.0
    big = float(np.max(np.abs(v)))
    if not 0.0 < big < 1e150:
        # scaled first, so that squares cannot overflow
        return big * float(np.sqrt(np.mean((v / big) ** 2))) if \
            0.0 < big < np.inf else big
    return float(np.sqrt(np.mean(v * v)))


def initial_step(x, k1, t0: float, t_end: float, *, rtol: float,
                 atol: float, fixed_step=None, first_step=None) -> float:
    """The first step's length: `fixed_step`, `first_step`, or 1 % of
    |x| / |x'| in the scaled rms norm (1e-6 when either is tiny), kept
    clear of the underflow test and within a tenth of the span
    (`initial_steps` of one row)."""
    if fixed_step is not None:
        return float(fixed_step)
    if first_step is not None:
        return float(first_step)
    return float(initial_steps(np.asarray(x)[None], np.asarray(k1)[None],
                               t0, t_end, rtol=rtol, atol=atol)[0])


def initial_steps(x, k1, t0: float, t_end: float, *, rtol,
                  atol) -> np.ndarray:
    """`initial_step` of each row of x and k1 (N, n): 1 % of |x| / |x'|
    in the scaled rms norm of the row (1e-6 when either is tiny), kept
    clear of the underflow test and within a tenth of the span."""
    scale = atol + rtol * np.abs(x)
    d0, d1 = _rms_rows(x / scale), _rms_rows(k1 / scale)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / d1)
    # a tiny atol on a state starting at 0 with a non-zero slope makes
    # d1 huge: keep the first step clear of the underflow test
    h = np.maximum(h, 100 * np.finfo(float).eps * max(1.0, abs(t0),
                                                      abs(t_end)))
    return np.minimum(h, 0.1 * (t_end - t0))


def _rms_rows(v):
    """`_rms` of each row of v (N, n), the same sums row by row."""
    if not v.shape[1]:
        return np.zeros(v.shape[0])
    big = np.max(np.abs(v), axis=1)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        out = np.sqrt(np.mean(v * v, axis=1))
        odd = ~((0.0 < big) & (big < 1e150))
        if odd.any():
            # scaled first, so that squares cannot overflow
            b = big[odd][:, None]
            out[odd] = np.where((0.0 < big[odd]) & (big[odd] < np.inf),
                                big[odd] * np.sqrt(np.mean(
                                    (v[odd] / b) ** 2, axis=1)), big[odd])
    return out


def warn_many_steps(span: float, caps, max_steps: int,
                    stacklevel: int = 2) -> None:
    """Warn before a run whose step limits alone make very many steps,
    naming the limit (a user setting, or the smallest delay of a loop that
    keeps steps within it); `caps` is a list of (reason, limit)."""
    reason, cap = min(caps, key=lambda rc: rc[1])
    if not np.isfinite(cap) or cap <= 0:
        return
    n = span / cap
    if n <= min(MANY_STEPS, max_steps):
        return
    stop = (f"; it will stop at max_steps = {max_steps}"
            if n > max_steps else "")
    warnings.warn(f"this run takes at least {n:.3g} steps: {reason} limits "
                  f"every step to {cap:.3g}{stop}", LongRunWarning,
                  stacklevel=stacklevel + 1)


#: after this many accepted steps a run projects, from its pace so far,
#: whether it will reach its end within its step budget (`warn_pace`)
PACE_STEPS = 20_000


def warn_pace(t0: float, t: float, t_end: float, nsteps: int,
              max_steps: int, stacklevel: int = 2) -> None:
    """Warn, once a run has taken `nsteps` steps to reach t, when its pace
    so far projects more than `MANY_STEPS` (or `max_steps`) steps to
    t_end: the step limits known before the run (`warn_many_steps`) do
    not cover steps held short by the error control or by the iteration
    on values inside a step, as over a very long horizon."""
    if not t > t0:
        return
    need = nsteps * (t_end - t0) / (t - t0)
    if need <= min(MANY_STEPS, max_steps):
        return
    stop = (f"; it will stop at max_steps = {max_steps} near t = "
            f"{t0 + (t - t0) * max_steps / nsteps:.3g}" if need > max_steps
            else "")
    warnings.warn(f"this run reached t = {t:.3g} of {t_end:.3g} in {nsteps} "
                  f"steps (mean step {(t - t0) / nsteps:.3g}): at this pace "
                  f"it needs about {need:.2g} steps{stop}; give a shorter "
                  "timepts, or a larger max_steps to go on", LongRunWarning,
                  stacklevel=stacklevel + 1)


class StepController:
    """The step length of one integration and its changes.

    Parameters
    ----------
    h : float
        The first step's length (`initial_step`), before the caps.
    t0 : float
        The start (the caps are applied there).
    max_step : float
    fixed_step : float, optional
        Fixed-step mode: every step has this length (up to landing), and
        failed steps are not retried.
    min_tau : float
        The smallest delay (inf without delay lines).
    neutral : bool
        Steps stay within the smallest delay (the entries depend on
        delayed values).
    kinks_until : float
        Steps stay within the smallest delay before this time (the last
        kink that blocks take sub-steps at).

    Attributes
    ----------
    h : float
        The current step length (the one attempted, then the next
        proposal).
    h_free : float
        The last proposal before it was shortened to land on a breakpoint
        (the step after the landing resumes from it).
    nrej : int
        Rejected and retried attempts.
    """

    def __init__(self, h: float, t0: float, *, max_step: float,
                 fixed_step=None, min_tau: float = np.inf,
                 neutral: bool = False, kinks_until: float = -np.inf):
        self.fixed = fixed_step is not None
        self.fixed_step = fixed_step
        self.max_step = max_step
        self.min_tau = min_tau
        self.neutral = neutral
        self.kinks_until = kinks_until
        self.fac_max = FAC_MAX
        self.nrej = 0
        self.h = min(h, max_step, self.cap(t0))
        self.h_free = self.h
        #: proposals stay within this length (`iteration_failed`)
        self.h_iteration = np.inf
        # the length of the last failed iteration, and whether steps were
        # accepted since
        self._failed_at = np.inf
        self._accepted_since = False

    def cap(self, t: float) -> float:
        """Steps stay within the smallest delay for neutral systems and
        while kink sub-steps remain."""
        return self.min_tau if (self.neutral or t < self.kinks_until) \
            else np.inf

    def reads_inside(self, t: float) -> bool:
        """Whether a step from t may read its own continuous extension
        (be longer than the smallest delay)."""
        return self.cap(t) == np.inf

    def proposal(self, t: float) -> float:
        """The length the next step from t asks for (before landing)."""
        if self.fixed:
            return float(self.fixed_step)
        min_tau = self.min_tau
        h_try = min(self.h, self.max_step, min_tau if (
            self.neutral or t < self.kinks_until) else np.inf,   # cap(t)
                    self.h_iteration)
        if min_tau < h_try <= INSIDE_FROM * min_tau:
            # a step a little longer than the smallest delay saves less
            # than its iteration costs: keep it within the delay
            h_try = min_tau
        return h_try

    def attempt(self, h: float, h_free: float) -> None:
        """The step about to be attempted has length `h` (`h_free`: the
        proposal it came from)."""
        self.h, self.h_free = h, h_free

    def retry(self, shrink: float, t: float) -> bool:
        """After a failed attempt from t: True when a step `shrink` times
        shorter is to be tried (adaptive steps not yet at the rounding
        floor), False to stop."""
        if self.fixed or self.h <= 1e-12 * max(1.0, abs(t)):
            return False
        self.h *= shrink
        self.nrej += 1
        self.fac_max = 1.0
        return True

    def iteration_failed(self) -> None:
        """The iteration on the step's own delayed values did not converge
        at the current length.  When it failed before at a length not
        much longer, with accepted steps in between (the error control
        grew the step back to where the iteration fails), later proposals
        stay below `ITERATION_BACKOFF` times it, instead of failing there
        again as soon as the error allows."""
        if self._accepted_since and \
                self.h >= ITERATION_BACKOFF * self._failed_at:
            self.h_iteration = ITERATION_BACKOFF * self.h
        self._failed_at = self.h
        self._accepted_since = False

    def reject(self, factor: float) -> None:
        """After an attempt whose error was too large, with the method's
        factor for it."""
        self.h *= max(FAC_MIN, factor)
        self.nrej += 1
        self.fac_max = 1.0

    def accepted(self, method, err: float, attempt, lands: bool) -> None:
        """After an accepted step: the next proposal from the method's
        factor (at most `FAC_MAX`, 1 right after a rejection); after a
        step shortened to land, at least the proposal it came from."""
        if self.fixed:
            return
        fac = min(self.fac_max, method.factor(err, attempt, True))
        self.h = self.h * max(fac, FAC_MIN)
        if lands:
            self.h = max(self.h, self.h_free)
        self.fac_max = FAC_MAX
        self.h_iteration *= ITERATION_RELAX
        self._accepted_since = True


class StiffnessSwitch:
    """What happens when the explicit method finds the problem stiff.

    ``method='auto'``: the run goes on with the implicit method (made by
    `implicit`, a callable () -> Method) from that time on, once.  An
    explicit method named by the user: a `StiffnessWarning`, once.
    """

    def __init__(self, method: str, implicit):
        self.method = method
        self.implicit = implicit
        self.switched_at: float | None = None
        self.warned = False

    def __call__(self, t: float, current, stacklevel: int = 2):
        """The method to go on with after the test fired at t."""
        if self.method == "auto":
            self.switched_at = t
            return self.implicit()
        if not self.warned:
            self.warned = True
            warnings.warn(
                f"the problem looks stiff from t = {t:.6g} on: the "
                f"explicit method's step size is held by stability, "
                f"not accuracy; simulate with method='radau5' (or "
                f"'auto') to take longer steps", StiffnessWarning,
                stacklevel=stacklevel + 1)
        return current

    def note(self) -> str:
        """What to add to the run's message."""
        if self.switched_at is None:
            return ""
        return (f" (stiffness detected: radau5 from t = "
                f"{self.switched_at:.6g} on)")
