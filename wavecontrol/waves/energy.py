"""Energy of a wave channel and the paper's differential length V.

Both are read off simulated responses of a `CoupledSystem` (from
`wavecontrol.couple`, built with ``wave_outputs=True``), whose outputs carry
the waves: at node 1 the received ``u21`` and the sent ``v12``, at node 2
``u12`` and ``v21`` (paper's notation, u received, v sent).

- `channel_energy`: the power a node puts into the channel is
  ``(v^T v - u^T u) / 2`` at its port (for the scattering form this is
  ``-xdot^T F``, mechanical power); the stored energy is its integral plus
  what the lines held at t0.  Passivity: it never becomes negative.
- `differential_length`: Section 2.3's
  ``V = k21/2 |dx1|^2 + k12/2 |dx2|^2 + V12 / 2`` with
  ``V12 = int_0^t (|dv12|^2 - |du12|^2 + |dv21|^2 - |du21|^2)``, the
  virtual displacements replaced by the difference of two trajectories.
"""

from __future__ import annotations

from typing import Any

from dataclasses import dataclass

import numpy as np
import control as ct
from scipy.integrate import cumulative_simpson

from .channels import CoupledSystem
from ..sim.simulate import core_evaluator

__all__ = ["ChannelEnergy", "DifferentialLength", "channel_energy",
           "differential_length"]


def _cumint(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Cumulative integral from t[0]: Simpson's rule (scipy), trapezoidal
    for fewer than three points."""
    if t.size >= 3:
        return cumulative_simpson(y, x=t, initial=0.0)
    out = np.zeros_like(t, dtype=float)
    if t.size > 1:
        out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def _check_sys(sys, fname: str) -> CoupledSystem:
    if not isinstance(sys, CoupledSystem):
        raise TypeError(f"{fname}: sys must be the CoupledSystem the response "
                        f"was simulated from (wavecontrol.couple); got "
                        f"{type(sys).__name__}")
    if sys.wave_labels is None:
        raise ValueError(f"{fname}: '{sys.name}' was built with "
                         "wave_outputs=False, so its responses carry no "
                         "waves; rebuild it with couple(..., "
                         "wave_outputs=True)")
    return sys


def _signals(resp, sys: CoupledSystem, fname: str, what: str):
    if not isinstance(resp, ct.TimeResponseData):
        raise TypeError(f"{fname}: {what} must be a control.TimeResponseData "
                        f"(from wavecontrol.simulate); got "
                        f"{type(resp).__name__}")
    t = np.asarray(resp.t, dtype=float).reshape(-1)
    labels = list(resp.output_labels)
    if labels != list(sys.output_labels) or np.size(resp.x) != \
            sys.nstates * t.size:
        raise ValueError(
            f"{fname}: {what} is not a response of '{sys.name}': its outputs "
            f"{labels[:4]}... and {np.size(resp.x) // max(t.size, 1)} states "
            f"differ from the system's {list(sys.output_labels)[:4]}... and "
            f"{sys.nstates} (simulate sys itself; a response made with "
            "squeeze or transpose is read as simulate returns it by default)")
    Y = np.asarray(resp.y, dtype=float).reshape(len(labels), -1)
    if Y.shape[1] != t.size:
        raise ValueError(f"{fname}: {what} has {Y.shape[1]} output samples "
                         f"for {t.size} times")
    waves = {}
    for base, labs in sys.wave_labels.items():
        missing = [lab for lab in labs if lab not in labels]
        if missing:
            raise ValueError(
                f"{fname}: {what} has no output {missing[0]!r}: it is not a "
                f"response of '{sys.name}' (outputs {labels[:6]}...)")
        waves[base] = Y[[labels.index(lab) for lab in labs]]
    return t, waves


# ---------------------------------------------------------------------------
# channel energy
# ---------------------------------------------------------------------------
@dataclass(repr=False)
class ChannelEnergy:
    """Energy stored in a wave channel along a response.

    Attributes
    ----------
    time : ndarray
        The response's times.
    energy : ndarray
        ``initial_energy + int_t0^t (P1 + P2)``: energy in the channel.
    power : ndarray, shape (2, len(time))
        Power into the channel at node 1's port, ``(|v12|^2 - |u21|^2)/2``,
        and at node 2's, ``(|v21|^2 - |u12|^2)/2``.
    initial_energy : float
        What the lines held at t0: ``sum_k int |z_k|^2 / 2`` over each
        line's delay window.
    form : str
        The channel's wave form.
    """

    time: np.ndarray
    energy: np.ndarray
    power: np.ndarray
    initial_energy: float
    form: str

    @property
    def min_energy(self) -> float:
        """Smallest stored energy along the response."""
        return float(np.min(self.energy))

    def __repr__(self) -> str:
        return (f"<ChannelEnergy ({self.form} form) over [{self.time[0]:g}, "
                f"{self.time[-1]:g}] s: initial {self.initial_energy:.4g}, "
                f"min {self.min_energy:.4g}, final {self.energy[-1]:.4g}>")

    def plot(self, ax=None):
        """Plot stored energy and port powers; returns the matplotlib axes."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots()
        ax.plot(self.time, self.energy, label="stored energy")
        ax.plot(self.time, self.power[0], "--", lw=0.8,
                label="power in, port 1")
        ax.plot(self.time, self.power[1], ":", lw=0.8,
                label="power in, port 2")
        ax.set_xlabel("time (s)")
        ax.legend()
        return ax


def _line_energy(sys: CoupledSystem, zfun, t0: float) -> float:
    """sum over the channel's delay lines of int_{t0-tau}^{t0} z^2 / 2."""
    off = sys.channel_offset
    ch = sys.channel
    m = ch.nchannels
    tau = np.asarray(sys.delays[off:off + m], dtype=float).copy()
    timing = sys.timing
    for k in range(m):
        tc = None if timing is None else timing[off + k]
        if tc is not None:
            # a timed line holds what was sent over its delay at t0
            tau[k] = tc.law.delay_at(t0)[tc.index]
    nodes, weights = np.polynomial.legendre.leggauss(16)
    total = 0.0
    for k in range(m):
        a = t0 - tau[k]
        # 8 panels of 16-point Gauss-Legendre per line
        edges = np.linspace(a, t0, 9)
        for lo, hi in zip(edges[:-1], edges[1:]):
            s = 0.5 * (hi - lo) * nodes + 0.5 * (hi + lo)
            vals = np.array([zfun(si)[off + k] for si in s])
            total += 0.5 * (hi - lo) * np.sum(weights * vals ** 2) / 2.0
    return float(total)


def channel_energy(response: ct.TimeResponseData, sys: CoupledSystem, *,
                   channel_history: Any = None,
                   initial_energy: float | None = None) -> ChannelEnergy:
    """Energy stored in the wave channel of `sys` along `response`.

    Parameters
    ----------
    response : control.TimeResponseData
        From ``wavecontrol.simulate(sys, ...)``.  The power is integrated
        with Simpson's rule on its time points: give a fine grid.
    sys : CoupledSystem
        The system simulated (built with ``wave_outputs=True``).
    channel_history : scalar, array_like or callable, optional
        The ``channel_history`` given to `simulate`, to count the energy
        that the lines held at t0.  Default: simulate's default history
        (from the state held at ``response.states[:, 0]``; for the
        scattering form at rest, the empty line).
    initial_energy : float, optional
        The energy in the lines at t0, overriding `channel_history`.

    Returns
    -------
    ChannelEnergy
        `time`, `energy`, per-port `power`, `initial_energy`;
        `~ChannelEnergy.plot`.

    Raises
    ------
    TypeError, ValueError
        For a sys that is not a CoupledSystem with wave outputs, a response
        without its waves, or a non-finite / negative initial energy.

    Notes
    -----
    With u received and v sent at each port, the power into the channel at
    a port is ``(v^T v - u^T u) / 2`` (paper's notation).  In Niemeyer &
    Slotine's notation, where the master sends ``u_m`` and receives
    ``v_m``, the same power reads ``(u_m^T u_m - v_m^T v_m) / 2``.  The
    stored energy equals the energy in transit, ``sum over lines of
    int_{t-T}^t |v|^2 / 2``, which is >= 0: a negative value means a
    quadrature error (too coarse a grid).  Simpson's rule (scipy's
    ``cumulative_simpson``) is fourth order for smooth power but only first
    order across a jump of a wave, which reflecting forms started from an
    inconsistent history have at every round trip: use `rest_history` or a
    fine grid there.
    """
    fname = "channel_energy"
    sys = _check_sys(sys, fname)
    t, w = _signals(response, sys, fname, "response")
    P1 = 0.5 * (np.sum(w["v12"] ** 2, 0) - np.sum(w["u21"] ** 2, 0))
    P2 = 0.5 * (np.sum(w["v21"] ** 2, 0) - np.sum(w["u12"] ** 2, 0))
    t0 = float(t[0])
    if initial_energy is not None:
        try:
            E0 = float(initial_energy)
        except (TypeError, ValueError):
            raise TypeError(f"{fname}: initial_energy must be a number; got "
                            f"{initial_energy!r}") from None
        if not np.isfinite(E0) or E0 < 0:
            raise ValueError(f"{fname}: initial_energy must be finite and >= "
                             f"0 (energy in the lines at t0); got {E0}")
    elif sys.channel.nchannels == 0:
        E0 = 0.0
    else:
        nd = sys.nchannels
        if channel_history is None:
            x0 = np.asarray(response.x, dtype=float).reshape(
                sys.nstates, -1)[:, 0]
            _, out = core_evaluator(sys.core)
            zero_u, zero_w = np.zeros(sys.ninputs), np.zeros(nd)
            zc = np.asarray(out(t0, x0, zero_u, zero_w))[sys.noutputs:]

            def zfun(s):
                return zc
        elif callable(channel_history):
            def zfun(s):
                v = np.asarray(channel_history(s), dtype=float).reshape(-1)
                if v.size != nd:
                    raise ValueError(f"{fname}: channel_history(t) returned "
                                     f"{v.size} values; '{sys.name}' has "
                                     f"{nd} channels")
                return v
        else:
            zc = np.asarray(channel_history, dtype=float)
            zc = np.full(nd, float(zc)) if zc.ndim == 0 else zc.reshape(-1)
            if zc.size != nd:
                raise ValueError(f"{fname}: channel_history has {zc.size} "
                                 f"values; '{sys.name}' has {nd} channels")

            def zfun(s):
                return zc
        E0 = _line_energy(sys, zfun, t0)
    energy = E0 + _cumint(P1 + P2, t)
    return ChannelEnergy(t, energy, np.vstack([P1, P2]), E0,
                         sys.channel.form)


# ---------------------------------------------------------------------------
# differential length
# ---------------------------------------------------------------------------
@dataclass(repr=False)
class DifferentialLength:
    """The differential length V of Section 2.3 along two trajectories.

    Attributes
    ----------
    time : ndarray
    V : ndarray
        ``nodes[0] + nodes[1] + channel``.
    nodes : ndarray, shape (2, len(time))
        ``w1/2 |dx1|^2`` and ``w2/2 |dx2|^2`` (dx: state differences).
    channel : ndarray
        ``V12 / 2 = int_t0^t sum (|dv|^2 - |du|^2) / 2``.
    weights : tuple of float
        (w1, w2): (k21, k12) for the simplified forms, (2 k21, 2 k12) for
        'original', (1, 1) for 'scattering'.
    """

    time: np.ndarray
    V: np.ndarray
    nodes: np.ndarray
    channel: np.ndarray
    weights: tuple

    @property
    def max_increase(self) -> float:
        """Largest increase of V between consecutive time points (<= 0 when
        V is non-increasing on the grid)."""
        return float(np.max(np.diff(self.V))) if self.V.size > 1 else 0.0

    def __repr__(self) -> str:
        return (f"<DifferentialLength over [{self.time[0]:g}, "
                f"{self.time[-1]:g}] s: V from {self.V[0]:.4g} to "
                f"{self.V[-1]:.4g}, largest step increase "
                f"{self.max_increase:.3g}; weights {self.weights}>")

    def plot(self, ax=None):
        """Plot V and its parts; returns the matplotlib axes."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots()
        ax.plot(self.time, self.V, label="V")
        ax.plot(self.time, self.nodes[0], "--", lw=0.8, label="node 1 term")
        ax.plot(self.time, self.nodes[1], "--", lw=0.8, label="node 2 term")
        ax.plot(self.time, self.channel, ":", lw=0.8, label="channel term")
        ax.set_xlabel("time (s)")
        ax.legend()
        return ax


def differential_length(response_a: ct.TimeResponseData,
                        response_b: ct.TimeResponseData,
                        sys: CoupledSystem) -> DifferentialLength:
    """The paper's V along two responses of the same coupled system.

    Parameters
    ----------
    response_a, response_b : control.TimeResponseData
        Two responses of `sys` (e.g. from different initial conditions) on
        the same time points.
    sys : CoupledSystem
        The system (built with ``wave_outputs=True``).

    Returns
    -------
    DifferentialLength
        ``V(t) = w1/2 |dx1|^2 + w2/2 |dx2|^2 + 1/2 int_t0^t (|dv12|^2 -
        |du12|^2 + |dv21|^2 - |du21|^2)`` with ``d = a - b``; ``w = k`` as in
        the paper for the simplified forms.

    Raises
    ------
    TypeError, ValueError
        For responses that are not of `sys`, or on different time points.

    Notes
    -----
    The virtual displacement is approximated by the difference of two
    trajectories.  Because the channel is linear, the paper's identity
    ``V12 = int (|dv|^2 - |du|^2)`` holds for finite differences too, so
    for node dynamics contracting in the identity metric (``dx^T (f(a) -
    f(b)) <= 0``) V is non-increasing exactly, and a numerical increase
    measures the integration and quadrature error (Simpson's rule on the
    response's time points).  V may become negative: the paper subtracts
    the line contents at t0, so only ``V >= -(1/2) (int_{-T12}^0 |dv12|^2 +
    int_{-T21}^0 |dv21|^2)`` is guaranteed.  dx are the nodes' full state
    vectors, as in
    the paper.
    """
    fname = "differential_length"
    sys = _check_sys(sys, fname)
    ta, wa = _signals(response_a, sys, fname, "response_a")
    tb, wb = _signals(response_b, sys, fname, "response_b")
    scale = 1.0 + float(np.max(np.abs(ta), initial=0.0))
    if ta.shape != tb.shape or not np.allclose(ta, tb, rtol=0,
                                               atol=1e-12 * scale):
        raise ValueError(f"{fname}: the two responses must share their time "
                         "points (simulate both on the same timepts)")
    nx = sys.nstates
    Xa = np.asarray(response_a.x, dtype=float).reshape(nx, -1)
    Xb = np.asarray(response_b.x, dtype=float).reshape(nx, -1)
    if Xa.shape[1] != ta.size or Xb.shape[1] != tb.size:
        raise ValueError(f"{fname}: the responses must carry the states of "
                         f"'{sys.name}' ({nx} states)")
    dX = Xa - Xb
    s1, s2 = sys.state_slices
    w1, w2 = sys.channel.weights
    nodes = np.vstack([0.5 * w1 * np.sum(dX[s1] ** 2, 0),
                       0.5 * w2 * np.sum(dX[s2] ** 2, 0)])
    d = {k: wa[k] - wb[k] for k in wa}
    integrand = 0.5 * (np.sum(d["v12"] ** 2, 0) - np.sum(d["u12"] ** 2, 0)
                       + np.sum(d["v21"] ** 2, 0) - np.sum(d["u21"] ** 2, 0))
    chan = _cumint(integrand, ta)
    return DifferentialLength(ta, nodes.sum(0) + chan, nodes, chan,
                              (float(w1), float(w2)))
