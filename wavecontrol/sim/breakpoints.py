"""The breakpoint schedule of one integration: the times steps land on.

A derivative jump at the start reaches t0 + tau_i, t0 + tau_i + tau_j, ...
(`propagate_breakpoints`, the static breakpoints, computed before the run;
`timed.propagate_timed` for channels with timing laws).  For neutral
systems, whose jumps never smooth out, the jumps of the channel entries
found on the way are sent down their lines too: a jump of z_k at time b
reaches w_k at b + tau_k (`BreakpointSchedule.push_jumps`).  The schedule
keeps all of them in a heap and says where the next step must end
(`BreakpointSchedule.land`).

A new source of breakpoints (event location, a user's list of switching
times) is one more caller of `push` (found on the way) or one more array
merged into the static ``breakpoints`` before the run.
"""

from __future__ import annotations

import bisect
import heapq

import numpy as np

__all__ = ["propagate_breakpoints", "BreakpointSchedule"]

#: a breakpoint within this fraction of the time (relative, at least
#: absolute 1) of the current time has been reached
REACHED = 1e-13
#: a breakpoint within this fraction (relative, at least absolute 1) of
#: a jump of the inputs is that jump (a sum of delays rounded apart)
NEAR = 1e-12
#: a proposed step this many times longer than the gap to the next
#: breakpoint is shortened to land on it (instead of leaving a sliver)
LAND_WITHIN = 1.05
#: the same for fixed steps (which land only up to rounding)
LAND_WITHIN_FIXED = 1 + 1e-9


def propagate_breakpoints(t0: float, t_end: float, delays: np.ndarray, *,
                          neutral: bool, max_level: int,
                          max_count: int, sources=None) -> np.ndarray:
    """Times t0 + (sums of delays) in (t0, t_end], sorted and merged.

    A derivative jump at t0 reaches t0 + tau_i, t0 + tau_i + tau_j, ...;
    each passage through a delay smooths it by one order unless the system
    is neutral.  Levels (number of delays summed) up to `max_level` are kept
    (all levels for neutral systems), whole levels only, while the total
    stays within `max_count`.  `sources`: the jump times to start from
    (each >= t0; default t0 alone), e.g. the jumps of the inputs.
    """
    span = t_end - t0
    if delays.size == 0 or span <= 0:
        return np.empty(0)
    d = np.unique(delays)
    d = d[d <= span]
    level = {0.0} if sources is None else {
        float(s) - t0 for s in np.atleast_1d(sources)}
    if d.size * len(level) > max_count:
        return np.empty(0)                  # the first level is too many
    out: list[float] = []
    nlev = 0
    while level and (neutral or nlev < max_level):
        nxt = {a + b for a in level for b in d if a + b <= span * (1 + 1e-14)}
        if not nxt or len(out) + len(nxt) > max_count:
            break
        out.extend(nxt)
        level = nxt
        nlev += 1
    if not out:
        return np.empty(0)
    bp = np.unique(np.array(out))
    tol = 1e-12 * max(span, 1.0)
    keep = np.concatenate([[True], np.diff(bp) > tol])
    return t0 + bp[keep]


class BreakpointSchedule:
    """The breakpoints still ahead of an integration on [t0, t_end].

    Parameters
    ----------
    t0, t_end : float
        The integration interval.
    breakpoints : array_like
        Static breakpoints (times steps must land on); those outside
        (t0, t_end) are dropped, t_end always stays.
    tau : ndarray
        Channel delays (their count decides whether there are delay
        lines at all).
    track_jumps : bool
        Whether `push_jumps` sends jumps of the channel entries down their
        lines (neutral systems); otherwise it does nothing.
    arrival : callable tb -> (nd,) ndarray, optional
        Arrival times of a jump at tb through each channel's timing law
        (default tb + tau).
    atol, rtol : float
        A jump is a change of an entry larger than atol + rtol |z|.
    jumps : array_like, optional
        Times in [t0, t_end] where the inputs jump: landed on (also with
        no delay lines; t0: the right limit taken there, `right_of`),
        steps ending there take the inputs' left limit
        (`left_at`), and their outputs are right limits.  Their arrivals
        through the delays are expected among `breakpoints`.
    jump_arrivals : callable tb -> array, optional
        The arrivals through the delays of a jump of the inputs at tb
        found on the way (`push_input_jump`); default none.

    Notes
    -----
    A breakpoint within rounding of t_end (1e-12 relative) would leave a
    step of a few ulps: t_end stands for it, and `at_end` records that
    the end is a breakpoint (its outputs are right limits).  Breakpoints
    reached up to `REACHED` (relative) are dropped as passed.
    """

    def __init__(self, t0: float, t_end: float, breakpoints, *,
                 tau: np.ndarray, track_jumps: bool = False, arrival=None,
                 atol: float = 0.0, rtol: float = 0.0, jumps=(),
                 jump_arrivals=None):
        self.t_end = t_end
        self.tau = tau
        self.nd = tau.size
        self.track_jumps = track_jumps
        self.arrival = arrival
        self.atol, self.rtol = atol, rtol
        self.end_tol = end_tol = 1e-12 * max(1.0, abs(t_end))
        self.pending = [float(b) for b in breakpoints
                        if t0 < b < t_end - end_tol] + [t_end]
        heapq.heapify(self.pending)
        #: whether t_end is a breakpoint (its output is then a right limit)
        self.at_end = bool(self.nd) and any(abs(b - t_end) <= end_tol
                                            for b in breakpoints)
        #: the times where the inputs jump (steps landing there end on
        #: their left limit), each with the time its right limit is taken
        #: at (an ulp later, or the jump itself when a step ended an ulp
        #: or two before it)
        self.jumps: dict[float, float] = {}
        self._sorted_jumps: list[float] = []
        # the jumps found on the way (`_push_jump`), sorted, and the jumps
        # another one found within `NEAR` stands for: the pending
        # breakpoints they make redundant are dropped when they come up
        # (`_drop_redundant`), not searched for in the heap
        self._found_jumps: list[float] = []
        self._superseded: set[float] = set()
        self.jump_arrivals = jump_arrivals
        self._start_jumps(t0, np.asarray(jumps, dtype=float).reshape(-1))

    def _start_jumps(self, t0: float, jumps: np.ndarray) -> None:
        """The jumps of the inputs known before the run, as `_push_jump`
        one by one would leave them (those within rounding of t_end at
        t_end; the breakpoints within `NEAR` of one dropped; at t0: the
        right limit taken there), by one sort and one heapify: the cost
        grows as n log n with their count n, not as n squared."""
        t_end = self.t_end
        if np.any(jumps == t0):
            # the run starts from the right limit at t0
            self.jumps[t0] = float(np.nextafter(t0, np.inf))
        js = jumps[jumps > t0]
        if js.size == 0:
            return
        late = js >= t_end - self.end_tol
        self.at_end = self.at_end or bool(late.any())
        js = np.unique(np.where(late, t_end, js))
        self.jumps.update(zip(js.tolist(), np.nextafter(js, np.inf).tolist()))
        self._sorted_jumps = js.tolist()
        # a pending breakpoint (or an earlier jump) within NEAR of a jump
        # is dropped: the jump stands for it
        p = np.array(self.pending)
        near = np.zeros(p.size, dtype=bool)
        i = np.searchsorted(js, p)
        for k in (i - 1, i):
            ok = (k >= 0) & (k < js.size)
            j = js[np.clip(k, 0, js.size - 1)]
            near |= ok & (np.abs(p - j) <= NEAR * np.maximum(1.0, np.abs(j)))
        gap = np.diff(js) <= NEAR * np.maximum(1.0, np.abs(js[1:]))
        kept = js[:-1][~gap].tolist() + js[-1:].tolist()
        self.pending = p[~near | (p == t_end)].tolist() + [
            b for b in kept if b < t_end]
        heapq.heapify(self.pending)

    def _push_jump(self, b: float) -> None:
        """A jump of the inputs at b (> t0): landed on, left limit there.
        It stands for the breakpoints within `NEAR` of it (an arrival a
        rounding error away), which would be landed on instead of it."""
        if b >= self.t_end - self.end_tol:
            b = self.t_end
            self.at_end = True
        self.jumps[b] = float(np.nextafter(b, np.inf))
        tol = NEAR * max(1.0, abs(b))
        jl = self._sorted_jumps
        for p in jl[bisect.bisect_left(jl, b - tol):
                    bisect.bisect_right(jl, b + tol)]:
            if p != b and p != self.t_end:
                self._superseded.add(p)
        self._superseded.discard(b)
        bisect.insort(jl, b)
        bisect.insort(self._found_jumps, b)
        if b < self.t_end:
            heapq.heappush(self.pending, b)

    def _redundant(self, p: float) -> bool:
        """Whether the pending breakpoint p is dropped: a jump another one
        found later stands for, or (not a jump, not the end) within
        `NEAR` of a jump found on the way, which stands for it."""
        if p in self.jumps:
            return p in self._superseded
        if p == self.t_end:
            return False
        jl = self._found_jumps
        tol = NEAR * max(1.0, abs(p))
        i = bisect.bisect_left(jl, p - tol)
        return i < len(jl) and jl[i] <= p + tol

    def _drop_redundant(self) -> None:
        """Pop the redundant breakpoints off the top of the heap (a found
        jump costs O(log pending) so, instead of a pass over them)."""
        pending = self.pending
        while pending and self._redundant(pending[0]):
            heapq.heappop(pending)

    def live_pending(self) -> list[float]:
        """The pending breakpoints that will be landed on, sorted."""
        return sorted(p for p in self.pending if not self._redundant(p))

    def _near_jump(self, b: float) -> bool:
        """Whether a jump of the inputs lies within `NEAR` of b."""
        jl = self._sorted_jumps
        tol = NEAR * max(1.0, abs(b))
        i = bisect.bisect_left(jl, b - tol)
        return i < len(jl) and jl[i] <= b + tol

    def push_input_jump(self, b: float) -> None:
        """A jump of the inputs at b found on the way: landed on, and its
        arrivals through the delays (`jump_arrivals`) too."""
        self._push_jump(b)
        self._push_arrivals(b)

    def _push_arrivals(self, b: float) -> None:
        if self.jump_arrivals is not None:
            for a in self.jump_arrivals(b):
                self.push(float(a))

    def jump_reached(self, t: float, b: float) -> None:
        """A jump of the inputs at b found a rounding error after the
        current time t: t stands for it (the right limit there is taken at
        b), and its arrivals are pushed."""
        self.jumps[t] = b
        bisect.insort(self._sorted_jumps, t)
        self._push_arrivals(b)

    def right_of(self, t: float) -> float:
        """Where the inputs' right limit at t is taken (t itself unless
        they jump at t)."""
        return self.jumps.get(t, t)

    def left_at(self, t_new: float) -> bool:
        """Whether a step landing on t_new ends on the inputs' left limit
        (they jump there)."""
        return t_new in self.jumps

    def push(self, b: float) -> None:
        """A breakpoint found on the way (kept if before t_end; at t_end,
        within rounding, it marks the end as a breakpoint)."""
        t_end, end_tol = self.t_end, self.end_tol
        if self._sorted_jumps and self._near_jump(b):
            return                  # the jump there stands for it
        if b < t_end - end_tol:
            heapq.heappush(self.pending, float(b))
        elif b <= t_end + end_tol:
            self.at_end = True

    def push_jumps(self, tb: float, z_left: np.ndarray,
                   z_right: np.ndarray) -> None:
        """Send the jumps of the channel entries at tb (from `z_left` to
        `z_right`) down their lines: each arrives at tb + tau_k."""
        if not (self.track_jumps and self.nd):
            return
        jtol = self.atol + self.rtol * np.maximum(np.abs(z_left),
                                                  np.abs(z_right))
        arrive = tb + self.tau if self.arrival is None else \
            self.arrival(tb)
        for b in arrive[np.abs(z_right - z_left) > jtol]:
            self.push(b)

    def next_after(self, t: float) -> float:
        """The next breakpoint after t (those reached by t dropped)."""
        pending = self.pending
        while pending and pending[0] <= t + REACHED * max(1.0, abs(t)):
            heapq.heappop(pending)
        if self._found_jumps:
            self._drop_redundant()
        return pending[0] if pending else self.t_end

    def due(self, t: float) -> bool:
        """Whether a breakpoint is reached at t (up to rounding)."""
        if self._found_jumps:
            self._drop_redundant()
        pending = self.pending
        return bool(pending and pending[0] <= t + REACHED * max(1.0,
                                                                 abs(t)))

    def land(self, t: float, h_try: float, fixed: bool
             ) -> tuple[bool, float, float]:
        """The step from t of proposed length `h_try`: (whether it lands
        on the next breakpoint, its length, its end).  A step landing ends
        on the breakpoint exactly, also when t + h rounds elsewhere."""
        pending = self.pending                  # (next_after, inline)
        while pending and pending[0] <= t + REACHED * max(1.0, abs(t)):
            heapq.heappop(pending)
        if self._found_jumps:
            self._drop_redundant()
        t_next_bp = pending[0] if pending else self.t_end
        h_bp = t_next_bp - t
        lands = h_try >= h_bp or (LAND_WITHIN_FIXED if fixed else
                                  LAND_WITHIN) * h_try >= h_bp
        h = h_bp if lands else h_try
        return lands, h, (t_next_bp if lands else t + h)
