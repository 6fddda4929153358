"""The pure-delay block: `delay`, y(t) = u(t - T), with constant delays
or channel timing laws."""

from __future__ import annotations

from typing import Any

import numpy as np
import control as ct

from .arrays import is_scalar
from .checks import _signal_count, check_delays
from .delaysys import DelaySystem
from .join import CHANNEL_IN, CHANNEL_OUT, _channel_labels
from .timing import ChannelTiming, TimedChannel, VaryingDelay

__all__ = ["delay"]


def delay(T: Any, inputs: int | str | list[str] = 1,
          outputs: int | str | list[str] | None = None,
          name: str | None = None,
          dt: float | bool | None = None, *,
          max_delay: Any = None, min_delay: Any = None) -> DelaySystem:
    """A pure transport delay block, y(t) = u(t - T), of any width.

    Parameters
    ----------
    T : float, array_like, callable or timing law
        Delay in seconds (> 0 and finite); one value for all signals or one
        per signal.  In discrete time (`dt` given) T counts samples and must
        be a whole number; the delay is then exact.  ``T = 0`` gives a
        pass-through (y = u) without delay channel, so that sweeps of the
        delay down to zero stay valid; note that a loop closed through a
        zero delay is algebraic.  A callable ``T(t)`` is a time-varying
        delay (`max_delay` is then required, see `varying_delay`); a timing
        law (`varying_delay`, `piecewise_delay`, `sampled`) spanning one
        channel or one per signal gives those channels its timing.
    inputs : int or list of str, optional
        Number of signals or their names (default one signal, ``u[0]``).
    outputs : int or list of str, optional
        Output names (default ``y[i]``); must match the number of inputs.
    name : str, optional
        Block name, used in ``'name.signal'`` specifications.
    dt : float or True, optional
        Sampling time: makes a discrete-time delay of T samples.
    max_delay, min_delay : float or array_like, optional
        Bounds of a callable T (see `varying_delay`); refused otherwise.

    Returns
    -------
    DelaySystem
        Its core is the static gain ``y = w, z = u`` (a ``control.ss``), and
        each signal with T > 0 has one channel.

    Examples
    --------
    >>> import wavecontrol as wc
    >>> D = wc.delay(0.5, inputs=['e'], outputs=['ed'], name='D')
    >>> D.delays
    array([0.5])
    """
    in_labels = _signal_count(inputs, "u", "inputs")
    n = len(in_labels)
    out_labels = _signal_count(n if outputs is None else outputs, "y",
                               "outputs")
    if len(out_labels) != n:
        raise ValueError(f"delay: {n} inputs but {len(out_labels)} outputs; "
                         "a delay block has as many outputs as inputs")
    if dt is not None and not (dt is True or (is_scalar(dt) and dt > 0)):
        raise ValueError(f"dt must be a sampling time > 0 or True; got {dt!r}")
    if callable(T) and not isinstance(T, ChannelTiming):
        if max_delay is None:
            raise ValueError("a time-varying delay T(t) needs max_delay= "
                             "(a bound on T, which sets the history kept)")
        T = VaryingDelay(T, max_delay, min_delay=min_delay)
    elif max_delay is not None or min_delay is not None:
        raise ValueError("max_delay and min_delay bound a time-varying "
                         "delay T(t): give T as a callable, or drop them")
    if isinstance(T, TimedChannel):
        # one channel of a law (a network link): every signal reads it
        core = _delay_core(n, np.arange(n), in_labels, out_labels, name, {})
        return DelaySystem(core, [T] * n)
    if isinstance(T, ChannelTiming):
        if dt is not None:
            raise ValueError("a timing law needs a continuous-time delay "
                             "block: drop dt")
        if T.size not in (1, n):
            raise ValueError(f"delay: the timing law spans {T.size} "
                             f"channels for {n} signals; give a law of one "
                             "channel or one per signal")
        chans = [TimedChannel(T, 0 if T.size == 1 else i) for i in range(n)]
        core = _delay_core(n, np.arange(n), in_labels, out_labels, name, {})
        return DelaySystem(core, chans)
    tau = check_delays(T, dt=dt if dt is not None else 0, what="delay T",
                       allow_zero=True)
    if tau.size == 1:
        tau = np.full(n, tau[0])
    elif tau.size != n:
        raise ValueError(f"delay: got {tau.size} delays for {n} signals; "
                         "give one delay or one per signal")
    chan = np.flatnonzero(tau > 0)
    kw = {} if dt is None else {"dt": dt}
    core = _delay_core(n, chan, in_labels, out_labels, name, kw)
    return DelaySystem._from_parts(core, tau[chan])


def _delay_core(n, chan, in_labels, out_labels, name, kw):
    """Static core of a delay block: y_i = w_c (delayed signals `chan`)
    or u_i (zero delay); z_c = u_i."""
    m = chan.size
    D = np.zeros((n + m, n + m))
    direct = np.setdiff1d(np.arange(n), chan)
    D[direct, direct] = 1.0
    D[chan, n + np.arange(m)] = 1.0
    D[n + np.arange(m), chan] = 1.0
    return ct.ss(np.zeros((0, 0)), np.zeros((0, n + m)),
                 np.zeros((n + m, 0)), D,
                 inputs=in_labels + _channel_labels(CHANNEL_IN, m),
                 outputs=out_labels + _channel_labels(CHANNEL_OUT, m),
                 name=name, **kw)
