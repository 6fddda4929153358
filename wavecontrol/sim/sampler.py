"""The output sampler of the shared stepping loop: states and outputs at
the requested times, from each accepted step's dense output.

The loop's steps do not fall on the requested times; every accepted step
hands the sampler its `AcceptedStep` (start, end, state, the dense-output
coefficients ``Qh`` with x(t + theta h) = x + Qh @ [theta .. theta^4],
the kink sub-steps' values), and the sampler fills the columns of the
requested times in (t, t_new].  The outputs there come from the states
alone when the system declares y = state_output_map @ x, else from the
core's output function with the delayed values read at those times.
Outputs at breakpoints are right limits (as python-control's step
responses: a delayed step is 1 from t0 + tau on).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .delayed import _rows, _selection

__all__ = ["AcceptedStep", "OutputSampler", "dense_states"]


@dataclass(slots=True)
class AcceptedStep:
    """One accepted step, as the sampler and the loop see it."""
    t: float
    t_new: float
    h: float
    x: np.ndarray               # states at t
    x_new: np.ndarray           # states at t_new
    Qh: np.ndarray              # (nx, 4) dense output coefficients
    yz_new: np.ndarray | None   # core outputs at t_new (when needed)
    k_end: np.ndarray           # the next step's first stage
    err: float                  # scaled error estimate (<= 1)
    lands: bool                 # the step ended on a breakpoint
    attempt: Any                # the method's `StepAttempt`
    split: Any = None           # kink sub-steps (`kinks.SplitStep`)


def dense_states(x: np.ndarray, Qh: np.ndarray, theta) -> np.ndarray:
    """States x + Qh @ [theta, theta^2, theta^3, theta^4] at local step
    coordinates `theta` (m,): (nx, m)."""
    th = np.asarray(theta, dtype=float)
    pw = np.empty((4,) + th.shape)
    pw[0] = th
    pw[1] = th ** 2
    pw[2] = th ** 3
    pw[3] = th ** 4
    # (numpy's own loops, not BLAS: OpenBLAS's threads for a product of
    # 10^5 states wait on the compiled reads' threads)
    return x[:, None] + np.einsum("ij,jk->ik", Qh, pw)


class OutputSampler:
    """Columns of states and outputs at the requested times.

    Parameters
    ----------
    timepts : ndarray
        The requested times (increasing; the first is the start).
    nx, ny : int
        Numbers of states and of external outputs.
    out : callable (t, x, u, w) -> yz
        The core's outputs (external y first).
    u_of_t : callable t -> u
    lookup : callable (t, theta, h) -> w
        The delayed values at times t inside the current step
        (`delayed.StepReads.lookup`).
    state_output_map : scipy.sparse matrix (ny, nx), optional
        y = state_output_map @ x (then no output evaluations).

    Attributes
    ----------
    X, Y : ndarray
        (nx, m) and (ny, m), column-major; columns ``:ip`` are filled.
    ip : int
        The next column to fill.
    """

    def __init__(self, timepts, nx: int, ny: int, out: Callable,
                 u_of_t: Callable, lookup: Callable, state_output_map=None,
                 nd: int | None = None):
        self.timepts = timepts
        self.m = len(timepts)
        self.ny = ny
        self.out, self.u_of_t, self.lookup = out, u_of_t, lookup
        self.state_output_map = state_output_map
        self.ysel = _selection(state_output_map)
        # a linear core's outputs at many points in one call; when its
        # outputs y do not depend on the delayed values w (D_yw = 0, and
        # `nd` given), they are not read for them
        self.at_rows = getattr(out, "at_rows", None)
        D = getattr(self.at_rows, "D", None)
        self.nd = nd
        self._du = None
        self.reads_w = not (nd is not None and D is not None and not
                            D[:ny, D.shape[1] - nd:].any())
        # column-major: each output time's states are written contiguously
        self.X = np.empty((nx, self.m), order="F")
        self.Y = np.empty((ny, self.m), order="F")
        self.ip = 1

    def first(self, x: np.ndarray, y: np.ndarray) -> None:
        """The first column (the start)."""
        self.X[:, 0] = x
        self.Y[:, 0] = y

    @property
    def done(self) -> bool:
        """Whether every requested time has its column."""
        return self.ip == self.m

    def right_limit(self, t: float, yz: np.ndarray) -> None:
        """At a breakpoint t: the outputs of a column at t are the right
        limits `yz` (evaluated after the jump)."""
        ip = self.ip
        if self.ny and ip and self.timepts[ip - 1] == t and \
                self.state_output_map is None:
            self.Y[:, ip - 1] = yz[:self.ny]

    def sample(self, step: AcceptedStep) -> None:
        """The columns of the requested times in (step.t, step.t_new]."""
        timepts, ip, m = self.timepts, self.ip, self.m
        j1 = ip
        while j1 < m and timepts[j1] <= step.t_new:
            j1 += 1
        if j1 == ip:
            return
        self.X[:, ip:j1], self.Y[:, ip:j1] = self.values(step, timepts[ip:j1])
        self.ip = j1

    def values(self, step: AcceptedStep, tp: np.ndarray):
        """States (nx, len(tp)) and outputs (ny, len(tp)) at the times `tp`
        in [step.t, step.t_new] from the step's dense output (right limits
        at step.t; the step's end values at step.t_new)."""
        t, t_new, h, split = step.t, step.t_new, step.h, step.split
        th = (tp - t) / h
        xs = dense_states(step.x, step.Qh, th)
        if split is not None:
            for col, tq in enumerate(tp):
                xs[split.states, col] = split.values(tq)
        ny = self.ny
        ys = np.empty((ny, len(tp)))
        if self.state_output_map is not None:
            # outputs from the states alone: no reads, no evaluations
            if tp[-1] == t_new:
                xs[:, -1] = step.x_new
            ys[:] = xs[self.ysel] if self.ysel is not None else \
                self.state_output_map @ xs
            return xs, ys
        if not ny:
            if tp[-1] == t_new:
                xs[:, -1] = step.x_new
            return xs, ys
        out, u_of_t = self.out, self.u_of_t
        tpl = tp.tolist()
        # (the delayed values at tp, for the columns evaluated one by one)
        Wout: Any = None
        if self.at_rows is not None:
            # a linear core: the outputs of all columns in one call (the
            # end's are the step's)
            k = len(tpl) - (tpl[-1] == t_new)
            if k:
                ys[:, :k] = self._linear(np.ascontiguousarray(xs[:, :k].T),
                                         tp[:k], th[:k], h)[:, :ny].T
            tpl = tpl[k:]
        else:
            Wout = self.lookup(tp, th, h)
        for col, tq in enumerate(tpl, len(tp) - len(tpl)):
            if tq == t_new:
                xs[:, col] = step.x_new
                assert step.yz_new is not None   # need_out
                ys[:, col] = step.yz_new[:ny]
            else:
                ys[:, col] = out(tq, xs[:, col], u_of_t(tq), Wout[col])[:ny]
        return xs, ys

    def _linear(self, X, tp, th, h):
        """A linear core's outputs at the times tp (states X as rows, local
        times th in the step of length h); with constant inputs and
        outputs that read no delay line, the inputs' part D @ [u; 0] is
        the same at every time."""
        const = getattr(self.u_of_t, "constant", None)
        if const is not None and not self.reads_w:
            if self._du is None:
                self._du = self.at_rows.D.dot(np.concatenate(
                    [const, np.zeros(self.nd)]))
            return self.at_rows.of_states(X) + self._du
        W = self.lookup(tp, th, h) if self.reads_w else \
            np.zeros((len(tp), self.nd))
        return self.at_rows(X, _rows(tp.tolist(), self.u_of_t, W))

    def end_right_limit(self, t: float, x: np.ndarray, h: float) -> int:
        """When the end t is a breakpoint and was reached: its outputs
        are the right limits there; returns the evaluations made."""
        if self.ny and self.done and self.timepts[-1] == t and \
                self.state_output_map is None:
            self.Y[:, self.ip - 1] = self.out(
                t, x, self.u_of_t(t), self.lookup(t, 0.0, h))[:self.ny]
            return 1
        return 0

    def result(self):
        """(times, states, outputs) of the columns filled."""
        ip = self.ip
        return self.timepts[:ip].copy(), self.X[:, :ip], self.Y[:, :ip]
