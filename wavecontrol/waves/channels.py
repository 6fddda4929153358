"""Wave-variable channels between two systems, and the closed diagram.

`wave_channel` joins the two node transforms of one form (`wavecontrol.waves`)
with two delay lines into a `DelaySystem`; `couple` closes it around two
user systems ``x_i' = f_i(x_i, t) + G tau``; `rest_history` gives the delay
lines a history consistent with the channel's algebra (what a reflecting
channel needs, see its Notes).

Sign conventions (Wang & Slotine, Section 2; subscript ``ij`` = from node i
to node j)::

    node 1 receives u21, sends v12, gets tau21:   x1' = f1 + G21 tau21
    node 2 receives u12, sends v21, gets tau12:   x2' = f2 + G12 tau12
    u12(t) = v12(t - T12),   u21(t) = v21(t - T21)
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from typing import Any, Sequence

import numpy as np
import control as ct

from ..core.delaysys import DelaySystem, check_delays
from ..core.delayblock import delay
from ..core.connect import interconnect
from ..core.timing import ChannelTiming, VaryingDelay
from .transforms import (REFLECTING_FORMS, WAVE_FORMS, check_gain_matrix,
                    check_positive)

__all__ = ["WaveChannel", "CoupledSystem", "wave_channel", "couple"]

#: Names of the channel's wave signals, in output order after the taus.
WAVE_SIGNALS = ("u21", "v12", "u12", "v21")


def _lab(base: str, n: int) -> list[str]:
    return [f"{base}[{i}]" for i in range(n)]


# ---------------------------------------------------------------------------
# wave_channel
# ---------------------------------------------------------------------------
class WaveChannel(DelaySystem):
    """A two-port wave-variable channel (a `DelaySystem`), see `wave_channel`.

    Attributes
    ----------
    form : str
        One of 'original', 'feedback', 'tau', 'negative', 'scattering'.
    G12, G21 : ndarray
        Coupling matrices of node 2 (n2 x p) and node 1 (n1 x p).
    k12, k21 : float or None
        Wave gains (None for 'scattering').
    b : float or None
        Wave impedance ('scattering' only).
    T12, T21 : ndarray
        Delays of the two lines, one per wave component (p,); the bound of
        a line with a timing law (the law is in `timing`).
    correction : bool
        Whether waves received through a time-varying delay are scaled by
        sqrt(1 - tau') (the passivity-preserving correction).
    n1, n2, p : int
        Coupling outputs of node 1 and node 2, wave components.
    reflecting : bool
        Whether the sent wave contains the received one (D22 != 0).
    weights : tuple of float
        ``(w1, w2)`` of the differential length: ``w_i/2 |dx_i|^2`` plus the
        channel energy of the differences is non-increasing (k for the
        simplified forms, 2 k for 'original', 1 for 'scattering').
    """

    def __init__(self, core: Any, delays: ArrayLike, *, name: str, info: dict):
        super().__init__(core, delays, name=name)
        self.__dict__.update(info)

    @property
    def x1_inputs(self) -> list[str]:
        """Input labels that take node 1's coupling outputs."""
        return self.input_labels[:self.n1]

    @property
    def x2_inputs(self) -> list[str]:
        """Input labels that take node 2's coupling outputs."""
        return self.input_labels[self.n1:]

    def with_delays(self, delays) -> "WaveChannel":
        """The same channel with other delays, one per delay channel (line
        1->2 components first); `T12` and `T21` follow."""
        new = super().with_delays(delays)
        tau = new.delays
        T12, T21 = self.T12.copy(), self.T21.copy()
        T12[self.line12] = tau[:self.line12.size]
        T21[self.line21] = tau[self.line12.size:]
        for v in (T12, T21):
            v.setflags(write=False)
        new.T12, new.T21 = T12, T21
        return new

    def signal(self, base: str) -> list[str]:
        """Output labels of 'tau21', 'tau12', 'u21', 'v12', 'u12' or 'v21'."""
        order = ("tau21", "tau12") + WAVE_SIGNALS
        if base not in order:
            raise ValueError(f"unknown channel signal {base!r}; choose one of "
                             f"{list(order)}")
        i = order.index(base)
        return self.output_labels[i * self.p:(i + 1) * self.p]

    def __repr__(self) -> str:
        gains = (f"b = {self.b:g}" if self.form == "scattering" else
                 f"k12 = {self.k12:g}, k21 = {self.k21:g}")

        def dl(T):
            return f"{T[0]:g}" if np.all(T == T[0]) else \
                "[" + ", ".join(f"{v:g}" for v in T) + "]"
        return (f"<WaveChannel {self.name}: '{self.form}' form, p = {self.p} "
                f"(n1 = {self.n1}, n2 = {self.n2}), {gains}, T12 = "
                f"{dl(self.T12)} s, T21 = {dl(self.T21)} s; "
                f"{self.nchannels} delay channels"
                + (", reflecting (neutral)" if self.reflecting else "") + ">")


def _line_law(T, name: str, p: int, correction: bool):
    """(bounds (p,), law) of a line given a timing law, else None."""
    if callable(T) and not isinstance(T, ChannelTiming):
        raise TypeError(f"wave_channel: {name} is a function; give a "
                        f"time-varying delay as wavecontrol.varying_delay("
                        f"tau, max_delay=...) (its bound sets the history)")
    if not isinstance(T, ChannelTiming):
        return None
    if T.size not in (1, p):
        raise ValueError(f"wave_channel: the timing law of {name} spans "
                         f"{T.size} channels; give one of one channel or one "
                         f"per wave component (p = {p})")
    if correction and isinstance(T, VaryingDelay) and not T.correction:
        T = T.with_correction(True)
    b = np.asarray(T.bound, dtype=float)
    return (np.full(p, b[0]) if T.size == 1 else b.copy()), T


def _check_line_delays(T, name: str, p: int) -> np.ndarray:
    if T is None:
        raise TypeError(f"wave_channel: {name} is required (the delay of that "
                        "line in seconds, >= 0; one value or one per wave "
                        "component)")
    if isinstance(T, (str, bytes, bool, np.bool_)):
        raise TypeError(f"wave_channel: {name} must be a number of seconds; "
                        f"got {T!r}")
    try:
        arr = check_delays(T, what=f"wave_channel: {name}", allow_zero=True)
    except (TypeError, ValueError) as err:
        raise type(err)(str(err)) from None
    if arr.size == 1:
        arr = np.full(p, arr[0])
    elif arr.size != p:
        raise ValueError(f"wave_channel: {name} has {arr.size} values; give "
                         f"one delay or one per wave component (p = {p})")
    return arr


def wave_channel(form: str, G12: Any, G21: Any, k12: float | None = None,
                 k21: float | None = None, T12: ArrayLike | None = None,
                 T21: ArrayLike | None = None, *, b: float | None = None,
                 correction: bool = False,
                 name: str = "channel") -> WaveChannel:
    """A delayed wave-variable channel between node 1 and node 2.

    Parameters
    ----------
    form : {'original', 'feedback', 'tau', 'negative', 'scattering'}
        The wave transform used at both nodes (see `wavecontrol.waves`):

        - 'original': ``u21 = G21^T x1 + k21 tau21``, ``v12 = G21^T x1 -
          k21 tau21`` (the paper has k = 1, the default here);
        - 'feedback': ``u21 = G21^T x1 + k21 tau21``, ``v12 = G21^T x1``:
          the delayed diffusive coupling of eq. (two-delayed-diffusion);
        - 'tau': ``v12 = -k21 tau21``: keeps remote tracking,
          ``G21^T x1 -> G12^T x2``;
        - 'negative': ``v12 = k21 tau21``: ``G21^T x1 -> -G12^T x2``;
        - 'scattering': ``u21 = (b xdot1 + tau21)/sqrt(2b)``, ``v12 = (b
          xdot1 - tau21)/sqrt(2b)`` with ``xdot1 = G21^T x1``.

        and symmetrically at node 2 (swap 1 and 2).
    G12 : array_like, shape (n2, p)
        Node 2's matrix: the channel forms ``G12^T x2`` from node 2's n2
        coupling outputs; node 2's dynamics is ``x2' = f2 + G12 tau12``.
    G21 : array_like, shape (n1, p)
        Node 1's matrix, likewise.  Both must have p columns.
    k12, k21 : float, optional
        Wave gains > 0 of node 2 and node 1.  Required for 'feedback', 'tau'
        and 'negative'; default 1 for 'original'; not used by 'scattering'.
    T12, T21 : float or array_like
        Delays (s) of the line from node 1 to node 2 and back: finite,
        >= 0, one value or one per wave component.  A zero delay is a
        direct connection; a reflecting form needs ``T12 + T21 > 0`` in
        every component.  Or a timing law of one channel or one per
        component (`wavecontrol.varying_delay`, `piecewise_delay`,
        `sampled`): a time-varying, switched or sampled, lossy line.
    b : float, optional
        Wave impedance > 0, 'scattering' only.
    correction : bool, optional
        Scale each wave received through a time-varying delay
        (`varying_delay`) by sqrt(1 - tau'(t)): with it the channel stays
        passive (its stored energy is the energy in transit, >= 0) under
        any delay with tau' < 1; without it a growing delay makes energy.
        Default False (the paper's channels); refused when no line has a
        time-varying delay.
    name : str, optional
        Name of the channel (default 'channel').

    Returns
    -------
    WaveChannel
        A `DelaySystem` with inputs ``x1[0..n1-1], x2[0..n2-1]`` (the
        nodes' coupling outputs) and outputs ``tau21[j], tau12[j]`` (the
        coupling inputs of node 1 and node 2) followed by the waves
        ``u21[j], v12[j], u12[j], v21[j]``, j < p.  Its core is one static
        ``control.ss`` gain (the linear analysis of the package applies);
        it has one delay channel per wave component and direction with a
        non-zero delay (line 1->2 first).

    Raises
    ------
    TypeError, ValueError
        Unknown form, G not a finite real matrix, column counts that differ,
        a missing, non-positive or inapplicable gain, a missing, negative or
        non-finite delay, or zero round-trip delay in a reflecting form.

    Notes
    -----
    Built as python-control blocks: the two node transforms
    (`wavecontrol.waves`) and two `wavecontrol.delay` lines joined by
    `wavecontrol.interconnect`; the resulting linear core is then stored as
    one ``control.ss`` (same matrices and labels) so that evaluating it is
    a single matrix product.

    In every form but 'feedback' the sent wave contains the received one
    with unit gain (``v12 = ... - u21``): waves are reflected without loss,
    ``D22 != 0``, and the diagram is of neutral type.  A discontinuity of a
    wave then travels round the loop forever; use `rest_history` for a
    history without one at t = 0.  Even so, the kink that x' has at t = 0
    (the state history is held) also circulates without loss: the states
    converge, as the paper proves, but pointwise slowly, with narrow pulses
    of tau at every round trip, while averages over a round trip settle
    exponentially.  Short round trips are expensive to simulate (the
    explicit integrator's steps are at most the smallest delay, and the
    pulses must be resolved).  With ``T12 = T21 = 0`` such a channel is
    not a static block any more but a rigid constraint (``G21^T x1 =
    G12^T x2`` for 'tau', 'original' and 'scattering', ``= -G12^T x2`` for
    'negative') with an undetermined force: it is refused.  Its steady
    states are those of the delayed channel, so compare against them, or
    let one direction be 0 and the other small.
    """
    if not isinstance(form, str):
        raise TypeError(f"wave_channel: form must be a string, one of "
                        f"{list(WAVE_FORMS)}; got {form!r}")
    if form not in WAVE_FORMS:
        raise ValueError(f"wave_channel: unknown form {form!r}; choose one of "
                         f"{list(WAVE_FORMS)}")
    if not isinstance(name, str) or not name:
        raise TypeError(f"wave_channel: name must be a non-empty string; got "
                        f"{name!r}")
    G12 = check_gain_matrix(G12, "G12")
    G21 = check_gain_matrix(G21, "G21")
    if G12.shape[1] != G21.shape[1]:
        raise ValueError(
            f"wave_channel: G12 has {G12.shape[1]} columns and G21 "
            f"{G21.shape[1]}: both map onto the same p wave components "
            f"(G12 is n2 x p, G21 is n1 x p)")
    n1, p = G21.shape
    n2 = G12.shape[0]
    if form == "scattering":
        for nm, v in (("k12", k12), ("k21", k21)):
            if v is not None:
                raise ValueError(f"wave_channel: {nm} does not apply to the "
                                 "'scattering' form, whose only parameter is "
                                 "the wave impedance b; drop it")
        b = check_positive(b, "b", " (wave impedance of the 'scattering' "
                           "form)")
        g1 = g2 = b
    else:
        if b is not None:
            raise ValueError("wave_channel: b (wave impedance) applies to the "
                             f"'scattering' form only, not to {form!r}; drop "
                             "it")
        if form == "original":
            k12 = 1.0 if k12 is None else k12
            k21 = 1.0 if k21 is None else k21
        for nm, v in (("k12", k12), ("k21", k21)):
            if v is None:
                raise TypeError(f"wave_channel: the {form!r} form needs {nm} "
                                f"(a wave gain > 0)")
        k12 = check_positive(k12, "k12", " (wave gain of node 2)")
        k21 = check_positive(k21, "k21", " (wave gain of node 1)")
        g1, g2 = k21, k12
    if not isinstance(correction, (bool, np.bool_)):
        raise TypeError(f"wave_channel: correction must be True or False; "
                        f"got {correction!r}")
    law12 = _line_law(T12, "T12", p, bool(correction))
    law21 = _line_law(T21, "T21", p, bool(correction))
    if correction and not any(lw is not None and isinstance(
            lw[1], VaryingDelay) for lw in (law12, law21)):
        raise ValueError("wave_channel: correction scales the waves received "
                         "through a time-varying delay, and neither T12 nor "
                         "T21 is one (give wavecontrol.varying_delay(...)), "
                         "or drop correction")
    T12 = law12[0] if law12 else _check_line_delays(T12, "T12", p)
    T21 = law21[0] if law21 else _check_line_delays(T21, "T21", p)
    reflecting = form in REFLECTING_FORMS
    if reflecting and np.any(T12 + T21 == 0):
        j = np.flatnonzero(T12 + T21 == 0).tolist()
        raise ValueError(
            f"wave_channel: T12 = T21 = 0 for wave component(s) {j} of the "
            f"{form!r} form: without delay a reflecting channel is a rigid "
            "constraint on G21^T x1 and G12^T x2 with an undetermined force "
            "(a singular algebraic loop), not a static block; give one "
            "direction a delay > 0 (the other may be 0)")

    factory = WAVE_FORMS[form]
    side1 = factory(G21, g1, name="side1",
                    inputs=_lab("x1", n1) + _lab("u21", p),
                    outputs=_lab("tau21", p) + _lab("v12", p))
    side2 = factory(G12, g2, name="side2",
                    inputs=_lab("x2", n2) + _lab("u12", p),
                    outputs=_lab("tau12", p) + _lab("v21", p))
    line12 = delay(law12[1] if law12 else T12, inputs=_lab("v12", p),
                   outputs=_lab("u12", p), name="line12")
    line21 = delay(law21[1] if law21 else T21, inputs=_lab("v21", p),
                   outputs=_lab("u21", p), name="line21")
    ins = _lab("x1", n1) + _lab("x2", n2)
    outs = [s for base in ("tau21", "tau12") + WAVE_SIGNALS
            for s in _lab(base, p)]
    ds = interconnect([side1, side2, line12, line21], inplist=ins,
                      outlist=outs, inputs=ins, outputs=outs, name=name)
    c = ds.core
    core = ct.ss(np.asarray(c.A), np.asarray(c.B), np.asarray(c.C),
                 np.asarray(c.D), inputs=c.input_labels,
                 outputs=c.output_labels, name=name)
    if form == "scattering":
        weights = (1.0, 1.0)
    elif form == "original":
        weights = (2.0 * g1, 2.0 * g2)          # g1, g2 = k21, k12
    else:
        weights = (g1, g2)
    info = dict(form=form, G12=G12, G21=G21,
                k12=None if form == "scattering" else k12,
                k21=None if form == "scattering" else k21,
                b=b if form == "scattering" else None, T12=T12, T21=T21,
                n1=n1, n2=n2, p=p, reflecting=reflecting, weights=weights,
                correction=bool(correction),
                line12=np.flatnonzero(T12 > 0),
                line21=np.flatnonzero(T21 > 0))
    for arr in (G12, G21, T12, T21):
        arr.setflags(write=False)
    return WaveChannel(core, ds.channel_delays, name=name, info=info)


# ---------------------------------------------------------------------------
# couple
# ---------------------------------------------------------------------------
class CoupledSystem(DelaySystem):
    """Two systems closed through a `WaveChannel` (a `DelaySystem`).

    Made by `couple`.  Besides the `DelaySystem` interface it records where
    things are, for `channel_energy` and `differential_length`.

    Attributes
    ----------
    channel : WaveChannel
        The channel (as given).
    system_names : tuple of str
        Names of node 1 and node 2.
    state_slices : tuple of slice
        The states of node 1 and node 2 in the state vector.
    wave_labels : dict or None
        Output labels of 'tau21', 'tau12', 'u21', 'v12', 'u12', 'v21' in this
        system (None when built with ``wave_outputs=False``).
    node_outputs : tuple of list of str
        Output labels of node 1 and node 2 in this system.
    channel_offset : int
        Index of the channel's first delay channel in `delays` (node 1's and
        node 2's own channels, if any, come first).
    """

    def __init__(self, core: Any, delays: ArrayLike, *, name: str, info: dict):
        super().__init__(core, delays, name=name)
        self.__dict__.update(info)

    def with_delays(self, delays) -> "CoupledSystem":
        """The same diagram with other delays (one per channel, in the order
        of `delays`); the recorded `channel` follows."""
        new = super().with_delays(delays)
        off, m = self.channel_offset, self.channel.nchannels
        new.channel = self.channel.with_delays(new.delays[off:off + m])
        return new

    def __repr__(self) -> str:
        return (f"<CoupledSystem {self.name}: '{self.system_names[0]}' <-> "
                f"'{self.system_names[1]}' through {self.channel!r}; "
                f"{self.ninputs} inputs, {self.noutputs} outputs, "
                f"{self.nstates} states, {self.nchannels} delay channels>")


def _resolve(spec, labels: list[str], count: int, what: str, arg: str,
             sysname: str, default_base: str | None) -> list[int]:
    """Indices of `count` signals among `labels` named by `spec`."""
    def by_base(base):
        if count == 1 and base in labels:
            return [labels.index(base)]
        want = _lab(base, count)
        if all(w in labels for w in want):
            return [labels.index(w) for w in want]
        return None

    if spec is None:
        if len(labels) == count:
            return list(range(count))
        idx = by_base(default_base) if default_base else None
        if idx is not None:
            return idx
        raise ValueError(
            f"couple: cannot tell which {what} of '{sysname}' to use "
            f"({count} needed; it has {labels}); give {arg}= as a base name "
            f"or a list of {count} labels")
    if isinstance(spec, str):
        idx = by_base(spec)
        if idx is None:
            if spec in labels:
                idx = [labels.index(spec)]
            else:
                raise ValueError(f"couple: {arg}={spec!r} names no {what} of "
                                 f"'{sysname}' (it has {labels})")
    elif isinstance(spec, Sequence) and all(isinstance(s, str) for s in spec):
        missing = [s for s in spec if s not in labels]
        if missing:
            raise ValueError(f"couple: {arg} names {missing}, not {what} of "
                             f"'{sysname}' (it has {labels})")
        if len(set(spec)) != len(spec):
            raise ValueError(f"couple: {arg} repeats a name: {list(spec)}")
        idx = [labels.index(s) for s in spec]
    else:
        raise TypeError(f"couple: {arg} must be a signal base name or a list "
                        f"of labels; got {spec!r}")
    if len(idx) != count:
        raise ValueError(f"couple: {arg} selects {len(idx)} {what} of "
                         f"'{sysname}' but the channel needs {count}")
    return idx


def _as_node(sys, arg: str):
    if isinstance(sys, ct.TransferFunction):
        sys = ct.ss(sys, name=sys.name, inputs=sys.input_labels,
                    outputs=sys.output_labels)
    if not isinstance(sys, (ct.NonlinearIOSystem, DelaySystem)):
        raise TypeError(f"couple: {arg} must be a python-control system "
                        f"(control.nlsys / control.ss) or a DelaySystem; got "
                        f"{type(sys).__name__}")
    if sys.isdtime(strict=True):
        raise ValueError(f"couple: {arg} '{sys.name}' is discrete-time (dt = "
                         f"{sys.dt}); wave channels are continuous-time")
    return sys


def _unique_names(groups: list[tuple[str, list[str]]]) -> list[str]:
    """Keep each group's labels when they clash with no other group's, else
    prefix all labels of the clashing groups with 'sysname_'."""
    clash = set()
    for i, (_, a) in enumerate(groups):
        for j, (_, b) in enumerate(groups):
            if i != j and set(a) & set(b):
                clash.add(i)
    out = []
    for i, (sysname, labs) in enumerate(groups):
        out += [f"{sysname}_{lab}" for lab in labs] if i in clash else labs
    if len(set(out)) != len(out):
        raise ValueError(f"couple: signal names still clash after prefixing "
                         f"with system names: {out}; rename the signals")
    return out


def couple(sys1: Any, sys2: Any, channel: WaveChannel, *,
           tau1: ArrayLike | None = None, x1: ArrayLike | None = None,
           tau2: ArrayLike | None = None, x2: ArrayLike | None = None,
           wave_outputs: bool = True,
           name: str | None = None) -> CoupledSystem:
    """Close two systems through a wave channel (the paper's Figure 1).

    Parameters
    ----------
    sys1, sys2 : python-control system or DelaySystem
        Node 1 and node 2, written by the user, e.g. with ``control.nlsys``,
        as ``x_i' = f_i(x_i, t) + G tau`` (+ any external inputs).  Their
        names must differ from each other and from the channel's.
    channel : WaveChannel
        From `wave_channel`; node 1 is its side 1.
    tau1, tau2 : str or list of str, optional
        Inputs of sys1 (sys2) that receive tau21 (tau12), p of them: a base
        name (``'tau'`` selects ``tau[0], ..., tau[p-1]``, or ``tau`` when
        p = 1) or a list of labels.  Default: all inputs when there are p,
        else the base name 'tau'.
    x1, x2 : str or list of str, optional
        Outputs of sys1 (sys2) that the channel reads, n1 (n2) of them, in
        the order of the rows of G21 (G12).  Default: all outputs when
        there are n1 (n2), else the base name 'x'.
    wave_outputs : bool, optional
        Also output the channel's ``tau21, tau12, u21, v12, u12, v21``
        (default True; `channel_energy` and `differential_length` need them).
    name : str, optional
        Name of the result.

    Returns
    -------
    CoupledSystem
        A `DelaySystem`.  Inputs: the inputs of sys1 and sys2 that are not
        coupling inputs (external inputs such as the paper's F_e), in that
        order.  Outputs: all outputs of sys1, then of sys2, then the channel
        signals.  A system's labels are kept when none of them clashes with
        another's, else all of them are prefixed with its name
        (``'m1_x'``).  States: those of sys1 then sys2, named by
        python-control (``'m1_x'``).

    Raises
    ------
    TypeError, ValueError
        Wrong types, clashing system names, coupling signals that cannot be
        found or whose number does not fit the channel, discrete-time nodes.

    Notes
    -----
    The diagram is built with `wavecontrol.interconnect` (python-control
    semantics: static loops are resolved by repeated evaluation, which
    converges only when a node's coupling outputs do not depend on its
    coupling inputs through an algebraic loop).  The channel only forms
    ``G^T y`` from the node's coupling outputs y and returns tau: it does not
    check that the node's dynamics adds ``G tau`` (for the paper's
    contraction results it must; a teleoperation node may use its own input
    matrix, e.g. ``tau / m``).  For the initial history of reflecting
    channels see `rest_history`.
    """
    if not isinstance(channel, WaveChannel):
        raise TypeError(f"couple: channel must be a WaveChannel made by "
                        f"wavecontrol.wave_channel; got "
                        f"{type(channel).__name__}")
    sys1 = _as_node(sys1, "sys1")
    sys2 = _as_node(sys2, "sys2")
    names = [sys1.name, sys2.name, channel.name]
    if len(set(names)) != 3:
        raise ValueError(f"couple: sys1, sys2 and the channel need distinct "
                         f"names; got {names} (pass name= when creating them)")
    if not isinstance(wave_outputs, (bool, np.bool_)):
        raise TypeError(f"couple: wave_outputs must be True or False; got "
                        f"{wave_outputs!r}")
    p, n1, n2 = channel.p, channel.n1, channel.n2
    ti1 = _resolve(tau1, sys1.input_labels, p, "inputs", "tau1", sys1.name,
                   "tau")
    ti2 = _resolve(tau2, sys2.input_labels, p, "inputs", "tau2", sys2.name,
                   "tau")
    xo1 = _resolve(x1, sys1.output_labels, n1, "outputs", "x1", sys1.name,
                   "x")
    xo2 = _resolve(x2, sys2.output_labels, n2, "outputs", "x2", sys2.name,
                   "x")
    ch = channel.name
    conns = []
    for j in range(p):
        conns.append([(sys1.name, ti1[j]), (ch, j)])
        conns.append([(sys2.name, ti2[j]), (ch, p + j)])
    for i in range(n1):
        conns.append([(ch, i), (sys1.name, xo1[i])])
    for i in range(n2):
        conns.append([(ch, n1 + i), (sys2.name, xo2[i])])
    ext1 = [i for i in range(sys1.ninputs) if i not in ti1]
    ext2 = [i for i in range(sys2.ninputs) if i not in ti2]
    inplist = [(sys1.name, i) for i in ext1] + [(sys2.name, i) for i in ext2]
    in_names = _unique_names(
        [(sys1.name, [sys1.input_labels[i] for i in ext1]),
         (sys2.name, [sys2.input_labels[i] for i in ext2])])
    outlist = [(sys1.name, i) for i in range(sys1.noutputs)] + \
        [(sys2.name, i) for i in range(sys2.noutputs)]
    groups = [(sys1.name, list(sys1.output_labels)),
              (sys2.name, list(sys2.output_labels))]
    nchan_out = 2 * p + 4 * p
    if wave_outputs:
        outlist += [(ch, i) for i in range(nchan_out)]
        groups.append((ch, list(channel.output_labels)))
        ignore = []
    else:
        ignore = [(ch, i) for i in range(2 * p, nchan_out)]
    out_names = _unique_names(groups)
    kw = {"ignore_outputs": ignore} if ignore else {}
    ds = interconnect([sys1, sys2, channel], connections=conns,
                      inplist=inplist, outlist=outlist,
                      inputs=in_names or None, outputs=out_names, name=name,
                      **kw)
    ny1, ny2 = sys1.noutputs, sys2.noutputs
    nx1 = sys1.nstates
    info = dict(
        channel=channel, system_names=(sys1.name, sys2.name),
        state_slices=(slice(0, nx1), slice(nx1, nx1 + sys2.nstates)),
        node_outputs=(out_names[:ny1], out_names[ny1:ny1 + ny2]),
        channel_offset=(sys1.nchannels if isinstance(sys1, DelaySystem)
                        else 0) + (sys2.nchannels if isinstance(
                            sys2, DelaySystem) else 0),
        wave_labels=None)
    if wave_outputs:
        labs = out_names[ny1 + ny2:]
        order = ("tau21", "tau12") + WAVE_SIGNALS
        info["wave_labels"] = {base: labs[i * p:(i + 1) * p]
                               for i, base in enumerate(order)}
    return CoupledSystem(ds.core, ds.channel_delays, name=ds.name, info=info)
