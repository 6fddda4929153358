"""Linear members each on their own steps, all advanced together.

A shared step pays for every member's breakpoints (the derivative jumps at
t0 + sums of delays that each member's run lands on): N members with
distinct delays are about 5 N landings.  The members of one linear diagram
are independent, so here each member keeps its own time, step length,
error control, breakpoints and delay lines, and one vectorised
Dormand-Prince 5(4) iteration advances all the members still running, each
by its own step, accepted or rejected on its own error.  The number of
iterations follows the member that needs the most steps, not the sum of
all members' breakpoints.

Each member is integrated as its own `simulate` run would be: the same
tableau and continuous extension (`wavecontrol.sim.dopri`), the same error
norm (the largest scaled error over its states), the same first step and
step-size controller (`wavecontrol.sim.control`), the same breakpoints
(`wavecontrol.sim.breakpoints.propagate_breakpoints`, level 5) landed by
the same rule, and a step longer than its smallest delay reads the values
inside itself, iterated as the single run does.  So each member takes its
single run's steps (up to rounding, which the step-size control may let
drift by about 1e-6 relative over a run).  Its delay lines are the quartic
pieces z = Cz x + Dzu u of its states' continuous extension, as the single
run's (the quartic through z at five nodes of that extension is the same
polynomial for a linear z).

The iteration inside a step uses that the stages are affine in the reads:
the map of a step's reads to its own piece read again is built once per
step from the member's Markov parameters Cz A^j Bw and the stage
recursion run on polynomial coefficients (`_read_polynomials`,
`_read_map`), and the rounds of all members are taken together in blocks
(`_rounds`), each member stopping at its single run's round.  The arrays
of the iteration are member-last (numpy's reductions and products over
short trailing axes cost more than the arithmetic); the samples of the
responses are taken in passes over the pieces of several steps.

Scope (`eligible` says why not): continuous-time members with linear
cores of equal sizes, constant delays, no direct feedthrough from the
delayed values into the channel entries (retarded, D22 = 0), constant
inputs and a constant state history.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..core.arrays import real_array
from ..sim.breakpoints import LAND_WITHIN, REACHED, propagate_breakpoints
from ..sim.control import (FAC_MAX, FAC_MIN, INSIDE_FROM, ITERATION_BACKOFF,
                           ITERATION_RELAX, SHRINK_FAILED,
                           SHRINK_NOT_FINITE, initial_steps)
from ..sim.dopri import DormandPrince54 as _DP
from .own_iteration import (_C_MOVE, _JP, _dopri, _read_map, _rounds,
                            _row_max, powers)

__all__: list[str] = []

#: the options of `simulate` the own-steps path honours
OPTIONS = frozenset({"rtol", "atol", "max_step", "max_steps", "max_abs",
                     "max_breakpoints"})
#: members whose explicit steps would be held by stability (h |lambda| <=
#: `DormandPrince54.STIFF_HLAMBDA`) to more than this many over the run
#: are left to the shared step (stiff: its 'auto' method goes implicit)
STIFF_STEPS = 2000
#: the working members are gathered again when fewer than this fraction
#: of them are still running
REGATHER = 0.7
#: whether the pieces no read can reach are dropped when the pool of the
#: delay lines is full (off: every piece kept, for inspection)
COMPACT = True
#: the stage abscissae where the delay lines are read (stage 1 at c = 0,
#: stages 2..7 at `DormandPrince54.nodes`; stage 7 shares stage 6's read)
_NODES = np.concatenate([[0.0], _DP.nodes])
#: a landing step may exceed the smallest delay by this (relative): its
#: last read extrapolates the last stored piece by that much
_OVER_DELAY = 1e-9
#: the index times of the reads at the nodes: moved by this times the step
#: to pick the side of a piece boundary (the single run's convention)
_SIDE = (0.5 - _NODES) * 1e-9
#: the deferred samples are taken when this many pieces wait (in one
#: pass: a pass over more than fit in the caches is slower)
SAMPLE_EVERY = 4096
#: the powers of the monitor's nodes (theta = 0, 1/4, ..., 1)
_NODE_POWERS = np.linspace(0.0, 1.0, 5)[:, None] ** np.arange(5)
#: steps this short (relative to the time) are an underflow
_FLOOR = 10 * np.finfo(float).eps


def _constant(value, nu):
    """The constant input vector of `value` (a scalar or one finite real
    value per input, as `simulate` takes them), or None for anything else:
    inputs varying in time, and inputs `simulate` refuses (not real, not
    finite, of another shape), which the shared step then reports with
    its own messages."""
    if value is None or callable(value):
        return None
    try:
        v = real_array(value, "inputs")
    except TypeError:
        return None
    if v.ndim == 0:
        v = np.full(nu, float(v))
    elif v.ndim != 1 or v.size != nu:
        return None
    return v if np.all(np.isfinite(v)) else None


def eligible(systems, mats, inputs, span, options) -> str:
    """'' when the own-steps path can run these members with these
    constant `inputs` over `span`, else why not (a phrase)."""
    s0 = systems[0]
    if mats is None:
        return "the members' cores are not linear"
    if s0.isdtime(strict=True):
        return "the members are discrete-time"
    if any(getattr(s, "timing", None) is not None for s in systems):
        return "members have timing laws (sampled or varying delays)"
    if any((s.nstates, s.nchannels) != (s0.nstates, s0.nchannels)
           for s in systems):
        return "the members have different numbers of states or channels"
    if s0.nchannels == 0:
        return "the members have no delays"
    if s0.nstates == 0:
        return "the members have no states"
    ny, nu = s0.noutputs, s0.ninputs
    if any(np.any(D[ny:, nu:] != 0) for _, _, _, D in mats):
        return "members are neutral (channel entries depend on delayed " \
            "values)"
    if _constant(inputs, nu) is None:
        return "the inputs vary in time (or are not one constant value " \
            "per input)"
    extra = sorted(set(options) - OPTIONS)
    if extra:
        return f"the options {extra} are those of the shared step"
    if np.any(stiff(mats, span)):
        return "members are stiff (explicit steps held by stability)"
    return ""


def stiff(mats, span):
    """Per member, whether its explicit steps over `span` (one for all,
    or one per member) would be held by stability to more than
    `STIFF_STEPS` (its largest |eigenvalue| times the span)."""
    A = np.array([M[0] for M in mats])
    lam = np.max(np.abs(np.linalg.eigvals(A)), axis=1) if A.shape[1] else \
        np.zeros(len(mats))
    return lam * span > STIFF_STEPS * _DP.STIFF_HLAMBDA


class OwnSteps:
    """The members' batched problem and run.

    Parameters
    ----------
    systems : list of DelaySystem
        The (eligible) members.
    mats : list of (A, B, C, D)
        Their cores, partitioned [u; w] -> [y; z].
    u : array_like
        The constant external inputs (shared).
    x0, xh : ndarray (N, nstates)
        Initial states and the states held before t0.
    timepts : ndarray
        The times of the responses (t0 first, t_end last).
    t_end : array_like (N,), optional
        Each member's own end (default: the last of `timepts`, for all);
        a member's run stops there (its samples past it stay NaN).
    rtol, atol, max_step, max_steps, max_abs, max_breakpoints
        As `simulate` takes them, per member.

    Notes
    -----
    The delay lines of all members are one pool of quartic pieces, each
    piece linked to its member's next (`nxt`, -1 for the last): a read
    walks forward from its member's cursor, so the pool holds every
    member's pieces without padding to the longest run.  The pieces
    behind a member's earliest cursor are dropped when the pool is full
    (`_make_room`): each member keeps about its longest delay of them.
    """

    def __init__(self, systems, mats, u, x0, xh, timepts, *, rtol=1e-6,
                 atol=1e-9, max_step=np.inf, max_steps=1_000_000,
                 max_abs=1e12, max_breakpoints=500, t_end=None):
        s0 = systems[0]
        ny, nu = s0.noutputs, s0.ninputs
        A, B, C, D = (np.array([M[k] for M in mats], dtype=float)
                      for k in range(4))
        self.A, self.Bw = A, B[:, :, nu:]
        self.Cz, self.Cy, self.Dyw = C[:, ny:], C[:, :ny], D[:, :ny, nu:]
        self._read_outputs = bool(np.any(self.Dyw))
        self.u = _constant(u, nu)
        self.bu = B[:, :, :nu] @ self.u
        self.dyu = D[:, :ny, :nu] @ self.u
        self.dzu = D[:, ny:, :nu] @ self.u
        self.tau = np.array([s.delays for s in systems], dtype=float)
        self.tau_min = self.tau.min(axis=1)
        self.N, self.n, self.m = A.shape[0], A.shape[1], self.tau.shape[1]
        # A^j Bw (j < 6: the iteration's map, `_read_map`) and the Markov
        # parameters Cz A^j Bw, member-last
        kry = [self.Bw]
        for _ in range(1, _JP):
            kry.append(A @ kry[-1])
        kry = np.stack(kry, axis=1)                     # (N, 6, n, m)
        self.markov = np.ascontiguousarray((self.Cz[:, None] @ kry).reshape(
            self.N, _JP, -1).transpose(1, 2, 0))        # (6, m m, N)
        self.kry = np.ascontiguousarray(kry.transpose(1, 3, 2, 0))
        self.T = np.asarray(timepts, dtype=float)
        self.t0 = float(self.T[0])
        self.t_end = np.broadcast_to(np.asarray(
            self.T[-1] if t_end is None else t_end, dtype=float), (self.N,))
        self.rtol, self.atol = float(rtol), float(atol)
        self.max_step, self.max_steps = float(max_step), int(max_steps)
        self.max_abs = float(max_abs)
        self.x0 = np.array(x0, dtype=float).reshape(self.N, self.n)
        xh = np.array(xh, dtype=float).reshape(self.N, self.n)
        self._history(xh)
        self.bps = self._breakpoints(int(max_breakpoints))
        # (the responses: states then outputs, time-major per member
        # while filled)
        self._XY = np.full((self.N * self.T.size, self.n + ny), np.nan)
        self._pieces: list = []
        self._pending = 0
        #: called after every accepted step with (rows, ta, t_new, node
        #: values (k, n + ny, 5): the states then the outputs at
        #: `NODES`); it returns the rows to end there (or None)
        self.on_step = None

    # -- the breakpoints and the delay lines -------------------------------
    def _breakpoints(self, max_count):
        """(N, width): each member's own schedule (as its single run's
        `BreakpointSchedule`: those within rounding of t_end dropped),
        then t_end, then inf."""
        t0, t_end = self.t0, self.t_end
        end_tol = 1e-12 * np.maximum(1.0, np.abs(t_end))
        rows = [b[(b > t0) & (b < e - tol)] for b, e, tol in zip(
            _member_breakpoints(t0, t_end, self.tau, max_count), t_end,
            end_tol)]
        out = np.full((self.N, max(r.size for r in rows) + 2), np.inf)
        for k, r in enumerate(rows):
            out[k, :r.size] = r
            out[k, r.size] = t_end[k]
        return out

    def _history(self, xh):
        """Pieces 0..N-1 of the pool: each member's delay lines before t0,
        the entries of the held state with zero inputs (the single run's
        default), constant (their interval [t0 - 1, t0] only keeps the
        polynomial's argument finite)."""
        N, m = self.N, self.m
        cap = 64 * N
        self.size = N
        self.pt0 = np.full(cap, np.inf)
        self.pt1 = np.full(cap, np.inf)
        self.nxt = np.full(cap, -1, dtype=np.int64)
        self.owner = np.zeros(cap, dtype=np.int64)
        self.owner[:N] = np.arange(N)
        self.zc = np.zeros((cap, m, 5))
        self.pt0[:N] = self.t0 - 1.0
        self.pt1[:N] = self.t0
        self.zc[:N, :, 0] = np.einsum("nij,nj->ni", self.Cz, xh)
        self.tail = np.arange(N)
        self.cur = np.repeat(np.arange(N)[:, None], m, axis=1)

    def _make_room(self, k):
        """Room for k more pieces: first the pieces no read can reach any
        more are dropped (`_compact`) and the deferred samples taken; the
        pool doubles only when still more than half full (a member keeps
        about its longest delay of pieces, as its single run)."""
        if COMPACT:
            self._flush()
            self._compact()
        cap = self.pt0.size
        if self.size + k <= cap // 2 or (not COMPACT and
                                         self.size + k <= cap):
            return
        while cap < 2 * (self.size + k):
            cap *= 2
        more = cap - self.pt0.size
        self.pt0 = np.concatenate([self.pt0, np.full(more, np.inf)])
        self.pt1 = np.concatenate([self.pt1, np.full(more, np.inf)])
        self.nxt = np.concatenate([self.nxt, np.full(more, -1, np.int64)])
        self.owner = np.concatenate([self.owner, np.zeros(more, np.int64)])
        self.zc = np.concatenate([self.zc, np.zeros((more,) +
                                                    self.zc.shape[1:])])

    def _compact(self):
        """Drop the pieces before each member's earliest cursor (reads
        only walk forward from the cursors), the others moved down in
        order and the links, cursors and tails renumbered."""
        size = self.size
        start = self.pt0[self.cur].min(axis=1)          # per member
        keep = self.pt0[:size] >= start[self.owner[:size]]
        if keep.all():
            return
        idx = np.flatnonzero(keep)
        renum = np.cumsum(keep) - 1
        k = idx.size
        nxt = self.nxt[idx]
        for a in (self.pt0, self.pt1, self.owner, self.zc):
            a[:k] = a[idx]
        self.nxt[:k] = np.where(nxt >= 0, renum[np.maximum(nxt, 0)], -1)
        self.pt0[k:size] = np.inf
        self.pt1[k:size] = np.inf
        self.nxt[k:size] = -1
        self.cur = renum[self.cur]
        self.tail = renum[self.tail]
        self.size = k

    def _flush(self):
        """Take the deferred samples of the accepted steps."""
        if self._pieces:
            rows, ta, ha, t_new, cf = zip(*self._pieces)
            self._pieces = []
            self._pending = 0
            self._sample(np.concatenate(rows), np.concatenate(ta),
                         np.concatenate(ha), np.concatenate(t_new),
                         np.concatenate(cf, axis=1))

    def read(self, start, q, qi):
        """The delay lines at times q (k, r, m) (channel j in column j),
        from the pieces found at the index times qi (q moved a little to
        pick the side at a piece boundary), walking on from the pieces
        `start` (k, 1, m) (a member's reads only move forward with its
        time): (values, pieces)."""
        p = start.repeat(q.shape[1], axis=1)
        pt1, nxt = self.pt1, self.nxt
        while True:
            pn = nxt.take(p)
            fwd = (pt1.take(p) <= qi) & (pn >= 0)
            if not fwd.any():
                break
            p = np.where(fwd, pn, p)
        a = self.pt0.take(p)
        th = ((q - a) / (pt1.take(p) - a)).reshape(-1)
        # (the pieces' rows taken flat: cheaper than a broadcast index)
        c = self.zc.reshape(-1, 5).take((p * self.m + np.arange(
            self.m)).reshape(-1), axis=0)               # (k r m, 5)
        v = c[:, 4] * th
        for i in (3, 2, 1):
            v += c[:, i]
            v *= th
        v += c[:, 0]
        return v.reshape(q.shape), p

    # -- the run -----------------------------------------------------------
    def run(self) -> "OwnSteps":
        """Integrate every member from t0 to t_end (or until it fails);
        the responses are then in `X`, `Y` (NaN where not reached),
        `success` and `messages`."""
        N = self.N
        self.t = np.full(N, self.t0)
        self.x = self.x0.copy()
        self.bp_i = np.zeros(N, dtype=np.int64)
        self.nacc = np.zeros(N, dtype=np.int64)
        self.fac_max = np.full(N, FAC_MAX)
        # the bound after repeated failures of the iteration inside steps
        # (StepController.iteration_failed), per member
        self.h_iter = np.full(N, np.inf)
        self.failed_at = np.full(N, np.inf)
        self.accepted_since = np.zeros(N, dtype=bool)
        self.done = np.zeros(N, dtype=bool)
        self.success = np.ones(N, dtype=bool)
        self.messages = ["integration finished"] * N
        self.iterations = 0
        self._start()
        work = _Working(self, np.arange(N))
        while True:
            live = ~self.done[work.rows]
            if live.sum() < REGATHER * work.rows.size:
                running = np.flatnonzero(~self.done)
                if not running.size:
                    break
                work = _Working(self, running)
                live = np.ones(running.size, dtype=bool)
            self.iterations += 1
            self._iteration(work, live)
        self._flush()
        nT = self.T.size
        XY = self._XY.reshape(N, nT, -1).transpose(0, 2, 1)
        self.X, self.Y = XY[:, :self.n], XY[:, self.n:]
        return self

    def _start(self):
        """The outputs at t0 (the delay lines read on their right side)
        and each member's first step, as its single run makes them
        (`initial_steps`, from the first stage)."""
        q = (self.t0 - self.tau)[:, None, :]
        w = self.read(self.cur[:, None, :], q, q + 0.5e-9)[0][:, 0]
        k1 = np.einsum("nij,nj->ni", self.A, self.x0) + self.bu + \
            np.einsum("nij,nj->ni", self.Bw, w)
        y0 = np.einsum("nij,nj->ni", self.Cy, self.x0) + self.dyu + \
            np.einsum("nij,nj->ni", self.Dyw, w)
        nT = self.T.size
        for i in np.flatnonzero(self.T == self.t0):
            self._XY[i::nT] = np.concatenate([self.x0, y0], axis=1)
        self.k1 = k1
        self.at_bp = np.zeros(self.N, dtype=bool)
        # (per distinct end: the first step is within a tenth of the span)
        ends, which = np.unique(self.t_end, return_inverse=True)
        h = np.empty(self.N)
        for e, end in enumerate(ends):
            sel = np.asarray(which).reshape(-1) == e
            h[sel] = initial_steps(self.x0[sel], k1[sel], self.t0,
                                   float(end), rtol=self.rtol,
                                   atol=self.atol)
        self.h = np.minimum(h, self.max_step)

    def _stages(self, work, ta, xa, ha):
        """One Dormand-Prince step of the working members from (ta, xa)
        (flat, member-major) of lengths ha: (x_new, stages K (7, k n),
        scaled error per member, whose reads inside failed to converge).
        A member's step longer than its smallest delay reads its own
        values inside it, iterated as its single run does (first the last
        piece continued, then the piece of the current stages, until the
        reads change by at most `ITERATION_TOL` of the tolerance; the
        change is added to the error)."""
        k, n, m = work.rows.size, self.n, self.m
        hb = ha[:, None, None]
        q = (ta[:, None, None] - work.tau) + _NODES[None, :, None] * hb
        qi = q + _SIDE[None, :, None] * hb
        W, P = self.read(self.cur[work.rows][:, None, :], q, qi)
        self.cur[work.rows] = P[:, 0]
        BW = np.ascontiguousarray((work.Bw @ W.transpose(0, 2, 1).reshape(
            k * m, _NODES.size)).T)
        BW += work.bu                                   # (6, k n)
        # the first stage: the last stage of the step before, or after a
        # breakpoint evaluated again with the reads' right limits
        K0 = np.where(np.repeat(self.at_bp[work.rows], n),
                      work.A @ xa + BW[0], self.k1[work.rows].reshape(-1))
        x_new, K = _dopri(lambda v: work.A @ v, xa, np.repeat(ha, n), BW,
                          K0)
        change = np.zeros(k)
        failed = np.zeros(k, dtype=bool)
        inside = ha > work.tau_min * (1 + 1e-12)
        if inside.any():
            self._iterate(work, inside, ta, xa, ha, q, qi, W, K, x_new,
                          change, failed)
        err = np.abs(_DP.E @ K)
        err *= np.repeat(ha, n)
        err /= self.atol + self.rtol * np.maximum(np.abs(xa), np.abs(x_new))
        en = _row_max(err, n)
        return x_new, K, en + change, failed

    def _iterate(self, work, inside, ta, xa, ha, q, qi, W, K, x_new,
                 change, failed):
        """The iteration of the working members `inside` (a mask) whose
        steps read inside themselves; K, x_new, change and failed are
        updated in place for them.

        Round 0 reads the step's own piece (from the stages of the first
        reads W0); the stages are affine in the reads, so the later
        rounds are W -> F0 + M (W - W0) with the reads' map M of the step
        (`_read_map`), one small product per member, and the stages of
        the last reads are those of W0 moved by their map.  The rounds
        stop, fail and count as the single run's.  All working members
        are carried (the others do not move: no rows to gather)."""
        k, n, m = work.rows.size, self.n, self.m
        # (member-last from here: (node 2..6, channel, member); stage 1
        # reads at t - tau: never inside the step)
        qT = q[:, 1:].transpose(1, 2, 0)
        inner = (qi[:, 1:].transpose(1, 2, 0) > ta) & inside
        th = np.where(inner, (qT - ta) / ha, 0.0)          # (5, m, k)
        hn = np.repeat(ha, n)
        # round 0: the step's own piece of the delay lines at the nodes
        xc = np.empty((5, k * n))
        xc[0] = xa
        np.multiply(_DP.P.T @ K, hn, out=xc[1:])
        zc = (work.Cz @ xc.T).reshape(k, m, 5).transpose(2, 1, 0)
        v = zc[4] * th
        for i in (3, 2, 1):
            v = (v + zc[i]) * th
        v += zc[0] + work.dzu.T
        W0 = W[:, 1:].transpose(1, 2, 0)
        E = np.where(inner, v - W0, 0.0).reshape(5 * m, k)
        M = _read_map(work, ha, th, inner)
        dW = _rounds(M, E, W0.reshape(5 * m, k), inside, change, failed,
                     self.atol, self.rtol)
        # the stages and step ends moved by the reads' change
        U = (_C_MOVE @ dW.reshape(5, -1)).reshape(8, _JP, m, k)
        U *= powers(ha, 0)[None, :, None, :]
        U[7] *= ha
        d = np.einsum("ijcs,jcns->ins", U, work.kry)        # (8, n, k)
        K += d[:7].transpose(0, 2, 1).reshape(7, -1)
        x_new += d[7].T.reshape(-1)

    def _iteration(self, work, live):
        """One attempted step of every working member (those `live` still
        running): its single run's proposal (within the smallest delay
        when it asks for less than `INSIDE_FROM` times it), landed on its
        next breakpoint by the same rule, accepted or retried on its own
        error (the same controller)."""
        a = work.rows
        ta = self.t[a]
        nxt = self.bps[a, self.bp_i[a]]
        h_try = np.minimum(np.minimum(self.h[a], self.max_step),
                           self.h_iter[a])
        h_try = np.where((h_try > work.tau_min) & (
            h_try <= INSIDE_FROM * work.tau_min), work.tau_min, h_try)
        gap = nxt - ta
        lands = h_try * LAND_WITHIN >= gap
        ha = np.where(lands, gap, h_try)
        under = live & (ha <= _FLOOR * np.maximum(1.0, np.abs(ta)))
        if under.any():
            self._fail(a[under], "step size underflow at t = {t:.6g}: the "
                       "solution is likely singular or too stiff for this "
                       "method")
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            x_new, K, en, failed = self._stages(
                work, ta, self.x[a].reshape(-1), ha)
            finite = np.isfinite(en) | failed
            ok = (en <= 1.0) & live & ~under & ~failed
            fac = np.where(en == 0, 10.0, 0.9 * en ** -_DP.error_exponent)
        # growth at most fac_max (1 right after a rejection), after a
        # landing at least the proposal; a failed iteration is retried
        # half as long, a non-finite step 5 times shorter
        grown = ha * np.maximum(np.minimum(self.fac_max[a], fac), FAC_MIN)
        grown = np.where(lands, np.maximum(grown, h_try), grown)
        self.h[a] = np.where(ok, grown, np.where(
            failed, ha * SHRINK_FAILED, np.where(
                finite, ha * np.maximum(FAC_MIN, fac),
                ha * SHRINK_NOT_FINITE)))
        self.fac_max[a] = np.where(ok, FAC_MAX, 1.0)
        self._iteration_bound(a, ok, failed & live, ha)
        if not finite[live].all() or failed[live].any():
            stuck = live & (~finite | failed) & (
                self.h[a] <= 1e-12 * np.maximum(1.0, np.abs(ta)))
            if stuck.any():
                self._fail(a[stuck], "solution is not finite at t = "
                           "{t:.6g}: it blew up")
        if ok.any():
            self._accept(work, ok, ta, ha, np.where(lands, nxt, ta + ha),
                         x_new, K, lands)

    def _iteration_bound(self, a, ok, failed, ha):
        """The single run's bound on the proposals after an iteration
        inside a step fails again at a length the step grew back to
        (`StepController.iteration_failed`), and its growth at every
        accepted step."""
        if failed.any():
            rows, hf = a[failed], ha[failed]
            again = self.accepted_since[rows] & (
                hf >= ITERATION_BACKOFF * self.failed_at[rows])
            self.h_iter[rows[again]] = ITERATION_BACKOFF * hf[again]
            self.failed_at[rows] = hf
            self.accepted_since[rows] = False
        if ok.any():
            self.h_iter[a[ok]] *= ITERATION_RELAX
            self.accepted_since[a[ok]] = True

    def _fail(self, rows, message):
        rows = rows[~self.done[rows]]
        for k in rows:
            self.messages[k] = message.format(t=self.t[k])
        self.success[rows] = False
        self.done[rows] = True

    def _accept(self, work, ok, ta, ha, t_new, x_new, K, lands):
        """Store the accepted (`ok`) steps' pieces in the delay lines (and
        for the outputs), move those members on, pass their breakpoints."""
        k, n = work.rows.size, self.n
        xa = self.x[work.rows].reshape(-1)
        Qh = _DP.P.T @ K
        Qh *= np.repeat(ha, n)
        xc = np.concatenate([xa[None], Qh]).reshape(5, k, n)
        ny = self.dyu.shape[1]
        zyc = (work.Czy @ xc.reshape(5, -1).T).reshape(k, self.m + ny, 5)
        zc, yc = zyc[:, :self.m], zyc[:, self.m:]
        rows = work.rows[ok]
        ta, ha, t_new = ta[ok], ha[ok], t_new[ok]
        zc, xc, yc = zc[ok], xc[:, ok], yc[ok]
        zc[:, :, 0] += self.dzu[rows]
        k = rows.size
        if self.size + k > self.pt0.size:
            self._make_room(k)
        new = np.arange(self.size, self.size + k)
        self.size += k
        self.zc[new] = zc
        self.pt0[new] = ta
        self.pt1[new] = t_new
        self.owner[new] = rows
        self.nxt[self.tail[rows]] = new
        self.tail[rows] = new
        # the pieces of the states and outputs (5, k, n + ny)
        cf = np.empty((5, k, n + ny))
        cf[:, :, :n] = xc
        cf[:, :, n:] = yc.transpose(2, 0, 1)
        cf[0, :, n:] += self.dyu[rows]
        if self._read_outputs:      # the outputs read the delay lines
            self._sample(rows, ta, ha, t_new, cf)
        else:
            self._pieces.append((rows, ta, ha, t_new, cf))
            self._pending += k
            if self._pending >= SAMPLE_EVERY:
                self._flush()
        x_new = x_new.reshape(-1, n)[ok]
        self.t[rows], self.x[rows] = t_new, x_new
        # the next first stage: this step's last (FSAL), or at a breakpoint
        # the right limit, evaluated with the reads there
        self.k1[rows] = K[6].reshape(-1, n)[ok]
        self.at_bp[rows] = lands[ok]
        self.nacc[rows] += 1
        reach = t_new + REACHED * np.maximum(1.0, np.abs(t_new))
        while True:
            hit = self.bps[rows, self.bp_i[rows]] <= reach
            if not hit.any():
                break
            self.bp_i[rows[hit]] += 1
        self._check(rows, t_new, x_new)
        if self.on_step is not None:
            self._step_done(rows, ta, t_new, cf, x_new)

    def _step_done(self, rows, ta, t_new, cf, x_new):
        """`on_step` with the accepted steps' states and outputs at the
        nodes, as the single run's monitor gets them (the step's end
        values exactly), and the rows it ends finished there."""
        V = np.einsum("qi,ikc->kcq", _NODE_POWERS, cf)
        n = self.n
        V[:, :n, -1] = x_new
        V[:, n:, -1] = np.einsum("kij,kj->ki", self.Cy[rows], x_new) + \
            self.dyu[rows]
        stop = self.on_step(rows, ta, t_new, V)
        if stop is not None and len(stop):
            self.done[stop] = True

    def _check(self, rows, t_new, x_new):
        """Members past max_abs fail (also on their last step, as their
        single runs), the others at the end are done; those at
        max_steps fail (their responses kept up to where they stopped)."""
        if self.n and np.max(np.abs(x_new)) > self.max_abs:
            xmax = np.max(np.abs(x_new), axis=1)
            for k in np.flatnonzero(xmax > self.max_abs):
                self._fail(rows[k:k + 1], f"solution blew up: |x| = "
                           f"{xmax[k]:.3g} > max_abs = {self.max_abs:.3g} "
                           "at t = {t:.6g}; the response is returned up "
                           "to that time")
        self.done[rows[t_new >= self.t_end[rows]]] = True
        if self.nacc[rows].max() >= self.max_steps:
            over = (self.nacc[rows] >= self.max_steps) & ~self.done[rows]
            self._fail(rows[over], f"stopped at t = {{t:.6g}} after "
                       f"max_steps = {self.max_steps} steps; raise "
                       "max_steps or loosen rtol/atol")

    def _sample(self, rows, ta, ha, t_new, cf):
        """The states and outputs at the requested times in (ta, t_new]
        of accepted steps, from their continuous extension (cf (5, k,
        n + ny), the coefficients of theta^0..4 of the states and the
        outputs; outputs at a breakpoint are right limits, as in the
        single runs)."""
        T = self.T
        lo = np.searchsorted(T, ta, side="right")
        cnt = np.searchsorted(T, t_new, side="right") - lo
        total = int(cnt.sum())
        if not total:
            return
        idx = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt - lo, cnt)
        th = ((T[idx] - np.repeat(ta, cnt)) / np.repeat(ha, cnt))[:, None]
        loc = np.repeat(np.arange(rows.size), cnt)
        v = np.take(cf[4], loc, axis=0)                 # (p, n + ny)
        v *= th
        for i in (3, 2, 1):
            v += np.take(cf[i], loc, axis=0)
            v *= th
        v += np.take(cf[0], loc, axis=0)
        r = rows[loc]
        if self._read_outputs:
            q = (T[idx][:, None] - self.tau[r])[:, None, :]
            w = self.read(self.cur[r][:, None, :], q, q + 0.5e-9 * np.repeat(
                ha, cnt)[:, None, None])[0]
            v[:, self.n:] += (self.Dyw[r] @ w[:, 0, :, None])[:, :, 0]
        self._XY[r * T.size + idx] = v


class _Blocks:
    """The block-diagonal matrix of the blocks M (k, r, c) for few
    members: `@` a flat vector (k c) or (k c, q) as one batched product
    (cheaper than a sparse product's overhead for small k)."""

    def __init__(self, M):
        self.M = M
        self.shape = (M.shape[0] * M.shape[1], M.shape[0] * M.shape[2])

    def __matmul__(self, v):
        k, r, c = self.M.shape
        if v.ndim == 1:
            return (self.M @ v.reshape(k, c, 1)).reshape(-1)
        return (self.M @ v.reshape(k, c, -1)).reshape(k * r, -1)


#: working sets of fewer members multiply by `_Blocks`, others by sparse
#: block-diagonal matrices
SPARSE_FROM = 64


def _block_diagonal(M):
    """The block-diagonal matrix of the blocks M (k, r, c): CSR, or
    `_Blocks` below `SPARSE_FROM` blocks."""
    k, r, c = M.shape
    if k < SPARSE_FROM:
        return _Blocks(M)
    cols = np.arange(k)[:, None, None] * c + np.arange(c)[None, None, :]
    cols = np.broadcast_to(cols, (k, r, c))
    return sp.csr_matrix((M.reshape(-1), cols.reshape(-1),
                          np.arange(0, k * r * c + 1, c)),
                         shape=(k * r, k * c))


class _Working:
    """The members being stepped (`rows`) and their matrices, block
    diagonal (one sparse product per stage for all of them).  Members
    that finish stay in it, stepped but not moved on, until fewer than
    `REGATHER` of it are running (gathering costs more than a few
    members' wasted stages)."""

    def __init__(self, own, rows):
        self.rows = rows
        self.A = _block_diagonal(own.A[rows])
        self.Bw = _block_diagonal(own.Bw[rows])
        self.Cz = _block_diagonal(own.Cz[rows])
        # the channel entries then the outputs
        self.Czy = _block_diagonal(np.concatenate([own.Cz[rows],
                                                   own.Cy[rows]], axis=1))
        self.dzu = own.dzu[rows]
        self.kry, self.markov = own.kry[..., rows], own.markov[..., rows]
        self.bu = own.bu[rows].reshape(-1)
        self.tau = own.tau[rows][:, None, :]
        self.tau_min = own.tau_min[rows]


def _member_breakpoints(t0, t_end, tau, max_count):
    """Each member's `propagate_breakpoints` (level 5) on [t0, its
    t_end (N,)], as its single run computes it: one propagation per
    distinct set of delays and end (the members sharing them get the same
    times), never one scaled schedule for all (its merge tolerance would
    follow the smallest delay of the ensemble and merge away the levels
    of the others); the sets of one distinct delay all at once
    (`_multiples`)."""
    t_end = np.broadcast_to(np.asarray(t_end, dtype=float), (len(tau),))
    sets, which = np.unique(np.column_stack([tau, t_end]), axis=0,
                            return_inverse=True)
    which = np.asarray(which).reshape(-1)
    sets, ends = sets[:, :-1], sets[:, -1]
    one = np.all(sets == sets[:, :1], axis=1) & (sets[:, 0] > 0) & \
        np.isfinite(sets[:, 0])
    own = [np.empty(0)] * len(sets)
    for i, b in zip(np.flatnonzero(one), _multiples(
            t0, ends[one], sets[one, 0], max_count)):
        own[i] = b
    for i in np.flatnonzero(~one):
        own[i] = propagate_breakpoints(t0, float(ends[i]), sets[i],
                                       neutral=False, max_level=5,
                                       max_count=max_count)
    return [own[i] for i in which]


def _multiples(t0, t_end, d, max_count):
    """`propagate_breakpoints` (level 5) of single positive delays d (S,)
    on [t0, t_end (S,)], all at once: the sums d, d + d, ... level by
    level, kept while within the span and `max_count`, merged where
    closer than its tolerance."""
    span = (t_end - t0)[:, None]
    if not d.size:
        return []
    lev = np.empty((d.size, 5))
    a = np.zeros(d.size)
    for j in range(5):
        a = a + d
        lev[:, j] = a
    keep = (lev <= span * (1 + 1e-14)) & (d[:, None] <= span) & (
        np.arange(5) < max_count) & (span > 0)
    keep = np.logical_and.accumulate(keep, axis=1)
    tol = 1e-12 * np.maximum(span, 1.0)
    keep[:, 1:] &= np.diff(lev, axis=1) > tol
    return [t0 + r[k] for r, k in zip(lev, keep)]


#: members per own-steps run (bounds the memory of the responses and of
#: the delay lines' pool; the iterations follow the slowest member anyway)
OWN_CHUNK = 4096


def run_own(systems, mats, u, x0, xh, T, options, *, t_end=None,
            watch=None) -> tuple:
    """The own-steps runs of all members (chunks of `OWN_CHUNK`): (X (N,
    nstates, len T), Y (N, noutputs, len T), success (N,), messages),
    NaN past where a member stopped.  `options`: `simulate`'s, checked
    by it (only `OPTIONS`).  `t_end` (N,): each member's own end
    (default T[-1]); `watch(a, b)`: the `OwnSteps.on_step` of the members
    a..b-1 (their rows counted from a)."""
    from ..sim.simulate import _checked_options
    kw = dict(rtol=1e-6, atol=1e-9, max_step=np.inf, max_abs=1e12,
              max_steps=1_000_000, max_breakpoints=500)
    kw.update(options)
    rtol, atol, max_step, max_abs, _, max_steps, max_bps = \
        _checked_options("max", "auto", None, False, False, False, None,
                         "auto", kw["rtol"], kw["atol"], kw["max_step"],
                         kw["max_abs"], None, kw["max_steps"],
                         kw["max_breakpoints"], None)
    runs = []
    for a in range(0, len(systems), OWN_CHUNK):
        sl = slice(a, a + OWN_CHUNK)
        own = OwnSteps(
            systems[sl], mats[sl], u, x0[sl], xh[sl], T, rtol=rtol,
            atol=atol, max_step=max_step, max_steps=max_steps,
            max_abs=max_abs, max_breakpoints=max_bps,
            t_end=None if t_end is None else t_end[sl])
        if watch is not None:
            own.on_step = watch(a, min(a + OWN_CHUNK, len(systems)))
        runs.append(own.run())
    if len(runs) == 1:
        o = runs[0]
        return o.X, o.Y, o.success, o.messages
    return (np.concatenate([o.X for o in runs]),
            np.concatenate([o.Y for o in runs]),
            np.concatenate([o.success for o in runs]),
            [msg for o in runs for msg in o.messages])
