"""Channel timing laws: delays that vary in time, that switch on a schedule,
channels that sample, jitter and lose packets.

A channel with a timing law reads its entry's history as::

    w_k(t) = g_k(t) z_k(s_k(t)),    t - max_delay <= s_k(t) <= t - min_delay

- `VaryingDelay`: s(t) = t - tau(t) for a user function tau, g = 1, or
  g = sqrt(1 - tau'(t)) with ``correction=True`` (the passivity-preserving
  scaling of a received wave under a time-varying delay);
- `PiecewiseDelay`: tau constant between switch times (s jumps there);
- `SampledChannel`: packets of z sent every `period`, delivered after a
  delay plus jitter, lost at random (Bernoulli or `GilbertElliott`); the
  receiver holds the newest packet (s piecewise constant), and on a lost
  packet holds the last one or outputs zero (g = 0).

A law spans `size` channels (its parameters may be arrays, one value per
channel): the channels of one law are evaluated together, which keeps a
network with thousands of time-varying links vectorised.  A law is data:
`realise` draws its random parts for one run (from its seed) and returns
the object the simulation reads (`Realised`): the read times and gains of
a row of times, the times where they jump (the steps land on them) and
the arrival time of a breakpoint.  One law object has one realisation:
channels that must lose packets independently need laws with their own
seeds (or one law spanning them all).

Carried through joins as `TimedChannel` entries of a channel list (a law
and the channel's index in it) beside the constant delays' floats.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .arrays import real_array

__all__ = ["ChannelTiming", "VaryingDelay", "PiecewiseDelay",
           "SampledChannel", "GilbertElliott", "TimedChannel", "Realised",
           "varying_delay", "piecewise_delay", "sampled",
           "split_channel_delays", "channel_list"]


# --------------------------------------------------------------------------
# errors and small helpers
# --------------------------------------------------------------------------
def _per_channel(v, size, what, positive=False, allow_zero=True):
    arr = real_array(v, what).reshape(-1)
    if arr.size == 1:
        arr = np.full(size, float(arr[0]))
    if arr.size != size:
        raise ValueError(f"{what} has {arr.size} values for {size} channels; "
                         "give one value or one per channel")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite; got {arr}")
    if positive and np.any(arr <= 0 if not allow_zero else arr < 0):
        k = int(np.flatnonzero(arr <= 0 if not allow_zero else arr < 0)[0])
        raise ValueError(f"{what}[{k}] = {arr[k]:g} must be "
                         f"{'>= 0' if allow_zero else '> 0'}")
    return arr


def _positive(v, what, allow_zero=False):
    arr = np.asarray(v, dtype=float)
    if arr.ndim or not np.isfinite(arr) or (arr < 0 if allow_zero
                                            else arr <= 0):
        raise ValueError(f"{what} must be a finite number "
                         f"{'>= 0' if allow_zero else '> 0'}; got {v!r}")
    return float(arr)


def _probability(v, what):
    try:
        p = float(v)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be a probability in [0, 1]; got "
                        f"{v!r}") from None
    if not 0.0 <= p <= 1.0:
        raise ValueError(f"{what} = {p:g} is not a probability: give a "
                         "number in [0, 1]")
    return p


# --------------------------------------------------------------------------
# the laws
# --------------------------------------------------------------------------
class ChannelTiming:
    """A timing law for `size` channels (base class).

    Attributes
    ----------
    size : int
        Number of channels the law spans.
    min_delay, max_delay : ndarray
        Bounds on t - s(t), one per channel (max_delay may be inf when a
        lost packet is held: the realised bound is then that of the run).
    """

    size: int
    min_delay: np.ndarray
    max_delay: np.ndarray
    #: a short name for messages and printing
    kind = "timing law"

    @property
    def bound(self) -> np.ndarray:
        """One delay per channel standing for the law in the system's
        `delays` (the largest delay, or a nominal one when unbounded)."""
        return self.max_delay

    def realise(self, t0: float, t_end: float) -> "Realised":
        raise NotImplementedError

    def delay_at(self, t: float) -> np.ndarray:
        """The delay of each channel at time t (the nominal one where it
        depends on the run's draws)."""
        return self.bound

    def __repr__(self) -> str:
        lo, hi = float(self.min_delay.min()), float(self.max_delay.max())
        return (f"<{type(self).__name__}: {self.size} channel"
                f"{'s' if self.size > 1 else ''}, delays in "
                f"[{lo:.4g}, {hi:.4g}] s>")


class Realised:
    """A law drawn for one run on [t0, t_end]: what the simulation reads.

    Attributes
    ----------
    min_age, max_age : ndarray (size,)
        Bounds on t - s(t) over the run (the history kept covers max_age).
    events : ndarray
        Sorted times in (t0, t_end) where s or g jump (the steps land on
        them).
    jumps_back : bool
        s may jump backwards (to older times) at an event.
    """

    min_age: np.ndarray
    max_age: np.ndarray
    events: np.ndarray
    jumps_back = False
    has_gain = False

    def read(self, t: np.ndarray, ti: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray | None]:
        """(S, G): read times (m, size) and gains (m, size) or None, at
        times t (m,); ti (m,) are the index times (t moved towards the
        inside of the step) that select the side of an event."""
        raise NotImplementedError

    def arrival(self, b: float) -> np.ndarray:
        """First t > b with s_k(t) >= b, per channel: where a breakpoint
        at b reaches the channel's output."""
        raise NotImplementedError

    def check_step(self, t0: float, t1: float, s0: np.ndarray,
                   s1: np.ndarray, where: Callable[[int], str]) -> None:
        """Called for each accepted step with the read times at its ends
        (right side at t0, left side at t1)."""


class VaryingDelay(ChannelTiming):
    """tau(t): a delay that varies smoothly in time.

    Parameters
    ----------
    tau : callable
        ``tau(t)`` in seconds; a scalar, or one value per channel.  Called
        with an array of times of shape (m, 1) when it broadcasts (numpy
        functions do), else once per time.
    max_delay : float or array_like
        Bound: tau(t) <= max_delay (checked at every read).  It sets how
        much history is kept.
    min_delay : float or array_like, optional
        Known lower bound, tau(t) >= min_delay > 0 (checked).  Without it
        the least value of tau on a grid of 4096 times of the run is used,
        and a read below it is an error asking for `min_delay`.
    derivative : callable, optional
        tau'(t), exact; else a central difference of tau.
    correction : bool, optional
        Scale the read by sqrt(1 - tau'(t)): the correction that keeps a
        wave-variable channel passive under a time-varying delay (the
        energy leaving the channel then equals the energy that entered
        it, time-compressed).  Default False.
    breaks : array_like, optional
        Times the steps land on (e.g. switch times of the diagram around).

    Notes
    -----
    tau(t) <= 0 or tau'(t) >= 1 during a run is an error naming the
    channel and the time: tau' >= 1 would make the channel read backwards
    in time (a signal overtaking itself).  The condition tau' < 1 is
    checked where tau' is evaluated (with `derivative` or `correction`)
    and, always, as an increase of the read time over every step.
    """

    kind = "time-varying delay"

    def __init__(self, tau: Callable, max_delay: Any, *,
                 min_delay: Any = None, derivative: Callable | None = None,
                 correction: bool = False, breaks: Any = ()):
        if not callable(tau):
            raise TypeError(f"tau must be a callable tau(t); got "
                            f"{type(tau).__name__}")
        if derivative is not None and not callable(derivative):
            raise TypeError("derivative must be a callable tau'(t) or None")
        if not isinstance(correction, (bool, np.bool_)):
            raise TypeError(f"correction must be True or False; got "
                            f"{correction!r}")
        mx = real_array(max_delay, "max_delay").reshape(-1)
        self.size = int(mx.size)
        if self.size == 0:
            raise ValueError("max_delay must have at least one value")
        self.max_delay = _per_channel(mx, self.size, "max_delay",
                                      positive=True, allow_zero=False)
        self.min_delay = (np.zeros(self.size) if min_delay is None else
                          _per_channel(min_delay, self.size, "min_delay",
                                       positive=True, allow_zero=False))
        self.min_given = min_delay is not None
        if np.any(self.min_delay > self.max_delay):
            k = int(np.flatnonzero(self.min_delay > self.max_delay)[0])
            raise ValueError(f"min_delay[{k}] = {self.min_delay[k]:g} exceeds "
                             f"max_delay[{k}] = {self.max_delay[k]:g}")
        self.tau, self.derivative = tau, derivative
        self.correction = bool(correction)
        self.breaks = np.sort(real_array(breaks, "breaks").reshape(-1))
        self._vectorised: bool | None = None

    def with_correction(self, correction: bool = True) -> "VaryingDelay":
        """The same law with or without the sqrt(1 - tau') scaling."""
        new = object.__new__(VaryingDelay)
        new.__dict__.update(self.__dict__)
        new.correction = bool(correction)
        return new

    # evaluation of tau on rows of times, shape (m, size)
    def _eval(self, fn, t, what):
        t = np.asarray(t, dtype=float).reshape(-1)
        m = t.size
        if self._vectorised is not False:
            try:
                with np.errstate(all="ignore"):
                    v = np.asarray(fn(t[:, None]), dtype=float)
                v = np.broadcast_to(v, (m, self.size))
                self._vectorised = True
                return v
            except Exception:
                if self._vectorised:
                    raise
                self._vectorised = False
        rows = []
        for tj in t:
            v = np.asarray(fn(float(tj)), dtype=float).reshape(-1)
            if v.size not in (1, self.size):
                raise ValueError(
                    f"{what}(t) returned {v.size} values at t = {tj:.6g}; "
                    f"the law spans {self.size} channel(s) (one value, or "
                    "one per channel: give max_delay one value per channel)")
            rows.append(np.broadcast_to(v, (self.size,)))
        return np.array(rows).reshape(m, self.size)

    def delay_at(self, t):
        return self.values([float(t)])[0].copy()

    def values(self, t) -> np.ndarray:
        """tau at times t (m,), shape (m, size)."""
        return self._eval(self.tau, t, "tau")

    def slopes(self, t) -> np.ndarray:
        """tau' at times t (m,), shape (m, size)."""
        if self.derivative is not None:
            return self._eval(self.derivative, t, "derivative")
        t = np.asarray(t, dtype=float).reshape(-1)
        d = 1e-5 * np.maximum(1.0, np.abs(t))
        return (self.values(t + d) - self.values(t - d)) / (2 * d)[:, None]

    def realise(self, t0, t_end):
        return _RealisedVarying(self, float(t0), float(t_end))


class _RealisedVarying(Realised):
    has_gain = False

    def __init__(self, law: VaryingDelay, t0, t_end):
        self.law = law
        self.has_gain = law.correction
        self.max_age = law.max_delay.copy()
        if law.min_given:
            self.min_age = law.min_delay.copy()
        else:
            grid = np.linspace(t0, t_end, 4096)
            d = law.values(grid)
            self._check(grid, d, lambda k: f"channel {k}", bounds=False)
            self.min_age = np.min(d, axis=0) * (1 - 1e-9)
        b = law.breaks
        self.events = b[(b > t0) & (b < t_end)]
        self.where: Callable[[int], str] = lambda k: f"channel {k}"

    def _check(self, t, d, where, bounds=True):
        law = self.law
        bad = ~np.isfinite(d) | (d <= 0)
        if bad.any():
            r, k = np.argwhere(bad)[0]
            raise ValueError(f"{where(k)}: the time-varying delay tau(t) = "
                             f"{d[r, k]:.6g} at t = {t[r]:.6g}; a delay must "
                             "be finite and > 0")
        if not bounds:
            return
        over = d > law.max_delay * (1 + 1e-12)
        if over.any():
            r, k = np.argwhere(over)[0]
            raise ValueError(f"{where(k)}: tau(t) = {d[r, k]:.6g} at t = "
                             f"{t[r]:.6g} exceeds max_delay = "
                             f"{law.max_delay[k]:.6g}; raise max_delay")
        under = d < self.min_age * (1 - 1e-12)
        if under.any():
            r, k = np.argwhere(under)[0]
            hint = ("min_delay" if law.min_given else
                    "the least delay found on a grid of the run; give "
                    "min_delay")
            raise ValueError(f"{where(k)}: tau(t) = {d[r, k]:.6g} at t = "
                             f"{t[r]:.6g} is below {self.min_age[k]:.6g} "
                             f"({hint})")

    def _check_slope(self, t, dd, where):
        bad = dd >= 1.0
        if bad.any():
            r, k = np.argwhere(bad)[0]
            raise ValueError(f"{where(k)}: tau'(t) = {dd[r, k]:.6g} >= 1 at "
                             f"t = {t[r]:.6g}: the channel would read "
                             "backwards in time (a delay must grow slower "
                             "than time passes)")

    def read(self, t, ti):
        t = np.asarray(t, dtype=float).reshape(-1)
        d = self.law.values(t)
        self._check(t, d, self.where)
        S = t[:, None] - d
        if not self.law.correction:
            if self.law.derivative is not None:
                self._check_slope(t, self.law.slopes(t), self.where)
            return S, None
        dd = self.law.slopes(t)
        self._check_slope(t, dd, self.where)
        return S, np.sqrt(1.0 - dd)

    def check_step(self, t0, t1, s0, s1, where):
        bad = s1 <= s0
        if t1 > t0 and bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{where(k)}: tau'(t) >= 1 in [{t0:.6g}, "
                             f"{t1:.6g}] (the read time went from "
                             f"{s0[k]:.6g} to {s1[k]:.6g}): the channel would "
                             "read backwards in time")

    def arrival(self, b):
        law = self.law
        lo = np.full(law.size, b) + self.min_age
        hi = np.full(law.size, b) + self.max_age
        # s(t) = t - tau(t) increases (tau' < 1): bisection on s(t) - b
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            s = mid - np.diagonal(law.values(mid)) if law.size > 1 else \
                mid - law.values(mid)[:, 0]
            below = s < b
            lo = np.where(below, mid, lo)
            hi = np.where(below, hi, mid)
            if np.all(hi - lo <= 1e-14 * np.maximum(1.0, np.abs(hi))):
                break
        return hi


class PiecewiseDelay(ChannelTiming):
    """A delay constant between switch times: tau(t) = delays[j] for
    times[j] <= t < times[j + 1] (delays[0] before times[0]).

    Parameters
    ----------
    times : array_like
        Increasing switch times.
    delays : array_like
        One delay per interval, shape (len(times),), or per interval and
        channel, shape (len(times), size).

    Notes
    -----
    At a switch the read time jumps: forwards when the delay shrinks
    (values in between are skipped), backwards when it grows (values are
    repeated), as a channel whose route changes.  The steps land on the
    switch times.
    """

    kind = "switched delay"

    def __init__(self, times: Any, delays: Any):
        T = real_array(times, "times").reshape(-1)
        if T.size == 0 or not np.all(np.isfinite(T)) or np.any(
                np.diff(T) <= 0):
            raise ValueError("times must be a non-empty, finite, strictly "
                             f"increasing sequence; got {T}")
        D = real_array(delays, "delays")
        if D.ndim == 1:
            D = D[:, None]
        if D.ndim != 2 or D.shape[0] != T.size:
            raise ValueError(f"delays must have one row per switch time "
                             f"({T.size}), one column per channel; got "
                             f"shape {D.shape}")
        if not np.all(np.isfinite(D)) or np.any(D <= 0):
            r, k = np.argwhere(~np.isfinite(D) | (D <= 0))[0]
            raise ValueError(f"delays[{r}, {k}] = {D[r, k]} must be finite "
                             "and > 0")
        self.times, self.delays = T, D
        self.size = D.shape[1]
        self.min_delay = D.min(axis=0)
        self.max_delay = D.max(axis=0)

    def delay_at(self, t):
        j = max(int(np.searchsorted(self.times, t, side="right")) - 1, 0)
        return self.delays[j].copy()

    def realise(self, t0, t_end):
        return _RealisedPiecewise(self, float(t0), float(t_end))


class _RealisedPiecewise(Realised):
    jumps_back = True

    def __init__(self, law: PiecewiseDelay, t0, t_end):
        self.law = law
        T = law.times
        self.events = T[(T > t0) & (T < t_end)]
        self.min_age, self.max_age = law.min_delay, law.max_delay

    def _index(self, ti):
        return np.clip(np.searchsorted(self.law.times, ti, side="right") - 1,
                       0, None)

    def read(self, t, ti):
        t = np.asarray(t, dtype=float).reshape(-1)
        D = self.law.delays[self._index(np.asarray(ti).reshape(-1))]
        return t[:, None] - D, None

    def arrival(self, b):
        law = self.law
        T = np.concatenate([[-np.inf], law.times[1:], [np.inf]])
        best = np.full(law.size, np.inf)
        for j in range(law.times.size):
            cand = np.maximum(T[j], b + law.delays[j])
            ok = (cand < T[j + 1]) & (cand < best)
            best = np.where(ok, cand, best)
        return best


@dataclass(frozen=True)
class GilbertElliott:
    """Bursty packet loss: a two-state Markov chain (good, bad) stepped at
    every packet, losing packets with probability `loss_good` in the good
    state and `loss_bad` in the bad one.

    Parameters
    ----------
    p_good_bad, p_bad_good : float
        Transition probabilities per packet (good to bad, bad to good).
    loss_good, loss_bad : float, optional
        Loss probabilities in each state (default 0 and 1: the Gilbert
        model).

    Notes
    -----
    The chain starts from its stationary distribution; the mean loss rate
    is ``(p_bad_good loss_good + p_good_bad loss_bad) / (p_good_bad +
    p_bad_good)`` and the mean burst length in the bad state
    ``1 / p_bad_good`` packets.
    """

    p_good_bad: float
    p_bad_good: float
    loss_good: float = 0.0
    loss_bad: float = 1.0

    def __post_init__(self):
        for f in ("p_good_bad", "p_bad_good", "loss_good", "loss_bad"):
            object.__setattr__(self, f, _probability(getattr(self, f), f))
        if self.p_good_bad + self.p_bad_good == 0:
            raise ValueError("p_good_bad and p_bad_good are both 0: the "
                             "chain never moves; give a Bernoulli loss "
                             "probability instead")

    @property
    def mean_loss(self) -> float:
        """Stationary loss rate."""
        a, b = self.p_good_bad, self.p_bad_good
        return (b * self.loss_good + a * self.loss_bad) / (a + b)

    def draw(self, rng: np.random.Generator, shape) -> np.ndarray:
        """Lost flags of shape (channels, packets)."""
        nch, npk = shape
        a, b = self.p_good_bad, self.p_bad_good
        bad = rng.random(nch) < a / (a + b)
        u = rng.random((nch, npk))
        v = rng.random((nch, npk))
        lost = np.empty((nch, npk), dtype=bool)
        for j in range(npk):
            lost[:, j] = v[:, j] < np.where(bad, self.loss_bad,
                                            self.loss_good)
            bad = np.where(bad, u[:, j] >= b, u[:, j] < a)
        return lost


class SampledChannel(ChannelTiming):
    """A sampled network link: zero-order hold, delay, jitter, packet loss.

    The entry z is sent at t_j = offset + j period; packet j reaches the
    receiver at t_j + delay + jitter_j (jitter_j uniform on [0, jitter]),
    unless it is lost.  The receiver holds the newest packet received
    (a packet overtaken by a newer one is dropped).  On a lost packet it
    holds the last value (``on_loss='hold'``) or outputs zero from the
    lost packet's arrival time until the next one arrives
    (``on_loss='zero'``: the passive choice for wave variables).

    Parameters
    ----------
    period : float
        Sampling period (> 0).
    delay : float, optional
        Transport delay of each packet (>= 0; default 0).
    offset : float, optional
        Time of one sampling instant (default 0).
    jitter : float, optional
        Largest extra delay of a packet (>= 0; default 0).
    loss : float or GilbertElliott, optional
        Bernoulli loss probability in [0, 1], or a burst model.
    on_loss : {'hold', 'zero'}, optional
    seed : int, optional
        Seed of the jitter and loss draws (one stream per law, all its
        channels drawn from it).  Without one a seed is drawn and kept in
        ``.seed``, so that any run can be repeated.
    size : int, optional
        Number of channels (independent draws each).

    Notes
    -----
    Packets received by t0 come from the initial history and none of them
    is lost.  A held value is as old as the run makes it: the history
    kept covers the realised largest age.
    """

    kind = "sampled channel"

    def __init__(self, period: float, *, delay: float = 0.0,
                 offset: float = 0.0, jitter: float = 0.0,
                 loss: float | GilbertElliott = 0.0, on_loss: str = "hold",
                 seed: int | None = None, size: int = 1):
        self.period = _positive(period, "sampling period")
        self.delay = _positive(delay, "delay", allow_zero=True)
        self.offset = float(real_array(offset, "offset"))
        if not np.isfinite(self.offset):
            raise ValueError("offset must be finite")
        self.jitter = _positive(jitter, "jitter", allow_zero=True)
        if isinstance(loss, GilbertElliott):
            self.loss: float | GilbertElliott = loss
        else:
            self.loss = _probability(loss, "loss probability")
        if on_loss not in ("hold", "zero"):
            raise ValueError(f"on_loss must be 'hold' or 'zero'; got "
                             f"{on_loss!r}")
        self.on_loss = on_loss
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) \
                or size < 1:
            raise ValueError(f"size must be a whole number >= 1; got {size!r}")
        self.size = int(size)
        if seed is None:
            seed = int(np.random.SeedSequence().generate_state(1)[0])
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise TypeError(f"seed must be an int; got {seed!r}")
        self.seed = int(seed)
        self.min_delay = np.full(self.size, self.delay)
        lossy = (self.loss != 0.0) and on_loss == "hold"
        self.max_delay = np.full(self.size, np.inf if lossy else
                                 self.delay + self.jitter + self.period)

    @property
    def bound(self):
        return np.full(self.size, self.delay + self.jitter + self.period)

    def delay_at(self, t):
        return np.full(self.size, self.delay)

    @property
    def lossy(self) -> bool:
        return not (isinstance(self.loss, float) and self.loss == 0.0)

    def realise(self, t0, t_end):
        return _RealisedSampled(self, float(t0), float(t_end))


class _RealisedSampled(Realised):
    jumps_back = False

    def __init__(self, law: SampledChannel, t0, t_end):
        self.law = law
        P, d, J = law.period, law.delay, law.jitter
        j0 = int(np.floor((t0 - law.offset - d - J) / P)) - 1
        j1 = int(np.ceil((t_end - law.offset - d) / P)) + 1
        send = law.offset + P * np.arange(j0, j1 + 1)
        n, npk = law.size, send.size
        rng = np.random.default_rng(law.seed)
        arrive = send + d + (J * rng.random((n, npk)) if J > 0 else
                             np.zeros((n, npk)))
        if isinstance(law.loss, GilbertElliott):
            lost = law.loss.draw(rng, (n, npk))
        elif law.loss > 0:
            lost = rng.random((n, npk)) < law.loss
        else:
            lost = np.zeros((n, npk), dtype=bool)
        lost &= arrive > t0
        self.lost_fraction = float(lost[arrive > t0].mean()) if np.any(
            arrive > t0) else 0.0
        zero = law.on_loss == "zero"
        self.has_gain = zero and law.lossy
        ev_t, ev_s, ev_g = [], [], []
        for k in range(n):
            order = np.argsort(arrive[k], kind="stable")
            a, ls = arrive[k][order], lost[k][order]
            s_pk = send[order]
            # state at t0: the newest packet arrived by then
            got = a <= t0
            cur = float(s_pk[got].max()) if got.any() else float(send[0])
            ts, ss, gs = [-np.inf], [cur], [1.0]
            newest = cur
            for aj, sj, lj in zip(a[~got], s_pk[~got], ls[~got]):
                if sj <= newest or aj >= t_end:
                    continue
                newest = sj
                if lj:
                    if zero and gs[-1] != 0.0:
                        g, s = 0.0, ss[-1]
                    else:
                        continue
                else:
                    g, s = 1.0, sj
                if ts[-1] == aj:
                    ss[-1], gs[-1] = s, g
                else:
                    ts.append(aj)
                    ss.append(s)
                    gs.append(g)
            ev_t.append(np.array(ts))
            ev_s.append(np.array(ss))
            ev_g.append(np.array(gs))
        L = max(e.size for e in ev_t)
        self.ev_t = np.full((n, L + 1), np.inf)
        self.ev_s = np.zeros((n, L))
        self.ev_g = np.ones((n, L))
        for k in range(n):
            m = ev_t[k].size
            self.ev_t[k, :m] = ev_t[k]
            self.ev_s[k, :m] = ev_s[k]
            self.ev_s[k, m:] = ev_s[k][-1]
            self.ev_g[k, :m] = ev_g[k]
        self.shared = n == 1 or bool(np.all(self.ev_t == self.ev_t[0]))
        ev = self.ev_t[:, 1:]
        self.events = np.unique(ev[np.isfinite(ev)])
        # ages: t - s(t) is largest just before each event and at t_end
        ends = np.minimum(self.ev_t[:, 1:], t_end)
        age = np.where(np.isfinite(self.ev_t[:, :-1]) | (np.arange(L) == 0),
                       ends - self.ev_s, -np.inf)
        self.max_age = np.maximum(np.max(age, axis=1), d) * (1 + 1e-12) \
            + 1e-12
        self.min_age = np.full(n, d)
        self.cur = np.zeros(n, dtype=np.int64)

    def _locate(self, ti):
        """Interval index per channel at index time ti (cursor walk)."""
        cur, ev = self.cur, self.ev_t
        rows = np.arange(cur.size)
        back = ev[rows, cur] > ti
        if back.any():
            cur[back] = np.sum(ev[back] <= ti, axis=1) - 1
        while True:
            move = ev[rows, cur + 1] <= ti
            if not move.any():
                return cur
            cur += move

    def read(self, t, ti):
        ti = np.asarray(ti, dtype=float).reshape(-1)
        m, n = ti.size, self.law.size
        rows = np.arange(n)
        c0 = self._locate(ti[0]).copy()
        nxt = self.ev_t[rows, c0 + 1]
        if np.all(ti[1:] < nxt.min()) and np.all(ti[1:] >= ti[0]):
            S = np.broadcast_to(self.ev_s[rows, c0], (m, n))
            G = np.broadcast_to(self.ev_g[rows, c0], (m, n)) \
                if self.has_gain else None
            return S, G
        S, G = np.empty((m, n)), np.empty((m, n))
        for r in range(m):
            c = np.sum(self.ev_t[:, :-1] <= ti[r], axis=1) - 1
            S[r], G[r] = self.ev_s[rows, c], self.ev_g[rows, c]
        return S, (G if self.has_gain else None)

    def arrival(self, b):
        # the first event whose read time is >= b
        ok = (self.ev_s >= b) & np.isfinite(self.ev_t[:, :-1])
        first = np.where(ok.any(axis=1), np.argmax(ok, axis=1), -1)
        out = np.full(self.law.size, np.inf)
        has = first >= 0
        out[has] = np.maximum(self.ev_t[np.flatnonzero(has), first[has]], b)
        return out


# --------------------------------------------------------------------------
# factories
# --------------------------------------------------------------------------
def varying_delay(tau: Callable, max_delay: Any, *, min_delay: Any = None,
                  derivative: Callable | None = None,
                  correction: bool = False, breaks: Any = ()
                  ) -> VaryingDelay:
    """A time-varying delay law tau(t) (see `VaryingDelay`), to give to
    `delay`, to a wave channel or to a network's links.

    Examples
    --------
    >>> import numpy as np, wavecontrol as wc
    >>> law = wc.varying_delay(lambda t: 0.2 + 0.1 * np.sin(t),
    ...                        max_delay=0.3, min_delay=0.1)
    >>> D = wc.delay(law)
    >>> D.delays                          # the bound stands for the law
    array([0.3])
    """
    return VaryingDelay(tau, max_delay, min_delay=min_delay,
                        derivative=derivative, correction=correction,
                        breaks=breaks)


def piecewise_delay(times: Any, delays: Any) -> PiecewiseDelay:
    """A delay constant between switch times (see `PiecewiseDelay`)."""
    return PiecewiseDelay(times, delays)


def sampled(period: float, *, delay: float = 0.0, offset: float = 0.0,
            jitter: float = 0.0, loss: float | GilbertElliott = 0.0,
            on_loss: str = "hold", seed: int | None = None,
            size: int = 1) -> SampledChannel:
    """A sampled, lossy link (see `SampledChannel`).

    Examples
    --------
    >>> import wavecontrol as wc
    >>> link = wc.sampled(0.01, delay=0.05, loss=0.1, on_loss='zero',
    ...                   seed=1)
    >>> wc.delay(link).nchannels
    1
    """
    return SampledChannel(period, delay=delay, offset=offset, jitter=jitter,
                          loss=loss, on_loss=on_loss, seed=seed, size=size)


# --------------------------------------------------------------------------
# channel lists: constant delays (floats) and timed channels
# --------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class TimedChannel:
    """Channel `index` of a timing law."""
    law: ChannelTiming
    index: int

    def __float__(self) -> float:
        return float(self.law.bound[self.index])


def channel_list(delays: np.ndarray, timing) -> list:
    """The per-channel entries (float, or TimedChannel) of a system."""
    if timing is None:
        return delays.tolist()
    return [float(d) if tm is None else tm for d, tm in zip(delays, timing)]


def split_channel_delays(delays: Any):
    """(floats or None, timing tuple or None): a channel list, with timed
    entries (TimedChannel, or a law spanning its channels) split out.
    Returns (None, None) when there is no timed entry (the caller checks
    the floats as before)."""
    if isinstance(delays, ChannelTiming):
        delays = [delays]
    if isinstance(delays, np.ndarray) and delays.dtype != object:
        return None, None
    if not isinstance(delays, (list, tuple, np.ndarray)):
        return None, None
    items = list(np.asarray(delays, dtype=object).reshape(-1)) if \
        isinstance(delays, np.ndarray) else list(delays)
    if not any(isinstance(e, (TimedChannel, ChannelTiming)) for e in items):
        return None, None
    vals, timing = [], []
    for e in items:
        if isinstance(e, ChannelTiming):
            for j in range(e.size):
                vals.append(float(e.bound[j]))
                timing.append(TimedChannel(e, j))
        elif isinstance(e, TimedChannel):
            vals.append(float(e))
            timing.append(e)
        else:
            vals.append(e)
            timing.append(None)
    return vals, tuple(timing)
