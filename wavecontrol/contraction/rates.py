"""Contraction analysis of (delay-free) subsystems and of their couplings.

Wang & Slotine, "Contraction analysis of time-delayed communications using
simplified wave variables", Sections 2.1, 2.3 and 2.4. Their results say when
subsystems joined by time-delayed channels stay contracting *whatever the
delays*; every hypothesis is a property of a delay-free piece, so everything
here works on ordinary python-control systems (or plain ``f(t, x)``
callables) and needs no ``DelaySystem``:

- :func:`contraction_rate` -- largest eigenvalue of the symmetric part of the
  generalised Jacobian ``F = (Theta_dot + Theta J) Theta^-1`` over a set of
  states (the subsystems of Theorem 1 must be contracting, in the identity
  metric for the theorem as stated).
- :func:`coupling_metric_condition` -- the remark after Theorem 1: a
  diffusion-like coupling gain must be symmetric positive semi-definite *in
  the same metric* as the subsystems, i.e. ``Theta K Theta^-1`` must be.
  :func:`pd_coupling_gain` builds the gain of the paper's two-mass PD example.
- :func:`tau_form_condition` -- Section 2.4: with the tau-form wave variables
  even non-contracting subsystems (limit-cycle oscillators) are stabilised if
  ``G G^T > 2 k (df/dx)_s``.

All three evaluate their matrices at finitely many states. When the states
are sampled from a box the answer is a maximum (minimum) over samples: it can
refute contraction on the box but never prove it. Results say so.
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence, Union

import numpy as np
import control as ct

__all__ = [
    "ContractionResult",
    "CouplingMetricResult",
    "TauConditionResult",
    "contraction_rate",
    "coupling_metric_condition",
    "pd_coupling_gain",
    "tau_form_condition",
]

ArrayLike = Union[np.ndarray, Sequence[float], Sequence[Sequence[float]]]
Points = Union[ArrayLike, "tuple[ArrayLike, ArrayLike]", ct.TimeResponseData]

_DEFAULT_SAMPLES = 200
_DEFAULT_FD_STEP = float(np.finfo(float).eps ** (1.0 / 3.0))  # ~6.1e-6
_MAX_COND = 1.0 / (100.0 * np.finfo(float).eps)                # ~4.5e13
_MAX_CORNER_DIM = 10


# ---------------------------------------------------------------------------
# Result types
# ---------------------------------------------------------------------------

def _fmt_vec(v: np.ndarray) -> str:
    return np.array2string(np.asarray(v, dtype=float), precision=4,
                           suppress_small=True, separator=", ")


def _fmt_mat(m: np.ndarray, indent: str = "    ") -> str:
    text = np.array2string(np.asarray(m, dtype=float), precision=4,
                           suppress_small=True, separator=", ")
    return "\n".join(indent + line for line in text.splitlines())


@dataclass(eq=False, repr=False)
class ContractionResult:
    """Largest symmetric-part eigenvalue of the generalised Jacobian.

    Attributes
    ----------
    rate : float
        ``max_i lambda_max(F_s(x_i, t_i))`` over the evaluated points, with
        ``F = (Theta_dot + Theta J) Theta^-1`` and ``F_s = (F + F^T)/2``.
        Virtual displacements shrink as ``|delta z(t)| <= |delta z(0)|
        exp(rate t)`` while the trajectory stays where the points are.
    worst_point : ndarray, shape (n,)
        State at which the maximum is attained.
    worst_time : float
        Time at which the maximum is attained.
    eigenvector : ndarray, shape (n,)
        Unit eigenvector of ``F_s`` for ``rate`` at the worst point, in the
        transformed coordinates ``delta z = Theta delta x`` (the direction
        that expands fastest / contracts slowest). Sign normalised so its
        largest-magnitude entry is positive.
    rates : ndarray, shape (N,)
        ``lambda_max(F_s)`` at every point, in the order of `points` (for a
        box: the corners first, then the random samples).
    times : ndarray, shape (N,)
        Time at which each point was evaluated.
    npoints : int
        Number of points evaluated.
    sampled : bool
        True when the points were drawn at random from a box: `rate` is then
        a maximum over samples, a lower bound on the true supremum over the
        box, not a proof of contraction.
    source : str
        Where the points came from (box, given points, trajectory).
    metric : str
        Which metric was used (identity, constant, state-dependent).
    jacobian_method : str
        How ``J`` (and ``Theta_dot``) were obtained.
    """

    rate: float
    worst_point: np.ndarray
    worst_time: float
    eigenvector: np.ndarray
    rates: np.ndarray
    times: np.ndarray
    npoints: int
    sampled: bool
    source: str
    metric: str
    jacobian_method: str
    _scale: float = 1.0

    @property
    def contracting(self) -> bool:
        """True when ``rate < 0`` (strictly) at every evaluated point."""
        return bool(self.rate < 0)

    def __repr__(self) -> str:
        if self.contracting:
            verdict = "contracting at every evaluated point"
        else:
            verdict = "NOT contracting (rate >= 0)"
        lines = [
            f"ContractionResult(rate={self.rate:.6g}: {verdict}",
            f"  worst point x={_fmt_vec(self.worst_point)}, "
            f"t={self.worst_time:.6g}",
            f"  slowest direction delta z={_fmt_vec(self.eigenvector)}",
            f"  points: {self.source}",
            f"  metric: {self.metric}; Jacobian: {self.jacobian_method}",
        ]
        if "finite differences" in self.jacobian_method and \
                abs(self.rate) <= 1e-8 * max(1.0, self._scale):
            lines.append("  note: |rate| is within finite-difference error of "
                         "0 -- marginal; its sign is not meaningful")
        if self.sampled:
            lines.append("  sampled: the rate is a maximum over random "
                         "samples, not a proof of contraction on the box")
        else:
            lines.append("  evaluated only at these points; says nothing "
                         "about states in between")
        return "\n".join(lines) + ")"


@dataclass(eq=False, repr=False)
class CouplingMetricResult:
    """Is a diffusion-like coupling gain symmetric PSD in a given metric?

    Attributes
    ----------
    transformed : ndarray, shape (n, n)
        ``Kt = Theta K Theta^-1``.
    symmetric : bool
        ``asymmetry <= tol * max(1, ||Kt||_2)``.
    asymmetry : float
        Spectral norm of the skew part ``(Kt - Kt^T)/2``.
    eigenvalues_sym : ndarray, shape (n,)
        Eigenvalues (ascending) of the symmetric part ``(Kt + Kt^T)/2``.
    psd : bool
        ``min(eigenvalues_sym) >= -tol * max(1, ||Kt||_2)``.
    explanation : str
        Human-readable account: the matrix, and which part fails.
    tol : float
        Relative tolerance used.
    """

    transformed: np.ndarray
    symmetric: bool
    asymmetry: float
    eigenvalues_sym: np.ndarray
    psd: bool
    explanation: str
    tol: float

    @property
    def holds(self) -> bool:
        """True when the transformed gain is symmetric and PSD."""
        return bool(self.symmetric and self.psd)

    def __repr__(self) -> str:
        return (f"CouplingMetricResult(holds={self.holds}, "
                f"symmetric={self.symmetric}, psd={self.psd}\n"
                + "\n".join("  " + line
                            for line in self.explanation.splitlines())
                + ")")


@dataclass(eq=False, repr=False)
class TauConditionResult:
    """Tau-form stabilisation condition ``G G^T > 2 k (df/dx)_s``.

    Attributes
    ----------
    margin : float
        ``min_i lambda_min(G G^T - 2 k J_s(x_i, t_i))``; the condition holds
        at every evaluated point iff ``margin > 0``.
    worst_point : ndarray, shape (n,)
        State at which the minimum is attained.
    worst_time : float
        Time at which the minimum is attained.
    eigenvector : ndarray, shape (n,)
        Unit eigenvector of the smallest eigenvalue at the worst point (the
        state direction the channel damps least).
    margins : ndarray, shape (N,)
        The smallest eigenvalue at every point.
    times : ndarray, shape (N,)
        Time at which each point was evaluated.
    npoints : int
        Number of points evaluated.
    sampled : bool
        True when the points were drawn at random from a box (then `margin`
        is a minimum over samples, not a proof).
    k : float
        The channel constant ``k``.
    ggt : ndarray, shape (n, n)
        ``G G^T``.
    source : str
        Where the points came from.
    jacobian_method : str
        How ``J`` was obtained.
    """

    margin: float
    worst_point: np.ndarray
    worst_time: float
    eigenvector: np.ndarray
    margins: np.ndarray
    times: np.ndarray
    npoints: int
    sampled: bool
    k: float
    ggt: np.ndarray
    source: str
    jacobian_method: str

    @property
    def holds(self) -> bool:
        """True when ``margin > 0`` (strictly) at every evaluated point."""
        return bool(self.margin > 0)

    def __repr__(self) -> str:
        verdict = ("holds at every evaluated point" if self.holds
                   else "FAILS (margin <= 0)")
        lines = [
            f"TauConditionResult(margin={self.margin:.6g}: "
            f"G G^T > 2 k (df/dx)_s {verdict}",
            f"  k={self.k:.6g}, G G^T =",
            _fmt_mat(self.ggt),
            f"  worst point x={_fmt_vec(self.worst_point)}, "
            f"t={self.worst_time:.6g}, direction {_fmt_vec(self.eigenvector)}",
            f"  points: {self.source}",
            f"  Jacobian: {self.jacobian_method}",
        ]
        if self.sampled:
            lines.append("  sampled: the margin is a minimum over random "
                         "samples, not a proof that the condition holds on "
                         "the box")
        else:
            lines.append("  evaluated only at these points; says nothing "
                         "about states in between")
        return "\n".join(lines) + ")"


# ---------------------------------------------------------------------------
# Validation helpers
# ---------------------------------------------------------------------------

def _real_array(value: Any, name: str) -> np.ndarray:
    try:
        is_complex = np.iscomplexobj(value)
    except (TypeError, ValueError):
        is_complex = False        # ragged or odd input: reported below
    if is_complex:
        raise TypeError(f"{name} must be real, got a complex array")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a real numeric array "
                        f"(got {type(value).__name__}: {exc})") from None
    return arr


def _finite(arr: np.ndarray, name: str) -> None:
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite entries: "
                         f"{_fmt_vec(arr.ravel()[:12])}")


def _real_scalar(value: Any, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not np.isscalar(value) and \
            np.ndim(value) != 0:
        raise TypeError(f"{name} must be a real number, got {value!r}")
    if np.iscomplexobj(value):
        raise TypeError(f"{name} must be real, got {value!r}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number, got {value!r}") \
            from None
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


class _Dynamics:
    """``f(t, x, u)`` and optional user Jacobian, validated, on a copy."""

    def __init__(self, sys: Any, inputs: Any, params: Any,
                 jacobian: Callable | None, fname: str):
        self.fname = fname
        if jacobian is not None and not callable(jacobian):
            raise TypeError(f"{fname}: jacobian must be callable or None, "
                            f"got {type(jacobian).__name__}")
        self.user_jacobian = jacobian
        if isinstance(sys, ct.InputOutputSystem):
            self._init_system(sys, inputs, params)
        elif callable(sys):
            if inputs is not None:
                raise TypeError(
                    f"{fname}: inputs is only used with a python-control "
                    "system; a plain callable f(t, x) has no inputs (close "
                    "over them in f, or pass a control.nlsys system)")
            if params is not None:
                raise TypeError(
                    f"{fname}: params is only used with a python-control "
                    "system; a plain callable f(t, x) takes no params (close "
                    "over them in f, or pass a control.nlsys system)")
            self.is_system = False
            self.name = getattr(sys, "__name__", "f")
            self.n = None
            self.m = 0
            self.u0 = np.zeros(0)
            self._f = sys
        else:
            raise TypeError(
                f"{fname}: the system must be a python-control system "
                "(control.ss / control.nlsys / control.interconnect) or a "
                f"callable f(t, x); got {type(sys).__name__}")

    def _init_system(self, sys: Any, inputs: Any, params: Any) -> None:
        fname = self.fname
        if not isinstance(sys, ct.NonlinearIOSystem):
            raise TypeError(
                f"{fname}: system {sys.name!r} ({type(sys).__name__}) has no "
                "delay-free state-space dynamics. Convert a transfer "
                "function with control.ss(sys); for a system with delays "
                "(DelaySystem) check each delay-free subsystem -- the "
                "paper's conditions are on the subsystems, whatever the "
                "delays")
        if sys.isdtime(strict=True):
            raise ValueError(
                f"{fname}: system {sys.name!r} is discrete-time (dt={sys.dt}); "
                "the symmetric-part test is for continuous-time systems only "
                "(a discrete map contracts iff ||Theta_{k+1} A Theta_k^-1|| "
                "< 1, which is not implemented)")
        if sys.nstates == 0:
            raise ValueError(f"{fname}: system {sys.name!r} has no states; "
                             "there is nothing to contract")
        if params is not None and not isinstance(params, dict):
            raise TypeError(f"{fname}: params must be a dict or None, got "
                            f"{type(params).__name__}")
        self.is_statespace = isinstance(sys, ct.StateSpace)
        if self.is_statespace and params:
            raise ValueError(
                f"{fname}: system {sys.name!r} is a StateSpace, which has no "
                f"parameters; params={params!r} would be ignored -- drop it")
        self.is_system = True
        self.name = sys.name
        self.n = sys.nstates
        self.m = sys.ninputs
        self.params = None if self.is_statespace else dict(params or {})
        # parameters handed to a user jacobian(t, x, u, params): the same
        # merged dict the system's update function sees
        self.merged_params = {**getattr(sys, "params", {}),
                              **(self.params or {})}
        try:
            # dynamics() stores the current params on the object: use a copy
            self._sys = copy.deepcopy(sys)
        except Exception as exc:  # pragma: no cover - exotic systems
            raise TypeError(f"{fname}: cannot copy system {sys.name!r} to "
                            f"evaluate it without mutating it: {exc}") from exc
        if inputs is None:
            self.u0 = np.zeros(self.m)
            self.inputs_given = False
        else:
            u = _real_array(inputs, "inputs").reshape(-1) \
                if np.ndim(inputs) <= 1 else None
            if u is None or u.shape != (self.m,):
                raise ValueError(
                    f"{fname}: inputs must be a constant vector of length "
                    f"{self.m} (system {sys.name!r} has {self.m} inputs), got "
                    f"shape {np.shape(inputs)}")
            _finite(u, "inputs")
            self.u0 = u
            self.inputs_given = True

    def set_n(self, n: int) -> None:
        self.n = n

    def where(self, x: np.ndarray, t: float) -> str:
        return f"at x={_fmt_vec(x)}, t={t:.6g}"

    def f(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        try:
            if not self.is_system:
                out = self._f(t, x.copy())
            elif self.is_statespace:
                out = self._sys.dynamics(t, x, u)
            else:
                out = self._sys.dynamics(t, x, u, self.params)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"{self.fname}: evaluating the dynamics of "
                             f"{self.name!r} {self.where(x, t)} failed: "
                             f"{exc}") from exc
        out = np.asarray(out, dtype=float)
        if out.shape != (self.n,):
            if out.size == self.n and out.ndim == 2 and 1 in out.shape:
                out = out.reshape(-1)
            else:
                raise ValueError(
                    f"{self.fname}: dynamics of {self.name!r} returned shape "
                    f"{out.shape} {self.where(x, t)}; expected ({self.n},), "
                    "one derivative per state")
        if not np.all(np.isfinite(out)):
            raise ValueError(f"{self.fname}: dynamics of {self.name!r} is not "
                             f"finite {self.where(x, t)}: {_fmt_vec(out)}")
        return out

    def jac(self, t: float, x: np.ndarray, u: np.ndarray,
            fd_step: float) -> np.ndarray:
        n = self.n
        if self.user_jacobian is not None:
            if self.is_system:
                J = self.user_jacobian(t, x.copy(), u.copy(),
                                       dict(self.merged_params))
            else:
                J = self.user_jacobian(t, x.copy())
            J = np.asarray(J, dtype=float)
            if J.shape != (n, n):
                raise ValueError(
                    f"{self.fname}: jacobian returned shape {J.shape} "
                    f"{self.where(x, t)}; expected ({n}, {n}) = "
                    "(len(f), len(x))")
            if not np.all(np.isfinite(J)):
                raise ValueError(f"{self.fname}: jacobian is not finite "
                                 f"{self.where(x, t)}")
            return J
        J = np.empty((n, n))
        for j in range(n):
            h = fd_step * max(1.0, abs(x[j]))
            xp = x.copy()
            xm = x.copy()
            xp[j] += h
            xm[j] -= h
            J[:, j] = (self.f(t, xp, u) - self.f(t, xm, u)) / (xp[j] - xm[j])
        return J

    def jacobian_method(self, fd_step: float) -> str:
        if self.user_jacobian is None:
            return f"central finite differences (fd_step={fd_step:.3g})"
        if self.is_system:
            return "user jacobian(t, x, u, params)"
        return "user jacobian(t, x)"


def _check_samples_seed(samples: Any, seed: Any, form: str, fname: str):
    if isinstance(samples, (bool, np.bool_)) or \
            not isinstance(samples, (int, np.integer)):
        raise TypeError(f"{fname}: samples must be a positive integer, got "
                        f"{samples!r}")
    if form != "box":
        if samples != _DEFAULT_SAMPLES or seed is not None:
            raise ValueError(
                f"{fname}: samples and seed only apply when points is a box "
                f"(lower, upper); points here is {form} -- drop them")
    elif samples < 1:
        raise ValueError(f"{fname}: samples must be >= 1, got {samples}")


def _parse_points(points: Any, n: int | None, t: Any, samples: Any,
                  seed: Any, dyn: _Dynamics, fname: str):
    """Return X (N, n), times (N,), U (N, m), source text, sampled flag."""
    user_u = None
    if isinstance(points, ct.TimeResponseData):
        _check_samples_seed(samples, seed, "a TimeResponseData", fname)
        if np.any(np.asarray(t) != 0.0):
            raise ValueError(
                f"{fname}: t={t!r} cannot be used with a TimeResponseData: "
                "each state is evaluated at its own time from the response "
                "-- drop t")
        if points.x is None or np.size(points.x) == 0:
            raise ValueError(
                f"{fname}: the TimeResponseData has no states; simulate with "
                "control.input_output_response (states are kept by default)")
        xs = _real_array(points.x, "points.states")
        time = _real_array(points.t, "points.time").reshape(-1)
        if xs.ndim == 2:                     # (nstates, ntimes)
            X = xs.T
            times = time
            ntr = 1
        elif xs.ndim == 3:                   # (nstates, ntraces, ntimes)
            ntr = xs.shape[1]
            X = xs.transpose(1, 2, 0).reshape(-1, xs.shape[0])
            times = np.tile(time, ntr)
        else:
            raise ValueError(f"{fname}: points.states has unexpected shape "
                             f"{xs.shape}")
        if X.shape[0] != times.shape[0]:
            raise ValueError(f"{fname}: points.states ({xs.shape}) and "
                             f"points.time ({time.shape}) do not match")
        us = getattr(points, "u", None)
        if dyn.is_system and not dyn.inputs_given and dyn.m > 0 and \
                us is not None and np.size(us) > 0:
            us = _real_array(us, "points.inputs")
            if us.ndim == 2:
                U = us.T
            else:
                U = us.transpose(1, 2, 0).reshape(-1, us.shape[0])
            if U.shape[1] != dyn.m or U.shape[0] != X.shape[0]:
                raise ValueError(
                    f"{fname}: points.inputs has {us.shape[0]} input(s) "
                    f"and {U.shape[0]} samples, but the system has {dyn.m} "
                    f"inputs and the response {X.shape[0]} samples; pass "
                    "inputs= explicitly to use a constant input instead")
            _finite(U, "points.inputs")
            user_u = U
            u_text = "the response's recorded inputs at each time"
        else:
            u_text = None
        if X.shape[0] == 0:
            raise ValueError(f"{fname}: the TimeResponseData is empty")
        source = (f"trajectory: {X.shape[0]} samples"
                  + (f" ({ntr} traces)" if ntr > 1 else "")
                  + f", t in [{times.min():.4g}, {times.max():.4g}]")
        if u_text:
            source += f", inputs = {u_text}"
        sampled = False
    elif isinstance(points, tuple):
        _check_samples_seed(samples, seed, "box", fname)
        if len(points) != 2:
            raise ValueError(
                f"{fname}: a tuple for points is read as a box "
                f"(lower, upper), but it has {len(points)} entries; pass a "
                "list or array of shape (N, n) for explicit points")
        lower = _real_array(points[0], "points lower bound")
        upper = _real_array(points[1], "points upper bound")
        lower = np.atleast_1d(lower)
        upper = np.atleast_1d(upper)
        if lower.ndim != 1 or upper.ndim != 1 or lower.shape != upper.shape:
            raise ValueError(
                f"{fname}: box bounds (lower, upper) must be two 1-D arrays "
                f"of the same length n, got shapes {lower.shape} and "
                f"{upper.shape} (for explicit points use a list/array, not "
                "a tuple)")
        _finite(lower, "points lower bound")
        _finite(upper, "points upper bound")
        if np.any(lower > upper):
            bad = np.flatnonzero(lower > upper)
            raise ValueError(f"{fname}: box lower bound exceeds upper bound "
                             f"in component(s) {bad.tolist()}; swap them")
        nb = lower.shape[0]
        if n is not None and nb != n:
            raise ValueError(f"{fname}: box has dimension {nb} but the "
                             f"system {dyn.name!r} has {n} states")
        try:
            rng = np.random.default_rng(seed)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"{fname}: seed {seed!r} is not accepted by "
                            f"numpy.random.default_rng: {exc}") from None
        X = lower + (upper - lower) * rng.random((int(samples), nb))
        ncorner = 0
        if nb <= _MAX_CORNER_DIM:
            corners = np.array([[upper[i] if c else lower[i]
                                 for i, c in enumerate(bits)]
                                for bits in itertools.product(
                                    (False, True), repeat=nb)])
            ncorner = corners.shape[0]
            X = np.vstack([corners, X])
        tt = _real_scalar(t, "t")
        times = np.full(X.shape[0], tt)
        box = " x ".join(f"[{lo:.4g}, {hi:.4g}]"
                         for lo, hi in zip(lower, upper))
        source = (f"box {box}: {int(samples)} uniform samples (seed={seed!r})"
                  + (f" + {ncorner} corners" if ncorner
                     else " (no corners: n > 10)") + f", t={tt:.6g}")
        sampled = True
    else:
        if isinstance(points, (str, bytes, dict, set)) or points is None:
            raise TypeError(
                f"{fname}: unknown points form {type(points).__name__}; pass "
                "an array of states (N, n), a box tuple (lower, upper), or a "
                "control.TimeResponseData")
        _check_samples_seed(samples, seed, "an array of points", fname)
        try:
            X = _real_array(points, "points")
        except TypeError:
            raise TypeError(
                f"{fname}: unknown points form {type(points).__name__}; pass "
                "an array of states (N, n), a box tuple (lower, upper), or a "
                "control.TimeResponseData") from None
        if X.ndim == 1:
            X = X.reshape(1, -1)
        if X.ndim != 2:
            raise ValueError(f"{fname}: points must have shape (N, n) or "
                             f"(n,), got {X.shape}")
        if X.shape[0] == 0 or X.shape[1] == 0:
            raise ValueError(f"{fname}: points is empty (shape {X.shape}); "
                             "give at least one state")
        if n is not None and X.shape[1] != n:
            raise ValueError(
                f"{fname}: points have {X.shape[1]} components but system "
                f"{dyn.name!r} has {n} states; pass shape (N, {n})")
        _finite(X, "points")
        tt = _real_array(t, "t")
        if tt.ndim == 0:
            times = np.full(X.shape[0], float(tt))
        elif tt.shape == (X.shape[0],):
            times = tt.copy()
        else:
            raise ValueError(f"{fname}: t must be a scalar or one time per "
                             f"point (shape ({X.shape[0]},)), got {tt.shape}")
        _finite(times, "t")
        source = f"{X.shape[0]} given point(s)"
        sampled = False
    if n is not None and X.shape[1] != n:
        raise ValueError(
            f"{fname}: points have {X.shape[1]} components but system "
            f"{dyn.name!r} has {n} states")
    if not np.all(np.isfinite(X)):
        bad = np.flatnonzero(~np.all(np.isfinite(X), axis=1))[0]
        raise ValueError(f"{fname}: point {bad} is not finite: "
                         f"{_fmt_vec(X[bad])}")
    if n is None:
        dyn.set_n(X.shape[1])
    if user_u is None:
        U = np.tile(dyn.u0, (X.shape[0], 1))
    else:
        U = user_u
    if dyn.is_system and dyn.m > 0 and user_u is None:
        source += f", constant input u={_fmt_vec(dyn.u0)}"
    return X, times, U, source, sampled


def _check_fd_step(fd_step: Any) -> float:
    if fd_step is None:
        return _DEFAULT_FD_STEP
    h = _real_scalar(fd_step, "fd_step")
    if h <= 0:
        raise ValueError(f"fd_step must be > 0 (a relative step, default "
                         f"{_DEFAULT_FD_STEP:.3g}), got {h}")
    return h


def _check_metric_matrix(theta: Any, n: int, name: str, where: str) -> \
        np.ndarray:
    T = _real_array(theta, name)
    if T.ndim != 2 or T.shape[0] != T.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape "
                         f"{T.shape}{where}")
    if T.shape != (n, n):
        raise ValueError(f"{name} must be ({n}, {n}) to match the {n} "
                         f"states, got {T.shape}{where}")
    if not np.all(np.isfinite(T)):
        raise ValueError(f"{name} has NaN or infinite entries{where}")
    cond = np.linalg.cond(T)
    if not np.isfinite(cond) or cond > _MAX_COND:
        raise ValueError(f"{name} is singular (condition number {cond:.3g})"
                         f"{where}; the coordinate change delta z = Theta "
                         "delta x must be invertible")
    return T


# ---------------------------------------------------------------------------
# contraction_rate
# ---------------------------------------------------------------------------

def contraction_rate(
    sys: ct.InputOutputSystem | Callable[[float, np.ndarray], np.ndarray],
    points: Points,
    metric: ArrayLike | Callable[[np.ndarray, float], ArrayLike] | None = None,
    *,
    jacobian: Callable[..., ArrayLike] | None = None,
    metric_derivative: Callable[[np.ndarray, float], ArrayLike] | None = None,
    t: float | ArrayLike = 0.0,
    inputs: ArrayLike | None = None,
    params: dict | None = None,
    samples: int = _DEFAULT_SAMPLES,
    seed: Any = None,
    fd_step: float | None = None,
) -> ContractionResult:
    """Contraction rate of ``x' = f(x, t)`` in a metric, over a set of states.

    Evaluates the generalised Jacobian (Wang & Slotine, eq. (3))::

        F = (Theta_dot + Theta J) Theta^-1,   J = df/dx,
        Theta_dot = dTheta/dt + sum_j dTheta/dx_j f_j(x, t)

    at every point and returns the maximum over the points of the largest
    eigenvalue of its symmetric part ``F_s = (F + F^T)/2``. A system is
    contracting with metric ``Theta^T Theta`` on a region if this is
    uniformly negative there; then ``|delta z|`` decays at least like
    ``exp(rate t)``.

    Parameters
    ----------
    sys : InputOutputSystem or callable
        A continuous-time python-control system (``control.ss``,
        ``control.nlsys``, ``control.interconnect``); its public
        ``sys.dynamics(t, x, u, params)`` is evaluated on a deep copy, with
        the constant input `inputs`. Or a plain callable ``f(t, x)``
        returning ``dx/dt``.
    points : array_like, tuple or TimeResponseData
        Where to evaluate:

        - an array of states of shape ``(N, n)`` (a 1-D array of length n
          is one point), evaluated at time(s) `t`;
        - a **tuple** ``(lower, upper)`` of two length-n sequences: a box,
          sampled uniformly with `samples` points from
          ``numpy.random.default_rng(seed)``, plus its ``2**n`` corners
          when ``n <= 10``. Only a tuple is read as a box: to give two
          explicit points pass a list or an array;
        - a ``control.TimeResponseData`` (e.g. from
          ``control.input_output_response``): its states, each at its own
          time (all traces). For a python-control system with inputs the
          response's recorded inputs are used at each time unless `inputs`
          is given.
    metric : array_like (n, n) or callable, optional
        ``Theta``: a constant invertible matrix, or a callable
        ``Theta(x, t)`` (the paper's argument order) returning one. Default:
        the identity.
    jacobian : callable, optional
        Exact ``J = df/dx``; it takes the same arguments as the dynamics you
        passed: ``jacobian(t, x, u, params)`` for a python-control system
        (the python-control update-function convention; `params` is the
        system's params updated with `params`), ``jacobian(t, x)`` for a
        plain callable. Default: central finite differences.
    metric_derivative : callable, optional
        ``Theta_dot(x, t)``, the total time derivative along the flow
        (``dTheta/dt + sum_j dTheta/dx_j f_j``). Only with a callable
        `metric`. Default: central finite difference of ``Theta`` along
        ``(f(x, t), 1)``.
    t : float or array_like, default 0.0
        Time at which array or box points are evaluated (an array gives one
        time per array point). Not allowed with a TimeResponseData.
    inputs : array_like, optional
        Constant input vector (length ``sys.ninputs``) for a python-control
        system. Default: zeros (or the recorded inputs of a
        TimeResponseData).
    params : dict, optional
        Parameter values passed to ``sys.dynamics``; the system itself is
        never modified. Not for StateSpace systems or plain callables.
    samples : int, default 200
        Number of random samples in a box. Only with a box.
    seed : int, Generator or None
        Seed for ``numpy.random.default_rng``. Only with a box.
    fd_step : float, optional
        Relative finite-difference step (default ``eps**(1/3)`` ~ 6e-6): the
        step for component j is ``fd_step * max(1, |x_j|)``; along the flow
        it is ``fd_step * max(1, |x|_inf) / max(1, |f|_inf)``. Only when
        something is differenced.

    Returns
    -------
    ContractionResult
        `rate`, `worst_point`, `worst_time`, `eigenvector`, per-point
        `rates`, `npoints`, `sampled` and the property `contracting`.

    Raises
    ------
    TypeError
        Unknown system or points form; `inputs`/`params` with a plain
        callable; non-callable `jacobian`.
    ValueError
        Shape mismatches, NaN/inf anywhere, empty points, non-square or
        singular metric (naming the point), arguments that would have no
        effect (`metric_derivative` with a constant metric, `fd_step` when
        nothing is differenced, `samples`/`seed` without a box, `t` with a
        TimeResponseData, `params` with a StateSpace).

    Notes
    -----
    What this does not do:

    - It does not prove contraction on a region. A box is explored by random
      samples and corners; the maximum over them is a lower bound on the
      supremum (a positive rate refutes contraction on the box, a negative
      one is evidence only). Explicit points and trajectories say nothing
      about the states between them.
    - It does not search for a metric: you give ``Theta``. (For a linear
      system the best constant metric gets arbitrarily close to the spectral
      abscissa; in the identity metric the rate can be much larger.)
    - Finite differences carry an error of order ``fd_step**2`` (truncation)
      plus ``eps / fd_step`` (rounding), i.e. about 1e-10 relative: a rate
      within that of 0 (a *semi*-contracting system such as the paper's
      mass-spring-damper in identity metric) has no meaningful sign; pass
      `jacobian` (and `metric_derivative`) to remove it.
    - Inputs are held constant (or taken from a recorded response); the
      Jacobian is with respect to the state only. Contraction for all
      admissible inputs is not checked.
    - Continuous time only; delays are not seen here (the paper's theorems
      are about delay-free subsystems; apply this to each subsystem).
    """
    fname = "contraction_rate"
    dyn = _Dynamics(sys, inputs, params, jacobian, fname)
    X, times, U, source, sampled = _parse_points(
        points, dyn.n, t, samples, seed, dyn, fname)
    n = dyn.n
    h_rel = _check_fd_step(fd_step)

    # metric
    theta_fn = None
    if metric is None:
        theta_const = np.eye(n)
        metric_text = "identity"
    elif callable(metric):
        theta_fn = metric
        theta_const = None
        metric_text = "state-dependent Theta(x, t)"
    else:
        theta_const = _check_metric_matrix(metric, n, "metric", "")
        metric_text = "constant Theta"
    if metric_derivative is not None:
        if theta_fn is None:
            raise ValueError(
                f"{fname}: metric_derivative is only used with a callable "
                "metric Theta(x, t); a constant (or identity) metric has "
                "Theta_dot = 0 -- drop metric_derivative")
        if not callable(metric_derivative):
            raise TypeError(f"{fname}: metric_derivative must be callable "
                            "Theta_dot(x, t)")
        metric_text += ", user Theta_dot(x, t)"
    elif theta_fn is not None:
        metric_text += ", Theta_dot by central differences along the flow"
    uses_fd = jacobian is None or (theta_fn is not None and
                                   metric_derivative is None)
    if fd_step is not None and not uses_fd:
        raise ValueError(
            f"{fname}: fd_step={fd_step!r} has no effect: the Jacobian is "
            "given and the metric needs no differencing -- drop fd_step")

    N = X.shape[0]
    rates = np.empty(N)
    vecs = np.empty((N, n))
    scales = np.empty(N)
    for i in range(N):
        x, ti, u = X[i], float(times[i]), U[i]
        where = f" at point {i} (x={_fmt_vec(x)}, t={ti:.6g})"
        J = dyn.jac(ti, x, u, h_rel)
        if theta_fn is None:
            Th = theta_const
            Th_dot = None
        else:
            Th = _check_metric_matrix(theta_fn(x.copy(), ti), n,
                                      "metric Theta(x, t)", where)
            if metric_derivative is not None:
                Th_dot = _real_array(metric_derivative(x.copy(), ti),
                                     "metric_derivative(x, t)")
                if Th_dot.shape != (n, n):
                    raise ValueError(
                        f"metric_derivative(x, t) must return ({n}, {n}), "
                        f"got {Th_dot.shape}{where}")
                if not np.all(np.isfinite(Th_dot)):
                    raise ValueError("metric_derivative(x, t) is not finite"
                                     f"{where}")
            else:
                fx = dyn.f(ti, x, u)
                h = h_rel * max(1.0, np.max(np.abs(x))) / \
                    max(1.0, np.max(np.abs(fx)))
                tp, tm = ti + h, ti - h
                dt_ = tp - tm
                Tp = _check_metric_matrix(theta_fn(x + (tp - ti) * fx, tp), n,
                                          "metric Theta(x, t)", where)
                Tm = _check_metric_matrix(theta_fn(x - (ti - tm) * fx, tm), n,
                                          "metric Theta(x, t)", where)
                Th_dot = (Tp - Tm) / dt_
        if metric is None:
            F = J
        else:
            A = Th @ J if Th_dot is None else Th_dot + Th @ J
            F = np.linalg.solve(Th.T, A.T).T      # A Theta^-1
        if not np.all(np.isfinite(F)):
            raise ValueError(f"{fname}: generalised Jacobian is not finite"
                             f"{where}")
        w, V = np.linalg.eigh(0.5 * (F + F.T))
        rates[i] = w[-1]
        v = V[:, -1]
        vecs[i] = v if v[np.argmax(np.abs(v))] >= 0 else -v
        scales[i] = np.max(np.abs(F))
    k = int(np.argmax(rates))
    method = dyn.jacobian_method(h_rel)
    return ContractionResult(
        rate=float(rates[k]), worst_point=X[k].copy(),
        worst_time=float(times[k]), eigenvector=vecs[k].copy(), rates=rates,
        times=np.asarray(times, dtype=float), npoints=N, sampled=sampled,
        source=source, metric=metric_text, jacobian_method=method,
        _scale=float(scales[k]))


# ---------------------------------------------------------------------------
# coupling_metric_condition and the PD example
# ---------------------------------------------------------------------------

def coupling_metric_condition(
    K: ArrayLike,
    metric: ArrayLike | None = None,
    *,
    tol: float = 1e-12,
) -> CouplingMetricResult:
    """Is a diffusion-like coupling gain symmetric PSD in the given metric?

    Wang & Slotine (remark after Theorem 1): contraction survives
    time-delayed diffusion-like coupling ``K (x_j(t - T) - x_i(t))`` only if
    the coupling gain is symmetric positive semi-definite *in the same
    metric* as the subsystems, i.e. if ``Kt = Theta K Theta^-1`` is.

    Parameters
    ----------
    K : array_like, shape (n, n)
        Coupling gain in the coordinates ``x`` of the subsystems.
    metric : array_like, shape (n, n), optional
        Constant invertible ``Theta`` in which the subsystems are
        contracting. Default: the identity.
    tol : float, default 1e-12
        Relative tolerance: symmetric if ``||(Kt - Kt^T)/2||_2 <= tol *
        max(1, ||Kt||_2)``, PSD if the smallest eigenvalue of
        ``(Kt + Kt^T)/2`` is ``>= -tol * max(1, ||Kt||_2)``.

    Returns
    -------
    CouplingMetricResult
        `transformed`, `symmetric`, `asymmetry`, `eigenvalues_sym`, `psd`,
        the property `holds`, and an `explanation`.

    Notes
    -----
    - Only constant metrics: for a state-dependent ``Theta(x, t)`` evaluate
      it at the states of interest and call this per matrix (a pointwise
      check, not a proof).
    - The condition is the paper's sufficient condition for the theorem's
      proof to go through; failing it does not prove that the delayed
      interconnection is unstable (for the PD example it is, for large
      enough delays, but that is shown by simulation, not by this test).
    - It checks the gain only: that the subsystems themselves are
      contracting in `metric` is :func:`contraction_rate`'s job.
    """
    Km = _real_array(K, "K")
    if Km.ndim != 2 or Km.shape[0] != Km.shape[1] or Km.size == 0:
        raise ValueError(f"K must be a non-empty square matrix (n, n), got "
                         f"shape {Km.shape}")
    _finite(Km, "K")
    n = Km.shape[0]
    tol = _real_scalar(tol, "tol")
    if tol < 0:
        raise ValueError(f"tol must be >= 0, got {tol}")
    if metric is None:
        Kt = Km.copy()
        metric_text = "Theta = I"
    else:
        if callable(metric):
            raise TypeError(
                "coupling_metric_condition: metric must be a constant "
                "matrix; for a state-dependent Theta(x, t) evaluate it at a "
                "point and pass the matrix")
        Th = _check_metric_matrix(metric, n, "metric", "")
        Kt = np.linalg.solve(Th.T, (Th @ Km).T).T
        metric_text = "Theta K Theta^-1 with Theta =\n" + _fmt_mat(Th)
    scale = max(1.0, float(np.linalg.norm(Kt, 2)))
    skew = 0.5 * (Kt - Kt.T)
    asym = float(np.linalg.norm(skew, 2))
    eig = np.linalg.eigvalsh(0.5 * (Kt + Kt.T))
    symmetric = asym <= tol * scale
    psd = bool(eig[0] >= -tol * scale)
    lines = [f"transformed coupling gain ({metric_text}):", _fmt_mat(Kt)]
    if symmetric:
        lines.append(f"symmetric: yes (||skew part||_2 = {asym:.3g})")
    else:
        lines.append(f"symmetric: NO -- ||(Kt - Kt^T)/2||_2 = {asym:.4g} "
                     f"> {tol:.3g} * {scale:.4g}")
    if psd:
        lines.append(f"positive semi-definite: yes (symmetric-part "
                     f"eigenvalues {_fmt_vec(eig)})")
    else:
        lines.append(f"positive semi-definite: NO -- symmetric-part "
                     f"eigenvalues {_fmt_vec(eig)}, smallest {eig[0]:.4g} "
                     "< 0")
    if symmetric and psd:
        lines.append("holds: the coupling is symmetric PSD in the "
                     "subsystems' metric, so contraction is preserved "
                     "through the time-delayed diffusion-like coupling "
                     "(Theorem 1).")
    else:
        failing = " and ".join(p for p, ok in (("symmetry", symmetric),
                                                ("positive semi-"
                                                 "definiteness", psd))
                               if not ok)
        lines.append(f"fails ({failing}): the theorem does not apply; "
                     "contraction need not survive the delays.")
    return CouplingMetricResult(
        transformed=Kt, symmetric=bool(symmetric), asymmetry=asym,
        eigenvalues_sym=eig, psd=psd, explanation="\n".join(lines), tol=tol)


def pd_coupling_gain(kd: float, kp: float, omega: float) -> np.ndarray:
    """Coupling gain of the paper's two-mass PD example in its (x, y) form.

    Two identical mass-spring-dampers ``x_i'' + b x_i' + omega^2 x_i`` coupled
    by delayed PD control ``kd (x_j'(t - T) - x_i') + kp (x_j(t - T) - x_i)``
    become, in the coordinates ``(x_i, y_i)``,

    ``[x_i', y_i'] = [omega y_i - b x_i, -omega x_i] + K ([x_j, y_j](t - T)
    - [x_i, y_i])``   with   ``K = [[kd, 0], [kp / omega, 0]]``.

    Parameters
    ----------
    kd : float
        Derivative (damping) coupling gain.
    kp : float
        Proportional (stiffness) coupling gain.
    omega : float
        Natural frequency, > 0.

    Returns
    -------
    ndarray, shape (2, 2)
        ``[[kd, 0], [kp / omega, 0]]``.

    Notes
    -----
    The coordinate change (Wang & Slotine Sec. 2.3, not spelled out there)
    is ``y_i = (x_i' + b x_i - kd (x_j(t - T_ji) - x_i(t))) / omega``: y is
    computed from x, x' and the *delayed partner position* (the D term is
    absorbed into y). Differentiating, ``y_i' = -omega x_i + (kp / omega)
    (x_j(t - T) - x_i)`` and ``x_i' = omega y_i - b x_i + kd (x_j(t - T) -
    x_i)``, which is the K above. With the simpler ``y = (x' + b x) /
    omega`` (the one of the paper's tau-form example) the gain would be
    ``[[0, 0], [(kp - b kd) / omega, kd]]`` instead, whose symmetric part is
    indefinite even for ``kp = 0`` -- the metric matters, which is the
    paper's point.

    In the paper's coordinates ``K`` is symmetric PSD iff ``kp = 0`` (and
    ``kd >= 0``); :func:`coupling_metric_condition` checks that. ``b``
    does not enter ``K``.
    """
    kd = _real_scalar(kd, "kd")
    kp = _real_scalar(kp, "kp")
    omega = _real_scalar(omega, "omega")
    if omega <= 0:
        raise ValueError(f"omega must be > 0 (natural frequency), got {omega}")
    return np.array([[kd, 0.0], [kp / omega, 0.0]])


# ---------------------------------------------------------------------------
# tau_form_condition
# ---------------------------------------------------------------------------

def tau_form_condition(
    sys_or_f: ct.InputOutputSystem | Callable[[float, np.ndarray], np.ndarray],
    G: ArrayLike,
    k: float,
    points: Points,
    *,
    jacobian: Callable[..., ArrayLike] | None = None,
    t: float | ArrayLike = 0.0,
    inputs: ArrayLike | None = None,
    params: dict | None = None,
    samples: int = _DEFAULT_SAMPLES,
    seed: Any = None,
) -> TauConditionResult:
    """Check the tau-form stabilisation condition ``G G^T > 2 k (df/dx)_s``.

    Wang & Slotine Sec. 2.4: with the tau-form wave variables (``v =
    -k tau``) the differential length satisfies ``V' = sum_i delta x_i^T
    (k J_i - G G^T / 2) delta x_i``, so even a non-contracting subsystem
    (a limit-cycle oscillator) makes the delayed interconnection contracting
    if ``G G^T - 2 k J_s`` is uniformly positive definite. This returns
    ``min over points of lambda_min(G G^T - 2 k J_s)``.

    Parameters
    ----------
    sys_or_f : InputOutputSystem or callable
        The subsystem ``f``, as in :func:`contraction_rate`.
    G : array_like, shape (n, p)
        The channel matrix ``G`` (rows = states, columns = channel
        dimension).
    k : float
        The channel constant ``k > 0`` of this subsystem (``k_21`` for
        ``f_1``).
    points : array_like, tuple or TimeResponseData
        As in :func:`contraction_rate`.
    jacobian, t, inputs, params, samples, seed
        As in :func:`contraction_rate`. The Jacobian defaults to central
        finite differences with the default step.

    Returns
    -------
    TauConditionResult
        `margin`, `worst_point`, `worst_time`, `eigenvector`, per-point
        `margins`, `npoints`, `sampled` and the property `holds`.

    Notes
    -----
    - Identity metric only, as in the paper's derivation.
    - One subsystem per call: the paper's condition is one inequality per
      subsystem, each with its own ``G_ij`` and ``k_ij``.
    - A pointwise check: the theorem needs the inequality *uniformly* (a
      positive lower bound), and a box is only sampled (see `sampled`).
      ``G G^T`` has rank at most p, so for ``p < n`` the condition needs
      ``J_s`` negative definite on the null space of ``G^T``.
    """
    fname = "tau_form_condition"
    dyn = _Dynamics(sys_or_f, inputs, params, jacobian, fname)
    Gm = _real_array(G, "G")
    if Gm.ndim != 2 or Gm.size == 0:
        raise ValueError(f"G must be a non-empty 2-D array (n states, p "
                         f"channels), got shape {Gm.shape}; use "
                         "G.reshape(-1, 1) for one channel")
    _finite(Gm, "G")
    kk = _real_scalar(k, "k")
    if kk <= 0:
        raise ValueError(f"k must be > 0 (the wave-variable channel "
                         f"constant), got {kk}")
    if dyn.n is not None and Gm.shape[0] != dyn.n:
        raise ValueError(f"G must have one row per state: {dyn.n} rows for "
                         f"system {dyn.name!r}, got shape {Gm.shape}")
    X, times, U, source, sampled = _parse_points(
        points, dyn.n, t, samples, seed, dyn, fname)
    n = dyn.n
    if Gm.shape[0] != n:
        raise ValueError(f"G must have one row per state ({n} rows, from "
                         f"the points), got shape {Gm.shape}")
    GGt = Gm @ Gm.T
    h_rel = _DEFAULT_FD_STEP
    N = X.shape[0]
    margins = np.empty(N)
    vecs = np.empty((N, n))
    for i in range(N):
        x, ti, u = X[i], float(times[i]), U[i]
        J = dyn.jac(ti, x, u, h_rel)
        M = GGt - kk * (J + J.T)
        w, V = np.linalg.eigh(0.5 * (M + M.T))
        margins[i] = w[0]
        v = V[:, 0]
        vecs[i] = v if v[np.argmax(np.abs(v))] >= 0 else -v
    j = int(np.argmin(margins))
    return TauConditionResult(
        margin=float(margins[j]), worst_point=X[j].copy(),
        worst_time=float(times[j]), eigenvector=vecs[j].copy(),
        margins=margins, times=np.asarray(times, dtype=float), npoints=N,
        sampled=sampled, k=kk, ggt=GGt, source=source,
        jacobian_method=dyn.jacobian_method(h_rel))
