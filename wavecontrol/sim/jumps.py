"""Jumps of the external inputs: the times a step must land on because u
jumps there.

A jump of u inside a step is an error the step control cannot shrink away
when it reaches a channel entry (z = D u jumps: the step's channel piece
misses it by the jump, however short the step), and an O(h) error when it
reaches the states only.  Steps therefore land on the jumps, taking the
left limit of u at the step's end (the core evaluated an ulp before) and
the right limit from there on, and the jump is propagated through the
delays like the start's (`breakpoints.propagate_breakpoints` from each
jump time).

The jump times come from the user (simulate's ``input_breakpoints``,
checked by `input_breakpoints`) or, for a callable input, are found on
the way (`JumpFinder`): when two rejected attempts in a row overlap (the
same place straddled again, from the same start or after an accepted
shorter step) with an error that shrinks hardly more than linearly with
the step (of order below 1.5, where a smooth solution gives order 5), the
input is bisected over the shorter one down to two adjacent floats
(`locate_jump`; first probed inside when it agrees at the attempt's ends,
a pulse or a square wave's period lying within); a change there larger than the tolerance is a jump,
landed on from then on.  A rejected step whose error comes from anything
else (a kink of a delayed value, a core of its own that switches) finds
no jump in u and goes on as before; the bisection stops as soon as the
change over its bracket is within the tolerance, and is not repeated
inside the last bracket it searched in vain.

An array input, interpolated linearly between its time points, has no
jumps but kinks, where the states' second derivative jumps: an error
O(h^2) inside a step, which the error estimate underrates.  Steps land on
them too while they are few (`input_kinks`).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from ..core.arrays import real_array

__all__ = ["input_breakpoints", "input_kinks", "locate_jump", "JumpFinder"]

#: the observed order of the error over two rejected attempts below which
#: a jump inside the step is suspected (a smooth solution gives 5, a kink
#: of a delayed value 2, a jump of u in the states' derivative 1, a jump
#: of a channel entry 0)
SUSPECT_ORDER = 1.5
#: at most this many bisections (adjacent floats are reached well before:
#: `_between`)
MAX_BISECTIONS = 200
#: the sub-intervals u is probed over when it agrees at a bracket's ends
PROBES = 8
_EPS = float(np.finfo(float).eps)
_NO_SIGN = (1 << 63) - 1
#: (the ufunc's reduce: np.max's value without its wrapper, on the few
#: inputs of a bisection step)
_MAX = np.maximum.reduce
_ANY = np.logical_or.reduce


def input_breakpoints(times, t0: float, t_end: float) -> np.ndarray:
    """simulate's ``input_breakpoints`` checked: the sorted distinct finite
    times in [t0, t_end] (given in any order; an error names a non-finite
    time or one outside the simulated interval)."""
    if isinstance(times, (bool, np.bool_)):
        raise TypeError("input_breakpoints must be the times where the "
                        f"inputs jump; got {times!r}")
    b = real_array(times, "input_breakpoints")
    if b.ndim > 1:
        raise ValueError("input_breakpoints must be a 1-D list of times; "
                         f"got shape {b.shape}")
    b = b.reshape(-1)
    if not np.all(np.isfinite(b)):
        raise ValueError(f"input_breakpoints must be finite; got "
                         f"{b[~np.isfinite(b)][0]}")
    out = b[(b < t0) | (b > t_end)]
    if out.size:
        raise ValueError(
            f"input_breakpoints has a time outside the simulated interval "
            f"[{t0:g}, {t_end:g}]: {out[0]:.6g}; give only the jumps inside "
            "it (the inputs are not used elsewhere)")
    return np.unique(b)


def locate_jump(u_of_t: Callable[[float], np.ndarray], a: float, b: float,
                atol: float, rtol: float
                ) -> tuple[float | None, int, tuple[float, float]]:
    """A jump of u in (a, b], by bisection down to two adjacent floats:
    (the first float at or after the jump, or None when u changes there by
    no more than atol + rtol |u|; the evaluations of u made; the bracket
    searched last, where no jump was found when None).

    When u(a) and u(b) agree (a pulse, or a whole period of a square
    wave, inside the bracket), u is first probed at `PROBES` - 1 evenly
    spaced interior points and the sub-interval over which it changes
    most is bisected; a pulse between two probes is missed (the bracket
    returned is then that sub-interval alone, to be probed again by a
    later, shorter attempt).  Each bisection keeps the half over which u
    changes most; it halves the bracket's length down to 2 eps max(1, |t|)
    and from there the floats between its ends (`_between`: toward 0,
    the subnormals are not halved through one by one).  The cost is at
    most PROBES + 1 + 53 + 64 evaluations of u."""
    # (arrays, or floats for one input)
    ua: Any = u_of_t(a)
    ub: Any = u_of_t(b)
    n = 2
    if ua.size == 0:
        return None, n, (a, b)
    u_at = u_of_t
    if ua.size == 1:
        # one input: the same comparisons on its value as a float
        ua, ub = float(ua[0]), float(ub[0])

        def u_at(t):
            return float(u_of_t(t)[0])

        def change(ua, ub):
            return abs(ub - ua)

        def changes(ua, ub):
            return abs(ub - ua) > atol + rtol * max(abs(ua), abs(ub))
    else:
        def change(ua, ub):
            return _MAX(np.abs(ub - ua))

        def changes(ua, ub):
            return bool(_ANY(np.abs(ub - ua) > atol + rtol * np.maximum(
                np.abs(ua), np.abs(ub))))
    if not changes(ua, ub):
        ts = np.linspace(a, b, PROBES + 1)
        us = [ua] + [u_at(float(t)) for t in ts[1:-1]] + [ub]
        n += PROBES - 1
        i = int(np.argmax([change(v, w) for v, w in zip(us, us[1:])]))
        a, b, ua, ub = float(ts[i]), float(ts[i + 1]), us[i], us[i + 1]
    for _ in range(MAX_BISECTIONS):
        if not changes(ua, ub):
            return None, n, (a, b)      # smooth: the change shrank away
        m = _between(a, b)
        if not a < m < b:
            return b, n, (a, b)         # adjacent floats
        um = u_at(m)
        n += 1
        if change(um, ub) >= change(ua, um):
            a, ua = m, um
        else:
            b, ub = m, um
    return None, n, (a, b)


def _between(a: float, b: float) -> float:
    """A float between a < b: their midpoint while b - a > 2 eps max(1,
    |a|, |b|), then the middle of the floats between them (by their
    order as integers), which reaches adjacent floats in at most 64
    halvings even across the subnormals."""
    if b - a > 2 * _EPS * max(1.0, abs(a), abs(b)):
        return a + 0.5 * (b - a)
    return _from_ordinal((_ordinal(a) + _ordinal(b)) // 2)


def _ordinal(x: float) -> int:
    """The position of float x among the floats (0 for both zeros)."""
    i = int(np.array(x, dtype=np.float64).view(np.int64))
    return i if i >= 0 else -(i & _NO_SIGN)


def _from_ordinal(k: int) -> float:
    """The float at position k (`_ordinal`'s inverse)."""
    bits = k if k >= 0 else (-k) | (_NO_SIGN + 1)
    return float(np.array(bits, dtype=np.uint64).view(np.float64))


class JumpFinder:
    """Finds the jumps of a callable input from the rejected steps (see
    the module's notes).

    Parameters
    ----------
    u_of_t : callable t -> u
    atol, rtol : float
        A jump is a change of u larger than atol + rtol |u|.

    Attributes
    ----------
    nfev : int
        Evaluations of u made by the bisections.
    found : list of float
        The jumps found, in the order found.
    """

    def __init__(self, u_of_t, atol: float, rtol: float):
        self.u_of_t = u_of_t
        self.atol, self.rtol = atol, rtol
        self.nfev = 0
        self.found: list[float] = []
        # the last rejected attempt (t, t_new, err), and the last interval
        # bisected in vain
        self._last: tuple[float, float, float] | None = None
        self._vain = (np.inf, -np.inf)

    def rejected(self, t: float, t_new: float, err: float) -> float | None:
        """After an attempt [t, t_new] rejected with scaled error `err`:
        the time of a jump of u it straddles (to be landed on), or None.
        Bisects when the attempt overlaps the last rejected one (the
        same place straddled again, from the same start or after an
        accepted shorter step) and is shorter, with an error of order
        below `SUSPECT_ORDER` between the two."""
        last, self._last = self._last, (t, t_new, err)
        if last is None:
            return None
        t0, t0_new, err0 = last
        h, h0 = t_new - t, t0_new - t0
        if not (t < t0_new and 0 < h < h0) or (
                self._vain[0] <= t and t_new <= self._vain[1]):
            return None
        order = np.log(max(err0, 1e-300) / max(err, 1e-300)) / np.log(h0 / h)
        if order >= SUSPECT_ORDER:
            return None
        tb, n, searched = locate_jump(self.u_of_t, t, t_new, self.atol,
                                      self.rtol)
        self.nfev += n
        if tb is None:
            self._vain = searched
        else:
            self.found.append(tb)
            self._last = None
        return tb


def input_kinks(T: np.ndarray, U: np.ndarray, max_count: int) -> np.ndarray:
    """The time points where an array input, interpolated linearly, bends
    (its slope changes by more than rounding): steps land on them while
    there are at most `max_count`, none otherwise (a finely sampled input
    whose kinks are many is left to the step control)."""
    if U.shape[0] == 0 or T.size < 3:
        return np.empty(0)
    slopes = np.diff(U, axis=1) / np.diff(T)
    bend = np.abs(np.diff(slopes, axis=1))
    tol = 1e-9 * np.max(np.abs(slopes), axis=1, keepdims=True)
    kinks = T[1:-1][np.any(bend > tol, axis=0)]
    return kinks if kinks.size <= max_count else np.empty(0)
