"""The automatic horizon of the time responses: simulate until settled.

`HorizonMonitor` watches a `simulate` run step by step (its ``monitor``)
and ends it once the response has settled to its final value (known from
the DC gain, or found from the response), has grown without bound, keeps
oscillating, or has spent its budget (`Settling` decides which).
`DenseRecord` keeps the run's dense output: the outputs and states at five
nodes of every step, i.e. the quartic of the integrator's continuous
extension, which puts the response on any grid afterwards.  `grid_count`
chooses the number of output points from it (and `step_info` its
figures from its ``fine`` samples).  `zero_delay_gain` gives the final value without roots (the
DC gain with the delays at zero), `run_to_horizon` (continuous time) and
`discrete_to_horizon` run a response's traces on one shared horizon, and
`auto_runs` says, with a warning, when that horizon is not a settled
response.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import control as ct

from .delayed import NODE_TO_COEF, NODES
from .evaluator import core_evaluator
from .simulate import _detect_neutral, simulate

__all__: list[str] = []          # internal to the time responses

#: the response has settled once within this fraction of its largest
#: deviation from the final value (about e^-7, python-control's decay)
REL_BAND = 1e-3
#: ... and has stayed there for this fraction of the time it took
#: (and at least for the longest delay)
DWELL = 0.25
#: an unstable response: grown this many times over the second half of
#: the time since it first moved (and twice as much as over the quarter
#: before)
GROWTH = 100.0
#: a sustained oscillation: this many swings in the second half, with an
#: amplitude at least this fraction of the first half's
SWINGS, KEEP = 10, 0.9
#: the growth, oscillation and stillness tests run when the time has grown
#: by this factor since they last ran (the band is watched at every step)
CHECK_EVERY = 1.25
#: a response that never moves is shown over this long (python-control's
#: horizon of a static system)
STILL = 5.0
#: a record drops its states past this many stored values (memory)
MAX_VALUES = 20_000_000
#: the budget of the automatic horizon: steps and seconds
MAX_STEPS, MAX_SECONDS = 20_000, 30.0
#: number of output intervals: from the curvature, linear interpolation
#: between points within this fraction of the range, clipped
GRID_TOL, N_MIN, N_MAX = 1e-3, 100, 5000
#: the dense output is sampled this finely per step for step figures
FINE = 32


class DenseRecord:
    """The dense output of one run: per step [a, b], the outputs and
    states at the nodes theta = 0, 1/4, 1/2, 3/4, 1 (right limits at a).

    Parameters
    ----------
    nx, ny : int
        Numbers of states and outputs.
    keep_states : bool
        Whether the states are kept (False: `evaluate` returns no states).
    """

    def __init__(self, nx: int, ny: int, keep_states: bool = True):
        self.nx, self.ny, self.keep_states = nx, ny, keep_states
        self._a: list[float] = []
        self._b: list[float] = []
        self._y: list[np.ndarray] = []
        self._x: list[np.ndarray] = []
        self._done = None

    def add(self, a: float, b: float, xs: np.ndarray, ys: np.ndarray):
        self._a.append(a)
        self._b.append(b)
        self._y.append(ys)
        if self.keep_states:
            self._x.append(xs)
        self._done = None

    def rows(self, sel: slice) -> "DenseRecord":
        """The record of the outputs `sel` alone (no states)."""
        sub = DenseRecord(0, len(range(self.ny)[sel]), keep_states=False)
        sub._a, sub._b = self._a, self._b
        sub._y = [y[sel] for y in self._y]
        return sub

    def drop_states(self):
        """Stop keeping the states (memory); `evaluate` gives none."""
        self.keep_states = False
        self._x = []
        self._done = None

    def __len__(self):
        return len(self._a)

    @property
    def t_end(self) -> float:
        return self._b[-1] if self._b else np.nan

    def _arrays(self):
        if self._done is None:
            a, b = np.array(self._a), np.array(self._b)
            Yc = np.stack(self._y) @ NODE_TO_COEF if self._y else \
                np.empty((0, self.ny, 5))
            Xc = np.stack(self._x) @ NODE_TO_COEF if self._x else None
            self._done = (a, b, Yc, Xc)
        return self._done

    def evaluate(self, times: np.ndarray):
        """(states (nx, m) or None, outputs (ny, m)) at `times` within the
        record (right limits at the step boundaries)."""
        a, b, Yc, Xc = self._arrays()
        times = np.asarray(times, dtype=float)
        k = np.clip(np.searchsorted(a, times, side="right") - 1, 0,
                    a.size - 1)
        th = np.clip((times - a[k]) / (b[k] - a[k]), 0.0, 1.0)
        pw = th[:, None] ** np.arange(5)
        Y = np.einsum("mj,mij->im", pw, Yc[k])
        X = None if Xc is None else np.einsum("mj,mij->im", pw, Xc[k])
        return X, Y

    def fine(self, per_step: int = FINE):
        """(t, y (ny, m)): the dense output sampled `per_step` times per
        step (both ends of every step: the times repeat at boundaries)."""
        a, b, Yc, _ = self._arrays()
        th = np.linspace(0.0, 1.0, per_step + 1)
        pw = th[:, None] ** np.arange(5)                 # (q, 5)
        t = (a[:, None] + (b - a)[:, None] * th).reshape(-1)
        y = np.einsum("qj,kij->ikq", pw, Yc).reshape(self.ny, -1)
        return t, y

    def curvature(self):
        """Per output, the largest |y''| over the steps."""
        a, b, Yc, _ = self._arrays()
        h2 = ((b - a) ** 2)[:, None]
        d2 = [np.abs(2 * Yc[..., 2] + 6 * Yc[..., 3] * th
                     + 12 * Yc[..., 4] * th ** 2) / h2
              for th in (0.0, 0.5, 1.0)]
        return np.max(np.stack(d2), axis=(0, 1))


def grid_count(records, t_end: float, t0: float = 0.0) -> int:
    """Number of equally spaced points on [t0, t_end] between which
    linear interpolation is within ``GRID_TOL`` of each output's range
    (from the records' largest curvature): a round number of intervals
    (1, 2, 2.5 or 5 times a power of ten), from 100 to 5000."""
    need = 0.0
    for rec in records:
        if not len(rec):
            continue
        _, y = rec.fine(4)
        rng = np.ptp(y, axis=1) if y.size else np.zeros(0)
        curv = rec.curvature()
        big = np.max(np.abs(y), axis=1) if y.size else np.zeros(0)
        ok = (rng > 1e-9 * (1 + big)) & np.isfinite(curv) & \
            np.isfinite(rng)
        if np.any(ok):
            # |error| <= dt^2 / 8 max|y''| <= GRID_TOL * range
            dt = np.sqrt(8 * GRID_TOL * rng[ok] / np.maximum(curv[ok],
                                                              1e-300))
            need = max(need, float((t_end - t0) / dt.min()))
    if not np.isfinite(need) or need >= N_MAX:
        return N_MAX + 1
    for n in _ROUND_COUNTS:
        if n >= need:
            return n + 1
    return N_MAX + 1


#: the numbers of intervals `grid_count` chooses from
_ROUND_COUNTS = (100, 200, 250, 500, 1000, 2000, 2500, 5000)


class Settling:
    """Whether a response (rows of outputs) has settled, grows without
    bound or keeps oscillating, from its values at increasing times.

    Parameters
    ----------
    t0 : float
        Start of the response.
    final : ndarray (ny,)
        Final value per row, NaN where unknown (then the response itself
        says when it has stopped moving).
    ramp : bool
        The system has a characteristic root at 0 (an integrator): a row
        of unknown final value may also settle to a ramp (constant slope).
    dwell : float
        At least this long in the band (the longest delay: a signal on its
        way through a line cannot be missed).
    start : float
        No decision before t0 + start (twice the dead time).
    floor : ndarray (ny,)
        The smallest band (the integration's own error).
    rel : float
        The band, as a fraction of the row's largest deviation.
    """

    def __init__(self, t0, final, *, ramp=False, dwell=0.0, start=0.0,
                 floor=None, rel=REL_BAND):
        self.t0 = float(t0)
        self.final = np.asarray(final, dtype=float)
        self.ny = self.final.size
        self.known = np.isfinite(self.final)
        self.ramp, self.dwell, self.start = bool(ramp), dwell, start
        self.rel = rel
        self.floor = np.zeros(self.ny) if floor is None else floor
        self.scale = None
        self.last_out = np.full(self.ny, self.t0)
        self._t: list[np.ndarray] = []
        self._s: list[np.ndarray] = []
        self._d: list[np.ndarray] = []
        self._check_at = self.t0
        self.status = "pending"
        self.detail = ""
        #: per row: 'settled', 'ramp' (a constant slope), 'oscillating' or
        #: 'pending', at the last check
        self.kinds = ["pending"] * self.ny

    # -- feeding -----------------------------------------------------------
    def feed(self, t: np.ndarray, s: np.ndarray, ds=None) -> str | None:
        """Values s (ny, m) at times t (m,) (and slopes ds for a ramp
        test); returns 'settled', 'unstable', 'oscillating' or None."""
        self._t.append(t)
        self._s.append(s)
        if self.ramp:
            self._d.append(ds)
        if self.scale is None:
            self.scale = np.where(self.known, np.abs(self.final - s[:, 0]),
                                  0.0)
            self._kidx = np.flatnonzero(self.known)
            self._all_known = bool(self.known.all())
        kx = self._kidx
        tn = float(t[-1])
        if kx.size:
            # a row outside its band anywhere in these values was outside
            # at their last time (late by at most one step: never early)
            dev = np.abs(s[kx] - self.final[kx, None]).max(axis=1)
            sc = np.maximum(self.scale[kx], dev)
            self.scale[kx] = sc
            out = dev > np.maximum(self.rel * sc, self.floor[kx])
            if out.any():
                self.last_out[kx[out]] = tn
        if tn - self.t0 < self.start:
            return None
        if tn - self.t0 < CHECK_EVERY * (self._check_at - self.t0) and \
                not (self._all_known and self._known_settled(tn)):
            return None
        self._check_at = tn
        return self._check(tn)

    def _wait(self, i, tn):
        """Whether known row i has stayed in its band long enough (a row
        that never moved: for `STILL` time units)."""
        if self.scale[i] <= self.floor[i]:
            return tn - self.t0 >= STILL
        wait = max(self.dwell, DWELL * (self.last_out[i] - self.t0))
        return tn - self.last_out[i] >= wait

    def never_moved(self) -> bool:
        """Whether no row has left its start (beyond the floor)."""
        if not self._t:
            return True
        s = np.concatenate(self._s, axis=1)
        return bool(np.all(np.ptp(s, axis=1) <= self.floor))

    def _known_settled(self, tn):
        return bool(np.all(self.known)) and all(
            self._wait(i, tn) for i in range(self.ny))

    # -- the periodic check -------------------------------------------------
    def _check(self, tn):
        t = np.concatenate(self._t)
        s = np.concatenate(self._s, axis=1)
        self._t, self._s = [t], [s]
        if self.ramp:
            d = np.concatenate(self._d, axis=1)
            self._d = [d]
        state = []
        for i in range(self.ny):
            if self._grows(t, s[i], i):
                self.status = "unstable"
                return self.status
        for i in range(self.ny):
            if self.known[i]:
                ok = self._wait(i, tn)
            elif self._still(t, s[i], self.floor[i]):
                ok = True
            elif self.ramp and self._still(t, d[i], 0.0, ramp=True):
                state.append("ramp")
                continue
            else:
                ok = False
            state.append("settled" if ok else "oscillating"
                         if self._oscillates(t, s[i], i) else "pending")
        self.kinds = state
        if all(x in ("settled", "ramp") for x in state):
            self.status = "settled"
        elif all(x != "pending" for x in state):
            self.status = "oscillating"
        else:
            return None
        return self.status

    def _ref(self, s, i):
        return self.final[i] if self.known[i] else s[0]

    def _moved(self, t, s, i):
        """Index of the first time the row left its start (or None)."""
        dev = np.abs(s - self._ref(s, i))
        j = np.flatnonzero(dev > max(self.floor[i], 1e-300))
        return (None, dev) if j.size == 0 else (j[0], dev)

    def _grows(self, t, s, i):
        j, dev = self._moved(t, s, i)
        if j is None or t[-1] - t[j] <= self.dwell:
            return False
        env = np.maximum.accumulate(dev)
        mid = np.searchsorted(t, 0.5 * (t[j] + t[-1]))
        qrt = np.searchsorted(t, 0.75 * t[j] + 0.25 * t[-1])
        if env[qrt] <= self.floor[i]:
            return False
        # exponential growth: the second half grows by GROWTH, and by far
        # more than the second quarter (the start of a chain of lags,
        # ~ t^k, grows by the same 2^k in both)
        r_half, r_qrt = env[-1] / env[mid], env[mid] / env[qrt]
        if r_half >= GROWTH and r_half >= 2 * r_qrt:
            self.detail = (f"it grew {env[-1] / env[mid]:.3g}-fold from "
                           f"t = {t[mid]:.4g} to t = {t[-1]:.4g}")
            return True
        return False

    def _still(self, t, s, floor, ramp=False):
        """The row has stopped moving: its variation over the last stretch
        (at least the dwell, and DWELL of the time so far) is within the
        band of its range so far."""
        w = max(self.dwell, DWELL / (1 + DWELL) * (t[-1] - self.t0))
        win = s[t >= t[-1] - w]
        rng = np.ptp(s)
        if ramp:
            if not np.any(np.abs(win) > 0):
                return False
            # a constant slope: steady against its own size (a slope
            # decaying to zero is small against its range so far, but
            # not constant: a response still settling)
            rng = float(np.max(np.abs(win)))
        if rng <= floor and t[-1] - self.t0 < STILL:
            return False                # never moved: no time scale yet
        return bool(np.ptp(win) <= max(self.rel * rng, floor))

    def _oscillates(self, t, s, i):
        j, _ = self._moved(t, s, i)
        if j is None:
            return False
        mid = np.searchsorted(t, 0.5 * (t[j] + t[-1]))
        first, second = s[j:mid], s[mid:]
        if first.size < 2 or second.size < 2:
            return False
        c = 0.5 * (second.max() + second.min())
        a1, a2 = np.max(np.abs(first - c)), np.max(np.abs(second - c))
        sgn = np.sign(second - c)
        sgn = sgn[sgn != 0]
        swings = int(np.count_nonzero(np.diff(sgn)))
        if swings >= SWINGS and a2 >= KEEP * a1 and a2 > self.floor[i]:
            self.detail = (f"it oscillates with an amplitude {a2:.3g} over "
                           f"[{t[mid]:.4g}, {t[-1]:.4g}] ({swings} swings), "
                           f"{a2 / a1:.2f} of the half before")
            return True
        return False


class HorizonMonitor:
    """`simulate`'s ``monitor`` for the automatic horizon: records the
    dense output (`DenseRecord`) and ends the run when `Settling` decides,
    or when the budget (steps, seconds) is spent.

    Parameters
    ----------
    record : DenseRecord
    settling : Settling or None
        None: only record (a given final time).
    t_min : float
        Not before this time (an earlier trace's horizon).
    output_rows : ndarray, optional
        The rows of the outputs to watch (default all).
    max_steps, max_seconds : optional
        The budget.
    max_values : int
        States are dropped from the record past this many stored values.
    """

    def __init__(self, record: DenseRecord, settling: Settling | None, *,
                 t_min=-np.inf, max_steps=None, max_seconds=None,
                 max_values=None):
        self.record, self.settling = record, settling
        self.t_min = t_min
        self.max_steps = MAX_STEPS if max_steps is None else max_steps
        self.max_seconds = MAX_SECONDS if max_seconds is None else \
            max_seconds
        self.max_values = MAX_VALUES if max_values is None else max_values
        self.nsteps = 0
        self.reason = None
        self._start = time.perf_counter()

    def __call__(self, t, t_new, values):
        tp = t + (t_new - t) * NODES
        tp[-1] = t_new
        xs, ys = values(tp)
        rec = self.record
        if rec.keep_states and len(rec) * 5 * (rec.nx + rec.ny) > \
                self.max_values:
            rec.drop_states()
        rec.add(t, t_new, xs, ys)
        self.nsteps += 1
        st = self.settling
        if st is None:
            return None
        ds = None
        if st.ramp:
            c = ys @ NODE_TO_COEF
            ds = (c[:, 1:] @ (np.arange(1, 5)[:, None] * NODES ** np.arange(
                4)[:, None])) / (t_new - t)
        status = st.feed(tp, ys, ds)
        if status is not None and t_new >= self.t_min:
            self.reason = status
            return f"automatic horizon: {status} at t = {t_new:.6g}"
        if self.nsteps >= self.max_steps or \
                time.perf_counter() - self._start > self.max_seconds:
            self.reason = "budget"
            what = (f"{self.max_steps} steps" if self.nsteps >=
                    self.max_steps else f"{self.max_seconds:g} s")
            return f"automatic horizon: budget of {what} spent at t = " \
                   f"{t_new:.6g}"
        return None


# --------------------------------------------------------------------------
# the final value, without roots
# --------------------------------------------------------------------------
#: the DC gain is solved for densely up to this many states
_DC_MAX_STATES = 500


def zero_delay_gain(sys):
    """(G0 (ny, nu), root_at_zero) of a delayed system with a linear core:
    the steady-state gain of the LFT with its delays set to zero, exact for
    the DC gain (e^{-0 tau} = 1, z^{-d} = 1 at z = 1).  G0 is NaN where
    it is unknown: a non-linear core, timing laws, an ill-posed loop at
    zero delay, more than 500 states, or a characteristic root at s = 0
    (z = 1: an integrator; then `root_at_zero` is True)."""
    ny, nu = sys.noutputs, sys.ninputs
    unknown = np.full((ny, nu), np.nan)
    core = sys.core
    if not isinstance(core, ct.StateSpace) or \
            getattr(sys, "timing", None) is not None:
        return unknown, True
    n = sys.nstates
    if n > _DC_MAX_STATES:
        return unknown, True
    A, B, C, D = (np.asarray(m, dtype=float) for m in
                  (core.A, core.B, core.C, core.D))
    B1, B2, C1, C2 = B[:, :nu], B[:, nu:], C[:ny], C[ny:]
    D11, D12, D21, D22 = D[:ny, :nu], D[:ny, nu:], D[ny:, :nu], D[ny:, nu:]
    m = D22.shape[0]
    M = np.eye(m) - D22
    if m and np.linalg.cond(M) > 1e12:
        return unknown, False
    Mi_C2 = np.linalg.solve(M, C2) if m else np.zeros((0, n))
    Mi_D21 = np.linalg.solve(M, D21) if m else np.zeros((0, nu))
    A0 = A + B2 @ Mi_C2
    B0 = B1 + B2 @ Mi_D21
    C0 = C1 + D12 @ Mi_C2
    D0 = D11 + D12 @ Mi_D21
    if n == 0:
        return D0, False
    K = A0 - np.eye(n) if sys.isdtime(strict=True) else A0
    sv = np.linalg.svd(K, compute_uv=False)
    if sv[-1] <= 1e-10 * max(sv[0], 1e-300):
        return unknown, True
    X = np.linalg.solve(K, B0)
    G = D0 - C0 @ X
    return np.where(np.isfinite(G), G, np.nan), False


# --------------------------------------------------------------------------
# runs on a shared horizon
# --------------------------------------------------------------------------
class Run:
    """One trace of a response: `simulate` keywords, the trace's jump time
    (`shift`: an impulse leaving a delay line), its final values (ny,)
    (NaN: unknown) and whether it may settle to a ramp."""

    def __init__(self, kwargs, final, ramp=False, shift=0.0):
        self.kwargs, self.final, self.ramp = kwargs, final, ramp
        self.shift = float(shift)
        self.record = None
        self.success, self.message, self.reason = True, "", None
        self.detail = ""
        self.kinds = None           # per output, from `Settling.kinds`
        self.still = False          # the response never moved


class Horizon:
    """The outcome of `run_to_horizon`: the grid ``t`` and, per run, its
    outputs (ny, N) and states (nx, N) on it (NaN where not computed)."""

    def __init__(self, t, Y, X, runs, note):
        self.t, self.Y, self.X, self.runs, self.note = t, Y, X, runs, note


def run_to_horizon(sys, runs, final_time, num, func, *, rtol,
                   atol, rel=REL_BAND, neutral=False):
    """Simulate each run with a `HorizonMonitor` until its response has
    settled (or the budget is spent), on one horizon for all runs (runs
    that stopped earlier are extended), or to `final_time` if given; the
    grid has `num` points, or as many as `grid_count` asks."""
    timing = getattr(sys, "timing", None)
    tau = np.asarray(sys.delays, dtype=float)
    if timing is not None:
        tlaw = sys.with_delays(sys.delays)     # the laws' bounds
        tau = np.asarray(tlaw.delays, dtype=float)
    tmax, tmin, dead = horizon_delays(tau)
    t_min = -np.inf
    tol = dict(rtol=rtol, atol=atol)
    for r in runs:
        if final_time is not None:
            _monitored(sys, r, final_time - r.shift, None, tol)
            continue
        cap = 100.0 * max(tmax, 1e-300) if timing is not None else \
            1e9 * max(1.0, tmax)
        if neutral:
            cap = min(cap, 0.99 * MAX_STEPS * tmin)
        while True:
            st = run_settling(r, tmax, dead, rtol, atol, rel)
            _monitored(sys, r, cap, st, tol, t_min - r.shift)
            if r.reason is None and r.success and timing is not None \
                    and cap < 1e4 * tmax:
                cap *= 4                # the laws are drawn on [0, cap]
                continue
            break
        t_min = max(t_min, r.shift + r.record.t_end)
    return horizon_grid(sys, runs, final_time, num, tol)


def horizon_delays(tau):
    """(longest, shortest delay, dead time) of the delays `tau` for the
    automatic horizon (the dead time: their sum, at most 5 times the
    longest)."""
    tmax = float(tau.max()) if tau.size else 0.0
    tmin = float(tau.min()) if tau.size else np.inf
    dead = float(min(tau.sum(), 5 * tmax)) if tau.size else 0.0
    return tmax, tmin, dead


def run_settling(r, tmax, dead, rtol, atol, rel):
    """The `Settling` that watches run r: in the band for at least the
    longest delay, no decision before twice the dead time, the band no
    narrower than 10 times the integration's tolerance."""
    floor = 10 * (atol + rtol * np.where(np.isfinite(r.final),
                                         np.abs(r.final), 1.0))
    return Settling(0.0, r.final, ramp=r.ramp, dwell=tmax,
                    start=2 * dead - r.shift, floor=floor, rel=rel)


def horizon_grid(sys, runs, final_time, num, tol):
    """The shared horizon of runs that have their records (a given
    `final_time`, else where the last stopped; runs that stopped earlier
    extended to it) and the grid of `num` points (or `grid_count`'s) with
    every run's outputs and states on it."""
    T_f = final_time if final_time is not None else max(
        r.shift + r.record.t_end for r in runs)
    if final_time is None and all(r.still for r in runs):
        # nothing moved (after its jump): no time scale
        T_f = min(T_f, max(r.shift for r in runs) + STILL)
    for r in runs:
        if r.success and r.shift + r.record.t_end < T_f * (1 - 1e-12):
            # extended to the shared horizon: what it was found to do stays
            keep = r.reason, r.detail, r.kinds
            _monitored(sys, r, T_f - r.shift, None, tol)
            r.reason, r.detail, r.kinds = keep
    N = num if num is not None else grid_count(
        [r.record for r in runs], T_f)
    t = np.linspace(0.0, T_f, N)
    Ys, Xs, note = [], [], ""
    for r in runs:
        s = t - r.shift
        rec = r.record
        ny, nx = rec.ny, rec.nx
        Y, X = np.zeros((ny, N)), np.zeros((nx, N))
        on = s >= -1e-12 * max(1.0, T_f)
        if r.shift > 0:
            Y[:, ~on], X[:, ~on] = 0.0, 0.0
        have = on & (s <= rec.t_end * (1 + 1e-12))
        Y[:, on & ~have], X[:, on & ~have] = np.nan, np.nan
        if len(rec) and np.any(have):
            x, y = rec.evaluate(np.maximum(s[have], 0.0))
            Y[:, have] = y
            if x is None:
                X[:, have] = np.nan
                note = "states not kept (too many to record): NaN"
            else:
                X[:, have] = x
        Ys.append(Y)
        Xs.append(X)
    return Horizon(t, Ys, Xs, runs, note)


def _monitored(sys, r, t_end, settling, tol, t_min=-np.inf):
    rec = DenseRecord(sys.nstates, sys.noutputs)
    if t_end <= 0:
        # the trace's jump comes after the horizon: nothing to simulate
        r.record, r.reason = rec, None
        rec.add(0.0, 1e-300, np.zeros((rec.nx, 5)), np.zeros((rec.ny, 5)))
        return
    mon = HorizonMonitor(rec, settling, t_min=t_min)
    res = simulate(sys, [0.0, t_end], monitor=mon, **r.kwargs, **tol)
    r.record, r.success, r.message = rec, bool(res.success), res.message
    r.reason = mon.reason
    r.detail = settling.detail if settling is not None else ""
    if settling is not None:
        r.kinds = list(settling.kinds)
        r.still = settling.never_moved()
    if not len(rec):
        # nothing recorded (a failure in the first step): t = 0 only
        rec.add(0.0, 0.0 + 1e-300, np.zeros((rec.nx, 5)),
                np.full((rec.ny, 5), np.nan))


def discrete_to_horizon(sys, runs, final_time, h, rel=REL_BAND):
    """The discrete-time counterpart: whole samples, simulated in chunks
    (4 times longer each) until every run has settled, or to
    `final_time`; at least 20 samples."""
    tau = np.asarray(sys.delays, dtype=float) * h
    tmax = float(tau.max()) if tau.size else 0.0
    dead = float(min(tau.sum(), 5 * tmax)) if tau.size else 0.0
    if final_time is not None:
        n = int(np.ceil(final_time / h - 1e-9)) + 1
    else:
        n = max(64, 4 * int(np.ceil((2 * dead + tmax) / h)))
    while True:
        t = h * np.arange(n)
        res = [simulate(sys, t, **r.kwargs) for r in runs]
        if final_time is not None:
            k_end = n - 1
            break
        stops = []
        for r, rs in zip(runs, res):
            st = Settling(0.0, r.final, dwell=tmax, start=2 * dead,
                          floor=np.full(r.final.size, 1e-12), rel=rel)
            y = np.asarray(rs.outputs, float).reshape(sys.noutputs, -1)
            k = None
            for j in range(y.shape[1]):
                if st.feed(t[j:j + 1], y[:, j:j + 1]) is not None:
                    k = j
                    r.reason, r.detail = st.status, st.detail
                    break
            stops.append(k if rs.success else y.shape[1] - 1)
        if all(k is not None for k in stops) or n >= MAX_STEPS * 5:
            if any(k is None for k in stops):
                for r, k in zip(runs, stops):
                    if k is None:
                        r.reason = "budget"
            k_end = max(19, max(k for k in stops if k is not None)
                        if any(k is not None for k in stops) else n - 1)
            k_end = min(k_end, n - 1)
            break
        n *= 4
    m = k_end + 1
    t = t[:m]
    Ys, Xs = [], []
    for r, rs in zip(runs, res):
        y = np.asarray(rs.outputs, float).reshape(sys.noutputs, -1)
        x = np.asarray(rs.states, float).reshape(sys.nstates, -1)
        Y = np.full((sys.noutputs, m), np.nan)
        X = np.full((sys.nstates, m), np.nan)
        Y[:, :min(m, y.shape[1])] = y[:, :m]
        X[:, :min(m, x.shape[1])] = x[:, :m]
        r.success, r.message = bool(rs.success), rs.message
        Ys.append(Y)
        Xs.append(X)
    return Horizon(t, Ys, Xs, runs, "")


def final_values(sys, kind):
    """(final values (ny, nu) or per kind, root at zero) without roots:
    the step's is the zero-delay DC gain; impulse and initial responses
    end at 0 unless the system has a root at 0."""
    G0, root0 = zero_delay_gain(sys)
    if kind == "step":
        return G0, root0
    final = np.full(sys.noutputs, np.nan if root0 else 0.0)
    return final, root0


def _is_neutral(sys, params):
    """Whether the channel entries depend on the delayed values (as
    `simulate` finds it): such runs keep steps within the smallest delay,
    so their cap is MAX_STEPS of them."""
    if not sys.nchannels:
        return False
    if isinstance(sys.core, ct.StateSpace):
        D = np.asarray(sys.core.D)
        return bool(np.any(D[sys.noutputs:, sys.ninputs:] != 0))
    _, out = core_evaluator(sys.core, params)
    return _detect_neutral(sys, out, 0.0, np.zeros(sys.nstates),
                           sys.ninputs)


def auto_runs(sys, runs, spec, func, *, rtol, atol, rel=REL_BAND):
    """Run the traces on the automatic (or given-final-time) horizon and
    say, with a warning, when it is not a settled response."""
    rtol = 1e-6 if rtol is None else rtol
    atol = 1e-9 if atol is None else atol
    if sys.isdtime(strict=True):
        h = 1.0 if sys.dt is True else float(sys.dt)
        final = spec.final
        if spec.num is not None:
            if final is not None:
                raise ValueError(
                    f"{func}: in discrete time the points are the samples: "
                    "give the final time or timepts_num, not both")
            final = (spec.num - 1) * h          # exactly that many samples
        res = discrete_to_horizon(sys, runs, final, h, rel=rel)
        given = final is not None
    else:
        neutral = _is_neutral(sys, runs[0].kwargs.get("params"))
        given = spec.final is not None
        res = run_to_horizon(sys, runs, spec.final, spec.num, func,
                             rtol=rtol, atol=atol, rel=rel,
                             neutral=bool(neutral))
    said, notes = horizon_notes(sys, runs, float(res.t[-1]), given, func)
    for text, category in said:
        warnings.warn(text, category, stacklevel=4)
    if res.note:
        notes.append(res.note)
    res.success = all(r.success for r in runs)
    res.message = "; ".join(notes) or None
    return res


def horizon_notes(sys, runs, T_f, given, func):
    """(warnings [(text, category)], notes) of runs on a horizon T_f:
    the runs that stopped, and (not `given`) whether the response
    settled."""
    notes, said = [], []
    for r in runs:
        if not r.success:
            said.append((f"{func}: the simulation of '{sys.name}' stopped "
                         f"at t = {r.record.t_end if r.record else T_f:g} "
                         f"({r.message}); the rest of the response is NaN "
                         "(give a shorter timepts)", RuntimeWarning))
            notes.append(r.message)
    if not given:
        why = {r.reason for r in runs if r.success}
        if "unstable" in why:
            detail = next(r.detail for r in runs if r.reason == "unstable")
            msg = (f"the response of '{sys.name}' grows without bound "
                   f"(unstable: {detail}); shown up to T = {T_f:.4g}; pass "
                   "timepts (or T) for another horizon")
        elif "oscillating" in why:
            detail = next(r.detail for r in runs
                          if r.reason == "oscillating")
            msg = (f"the response of '{sys.name}' did not settle ({detail})"
                   f"; shown up to T = {T_f:.4g}; pass timepts (or T) for a "
                   "longer horizon")
        elif why - {"settled"}:
            msg = (f"the response of '{sys.name}' did not settle within T = "
                   f"{T_f:.4g} (the automatic horizon's budget); pass "
                   "timepts (or T), a final time, for a longer horizon")
        else:
            msg = ""
        if msg:
            said.append((f"{func}: {msg}", UserWarning))
            notes.append(msg)
        else:
            notes.append(f"automatic horizon: settled by T = {T_f:.4g}")
    return said, notes
