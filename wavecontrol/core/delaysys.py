"""Delayed block diagrams: the `DelaySystem` (LFT) form, delay blocks and
their interconnection.

A `DelaySystem` is a delay-free python-control *core* with inputs ``[u; w]``
and outputs ``[y; z]`` plus one pure delay per scalar channel::

    w_k(t) = z_k(t - tau_k),   k = 0, ..., nchannels - 1

(in discrete time ``w_k[n] = z_k[n - tau_k]`` with ``tau_k`` a whole number
of samples).  Joining delayed systems only concatenates their channel lists
around a bigger core, so the form is closed under interconnection: by
`interconnect`, and by the algebra of python-control blocks (``*``, ``+``,
``-``, `feedback`, `series`, `parallel`), built in `algebra` and wrapped
here.  The join of (core, delays) pairs that both use lives in `join`,
below this module; the delay block is in `delayblock`, `interconnect` in
`connect`.
"""

from __future__ import annotations

from typing import Any

import copy
import sys as _sys

import numpy as np
import control as ct

from . import algebra as _algebra
from .checks import _is_discrete, check_delays, set_labels
from .declarations import (_check_input_map, _check_shared,
                           _check_state_blocks,
                           _check_state_map)
from .join import (CHANNEL_IN, CHANNEL_OUT, _channel_labels,
                   deferred_channels)
from .refusals import (PythonControlHooks,
                       refuse_python_control as _refuse_python_control)
from .timing import channel_list, split_channel_delays

__all__ = ["DelaySystem", "feedback", "series", "parallel"]


def _as_iosystem(sys, where: str):
    """Return `sys` as a python-control system with a state-space realisation
    (transfer functions are converted), or raise a TypeError."""
    if isinstance(sys, DelaySystem):
        return sys
    if isinstance(sys, ct.TransferFunction):
        return ct.ss(sys, name=sys.name, inputs=sys.input_labels,
                     outputs=sys.output_labels)
    if isinstance(sys, ct.NonlinearIOSystem):      # includes StateSpace
        return sys
    raise TypeError(
        f"{where}: expected a python-control I/O system (control.nlsys, "
        f"control.ss, control.tf), a wavecontrol.delay block or a "
        f"DelaySystem; got {type(sys).__name__}")


class DelaySystem(PythonControlHooks, ct.InputOutputSystem):
    """A delay-free python-control core closed by pure delays (LFT form).

    Parameters
    ----------
    core : control.NonlinearIOSystem, control.StateSpace or InterconnectedSystem
        The delay-free part, with inputs ``[u; w]`` and outputs ``[y; z]``:
        its *last* ``len(delays)`` inputs are the delayed channel values
        ``w`` and its *last* ``len(delays)`` outputs the channel entries
        ``z``.  Transfer functions are converted to state space.
    delays : array_like
        One delay per channel: seconds, finite and > 0 (continuous time), or
        a whole number of samples >= 1 (discrete time, ``core.dt > 0``).
    name : str, optional
        System name (default: the core's name).
    shared_entries : array_like of int, optional
        ``shared_entries[k] = j <= k`` declares that channel k carries the
        same entry signal as channel j (``z_k = z_j`` always, e.g. several
        delay lines leaving one node output), with ``j`` itself declared as
        its own representative.  `simulate` then keeps one history per
        distinct entry (memory and work divided by the sharing) and checks
        the promise at t0.
    entry_map : (nchannels, nstates) array or scipy.sparse matrix, optional
        Declares that the channel entries are this linear map of the states
        alone, ``z = entry_map @ x`` (no dependence on t, u or w).
        `simulate` then takes each channel piece straight from the states'
        dense output, with no evaluations of the core's outputs, and checks
        the declaration at t0.
    state_output_map : (noutputs, nstates) array or sparse matrix, optional
        Declares that the external outputs are this linear map of the
        states alone, ``y = state_output_map @ x``: `simulate` then
        computes the outputs at the requested times from the states, with
        no reads of the delayed values and no evaluations of the core
        (checked at t0).
    state_blocks : (state_block, channel_block[, time_blocks]), optional
        Declares that the states form blocks (``state_block[i]``: block of
        state i) that interact only through the delay lines: block b's
        derivative depends on its own states and on the delayed values of
        the channels it receives (``channel_block[k] == b``), not on other
        states, and not on time unless b is listed in `time_blocks`.
        Needs no external inputs.  `simulate` checks the declaration at
        t0; its implicit method takes the core's Jacobian as block
        diagonal (differences over all blocks at once, a sparse LU); with
        `entry_map` too, it lets the time-invariant blocks that receive a
        kink t0 + tau_k within a step take sub-steps at it (see
        `wavecontrol.sim.kinks`; the others step over theirs).
    delayed_input_map : (M, rhs), optional
        Declares that the core's state derivative depends on the delayed
        values w only through the sums ``v = M @ w`` (M a sparse (nv,
        nchannels) matrix) and that ``rhs(t, x, u, v)`` computes it from
        them, e.g. the coupling of a network.  Where M holds each channel
        once (in any order), `simulate`'s explicit steps then read the
        sums v of their stages straight from the delay lines
        (`wavecontrol.sim.kernels.read_reduced`), without forming w, when
        the channel entries and outputs come from the states
        (``entry_map``, ``state_output_map``); the declaration is checked
        at t0 (at w and at a perturbed w).
    linear_core : bool, optional
        Declares that a core which is not a `control.StateSpace` (e.g. a
        vectorised `control.nlsys`) is affine in its states and inputs:
        the linear analyses (`characteristic_roots`, `delay_margin`, ...)
        then linearise it at the origin without an operating point, which
        is exact; the declaration is checked there at random points.

    Attributes
    ----------
    core : python-control system
        The delay-free core.  Its channel signals are named ``w$[k]`` and
        ``z$[k]``; the external ones keep the core's names.
    delays : ndarray
        The channel delays (a copy; the system is not changed through it).
    nchannels : int
        Number of scalar delay channels.
    ninputs, noutputs, nstates : int
        External inputs ``u``, external outputs ``y`` and core states.

    Notes
    -----
    A `DelaySystem` is a python-control block: ``A * B`` (series, B
    first), ``A + B``, ``A - B``, ``-A``, ``A.feedback(B, sign)`` with
    other delayed systems, python-control systems (also on the left:
    ``ct.tf(...) * D``), scalars and numpy arrays (matrix gains), and
    ``ct.feedback(D, P)``, ``ct.series(D, P)``, ``ct.parallel(D, P)`` with
    the DelaySystem first, all exact (the channels are carried over; see
    `wavecontrol.feedback`); ``A / B`` and ``A ** k`` (k an integer)
    through the exact inverse when the feedthrough is invertible (see
    `inverse`: the realisation of ``L / (1 + L)`` is not minimal, that of
    `feedback` is).  A ``ct.nlsys`` on the *left* of ``*``, ``+``,
    ``-`` or in ``ct.feedback(N, D)`` is python-control's own algebra,
    which would ignore the delays: it is refused at once, naming
    `wavecontrol.series` / `parallel` / `feedback`, which serve.  Sizes
    must match (no promotion of SISO operands).  Results are new systems
    named ``sys[k]``; series keeps the inputs of the system applied first
    and the outputs of the last, parallel and feedback those of the first
    operand.

    The core is copied when its channel signals must be renamed or a new
    `name` is given; the user's object is never modified.  A channel whose
    entry ``z`` depends directly on delayed values ``w`` (``D22 != 0`` in
    the linear case: wave reflections) makes the system of neutral /
    delay-algebraic type; `simulate` handles it, each linear analysis says
    whether it does.
    """

    def __init__(self, core: Any, delays: Any, *,
                 name: str | None = None, shared_entries: Any = None,
                 entry_map: Any = None, state_output_map: Any = None,
                 state_blocks: Any = None, delayed_input_map: Any = None,
                 linear_core: bool = False):
        core = _as_iosystem(core, "DelaySystem core")
        if isinstance(core, DelaySystem):
            raise TypeError("DelaySystem core must be delay-free; to add "
                            "delays to a DelaySystem use interconnect()")
        if core.ninputs is None or core.noutputs is None \
                or core.nstates is None:
            raise ValueError(f"core '{core.name}' must define its numbers of "
                             "inputs, outputs and states")
        dt = core.dt
        vals, timing = split_channel_delays(delays)
        if timing is not None and _is_discrete(dt):
            raise ValueError(
                f"'{name or core.name}' is a discrete-time system: its "
                "channels count whole samples; time-varying, switched and "
                "sampled channel laws need a continuous-time diagram")
        tau = check_delays(delays if vals is None else vals,
                           dt=dt if _is_discrete(dt) else 0,
                           what=f"delays of '{name or core.name}'")
        nd = tau.size
        if nd > core.ninputs or nd > core.noutputs:
            raise ValueError(
                f"core '{core.name}' has {core.ninputs} inputs and "
                f"{core.noutputs} outputs but {nd} delays were given: the "
                "last len(delays) inputs/outputs of the core are the "
                "channel signals w and z, so it needs at least that many")
        nu, ny = core.ninputs - nd, core.noutputs - nd
        # (a core whose channel names are deferred keeps them so)
        std = deferred_channels(core, nd)
        rename = False
        if std is None:
            w_names = _channel_labels(CHANNEL_IN, nd)
            z_names = _channel_labels(CHANNEL_OUT, nd)
            rename = (core.input_labels[nu:] != w_names
                      or core.output_labels[ny:] != z_names)
        if rename or (name is not None and name != core.name):
            core = copy.deepcopy(core)
            if name is not None:
                core.name = core._name_or_default(name)
            if rename:
                ext_in, ext_out = core.input_labels[:nu], \
                    core.output_labels[:ny]
                clash = set(ext_in) & set(w_names) or \
                    set(ext_out) & set(z_names)
                if clash:
                    raise ValueError(f"signal names {sorted(clash)} are "
                                     "reserved for delay channels")
                core.set_inputs(ext_in + w_names)
                core.set_outputs(ext_out + z_names)
        self._core = core
        self._delays = tau
        self._delays.setflags(write=False)
        self._timing = timing
        self._shared = _check_shared(shared_entries, nd)
        self._entry_map = _check_state_map(entry_map, nd, core.nstates)
        self._state_output_map = _check_state_map(
            state_output_map, ny, core.nstates, "state_output_map", "outputs")
        self._state_blocks = _check_state_blocks(
            state_blocks, nd, core.nstates, nu, self._entry_map)
        self._input_map = _check_input_map(delayed_input_map, nd)
        if not isinstance(linear_core, (bool, np.bool_)):
            raise TypeError(f"linear_core must be True or False; got "
                            f"{linear_core!r}")
        self._linear_core = bool(linear_core)
        super().__init__(name=core.name, inputs=0, outputs=0, states=0,
                         dt=dt)
        ext_in, ext_out = std if std is not None else (
            core.input_labels[:nu], core.output_labels[:ny])
        set_labels(self, ext_in, ext_out, core.state_labels)

    # -- read-only structure -------------------------------------------------
    @property
    def core(self):
        """The delay-free python-control core (inputs [u; w], outputs [y; z])."""
        return self._core

    @property
    def delays(self) -> np.ndarray:
        """Channel delays (seconds; samples in discrete time), read-only:
        ``sys.with_delays(values)`` gives the diagram with others."""
        return self._delays

    @delays.setter
    def delays(self, value) -> None:
        raise AttributeError(
            f"the delays of '{self.name}' are read-only (a system is never "
            "changed in place): use sys.with_delays(values), which returns "
            "the same diagram with those delays (a zero delay is a direct "
            "connection)")

    @property
    def timing(self) -> tuple | None:
        """Per channel, its timing law (a `TimedChannel`: the law and the
        channel's index in it) or None for a constant delay; None when
        every delay is constant.  A timed channel's entry in `delays` is
        its bound (the law's largest delay)."""
        return self._timing

    @property
    def channel_delays(self) -> list:
        """Per channel, its constant delay (a float) or its
        `TimedChannel`: the channel list joins carry over."""
        return channel_list(self._delays, self._timing)

    def _refuse_timing(self, what: str) -> None:
        """Raise when a channel has a timing law (`what` needs constant
        delays)."""
        if self._timing is None:
            return
        k = next(i for i, t in enumerate(self._timing) if t is not None)
        raise ValueError(
            f"{what} needs constant delays, but channel {k} of "
            f"'{self.name}' has a {self._timing[k].law.kind}: simulate it, "
            "or analyse the diagram at fixed delays with "
            "sys.with_delays(values) (e.g. sys.with_delays(sys.delays), "
            "every channel at its largest delay)")

    @property
    def shared_entries(self) -> np.ndarray | None:
        """Representative channel of each channel's entry (read-only), or
        None (every channel its own)."""
        return self._shared

    @property
    def entry_map(self):
        """The declared map z = entry_map @ x (a scipy.sparse CSR matrix),
        or None."""
        return self._entry_map

    @property
    def state_output_map(self):
        """The declared map y = state_output_map @ x (a scipy.sparse CSR
        matrix), or None."""
        return self._state_output_map

    @property
    def linear_core(self) -> bool:
        """Whether the core is declared affine in its states and inputs
        (a non-linear python-control object that computes a linear map, as
        a network's vectorised core of linear nodes): the linear analyses
        then linearise it at the origin, exactly, with no operating point
        given (the declaration is checked there)."""
        return self._linear_core

    @property
    def state_blocks(self):
        """The declared (state_block, channel_block) pair (or triple, with
        the time-dependent blocks), or None."""
        return self._state_blocks

    @property
    def delayed_input_map(self):
        """The declared pair (M as a scipy.sparse CSR matrix, rhs): the
        derivative is ``rhs(t, x, u, M @ w)``; or None."""
        return self._input_map

    @property
    def nchannels(self) -> int:
        """Number of scalar delay channels."""
        return int(self._delays.size)

    @property
    def params(self) -> dict:
        """Parameters of the core (python-control's merged namespace)."""
        if _sys._getframe(1).f_globals.get("__name__", "").startswith(
                "control."):
            # python-control's own builders (control.interconnect reads
            # the members' params) would make a system that ignores the
            # delays: refuse at build time
            _refuse_python_control("control.interconnect")
        return self._core.params

    def _update_params(self, params):
        # what python-control calls on members when it evaluates them
        _refuse_python_control("a python-control interconnection")

    @property
    def channel_inputs(self) -> list[str]:
        """Core input labels of the delayed channel values w."""
        return self._core.input_labels[self.ninputs:]

    @property
    def channel_outputs(self) -> list[str]:
        """Core output labels of the channel entries z."""
        return self._core.output_labels[self.noutputs:]

    def _isstatic(self) -> bool:
        return self.nstates == 0 and self.nchannels == 0

    def with_delays(self, delays) -> "DelaySystem":
        """The same diagram with other channel delays.

        Parameters
        ----------
        delays : array_like
            One constant delay per channel, >= 0 (whole samples in
            discrete time); any timing law of the channels is replaced.  A
            zero delay is a direct connection: that channel is closed
            into the core (w_k = z_k), so that the delay-free diagram is
            ``with_delays(np.zeros(nchannels))``.

        Returns
        -------
        DelaySystem
            A new system (this one is not changed).  With zero delays,
            the channels left are renumbered in their order and the
            declarations (`shared_entries`, `entry_map`, ...) are
            dropped; an ill-posed loop through zero-delay channels of a
            linear core is refused.

        Notes
        -----
        A linear core is closed exactly.  A nonlinear core is closed by a
        python-control interconnection: where the closed channel makes a
        loop of direct feedthroughs (an algebraic loop), `simulate` does
        not solve it and says so ("the static connections do not
        settle"); give such a channel a small positive delay instead.
        """
        if split_channel_delays(delays)[1] is not None:
            raise TypeError("with_delays takes constant delays (numbers); "
                            "to give channels timing laws build the diagram "
                            "with them (wavecontrol.delay(law), a network's "
                            "delays=...)")
        what = f"delays of '{self.name}'"
        dt = self.dt if self.isdtime(strict=True) else 0
        tau = check_delays(delays, dt=dt, what=what, allow_zero=True)
        if tau.size != self.nchannels:
            raise ValueError(f"'{self.name}' has {self.nchannels} channels; "
                             f"got {tau.size} delays")
        zero = tau == 0
        if zero.any():
            # a direct connection: close those channels into the core
            core = _algebra.close_channels(self, np.flatnonzero(zero))
            return self._from_parts(core, tau[~zero])
        new = copy.copy(self)
        new._delays = tau
        new._delays.setflags(write=False)
        new._timing = None
        return new

    def scaled(self, factor: float) -> "DelaySystem":
        """The same diagram with every delay multiplied by `factor` > 0."""
        factor = float(factor)
        if not np.isfinite(factor) or factor <= 0:
            raise ValueError(f"factor must be finite and > 0; got {factor}")
        self._refuse_timing("scaled")
        return self.with_delays(self._delays * factor)

    # -- printing ------------------------------------------------------------
    def __repr__(self) -> str:
        unit = "samples" if self.isdtime(strict=True) else "s"
        if self.nchannels <= 6:
            dl = ", ".join(self._delay_text(k) for k in range(
                self.nchannels))
        else:
            dl = (f"{self.nchannels} delays in "
                  f"[{self._delays.min():g}, {self._delays.max():g}]")
        return (f"<DelaySystem {self.name}: {self.ninputs} inputs, "
                f"{self.noutputs} outputs, {self.nstates} states, "
                f"{self.nchannels} channels ({dl} {unit}); "
                f"core {type(self._core).__name__}>")

    def _delay_text(self, k: int) -> str:
        d = self._delays[k]
        if self._timing is not None and self._timing[k] is not None:
            return f"tau(t) <= {d:g}"
        return f"{d:g}"

    def __str__(self) -> str:
        out = ct.InputOutputSystem.__str__(self)
        unit = "samples" if self.isdtime(strict=True) else "s"
        lines = [f"\nDelay channels ({self.nchannels}): "
                 f"w_k(t) = z_k(t - tau_k)"]
        for k, d in enumerate(self._delays[:20]):
            if self._timing is not None and self._timing[k] is not None:
                lines.append(f"  k={k}: {self._timing[k].law.kind}, "
                             f"tau <= {d:g} {unit}")
            else:
                lines.append(f"  k={k}: tau = {d:g} {unit}")
        if self.nchannels > 20:
            lines.append(f"  ... ({self.nchannels - 20} more)")
        lines.append(f"Core: {type(self._core).__name__} "
                     f"'{self._core.name}'")
        return out + "\n" + "\n".join(lines)

    def _repr_html_(self) -> str:
        """HTML summary for notebooks: name, signals, states, channels
        with their delays and the type of the core (escaped)."""
        from html import escape

        def names(labels, limit=8):
            more = len(labels) - limit
            return ", ".join(labels[:limit]) + (f", ... ({more} more)"
                                                if more > 0 else "")
        unit = "samples" if self.isdtime(strict=True) else "s"
        dl = ", ".join(f"{d:g}" for d in self._delays[:6]) + (
            ", ..." if self.nchannels > 6 else "")
        rows = [("name", self.name), ("inputs", names(self.input_labels)),
                ("outputs", names(self.output_labels)),
                ("states", f"{self.nstates}" + (
                    f" ({names(self.state_labels)})" if self.nstates else
                    "")),
                ("delay channels", f"{self.nchannels}" + (
                    f" ({dl} {unit})" if self.nchannels else "")),
                ("core", f"{type(self._core).__name__} '{self._core.name}'")]
        body = "".join(
            f"<tr><th style='text-align:left'>{escape(k)}</th><td style="
            f"'text-align:left'>{escape(str(v)).replace('$', chr(92) + '$')}"
            "</td></tr>" for k, v in rows)
        return (f"<div><b>{type(self).__name__}</b> "
                f"{escape(self.name).replace('$', chr(92) + '$')}"
                f"<table>{body}</table></div>")

    def update_names(self, **kwargs) -> None:
        """update_names([name, inputs, outputs, states])

        Rename the system and its external signals or states, as
        python-control's `update_names` (same keywords); the core is
        renamed with them (a copy: the user's core is not modified)."""
        ct.InputOutputSystem.update_names(self, **kwargs)
        core = copy.deepcopy(self._core)
        core.update_names(
            name=self.name, inputs=self.input_labels + self.channel_inputs,
            outputs=self.output_labels + self.channel_outputs,
            states=self.state_labels)
        self._core = core

    # -- block-diagram algebra (exact: the channels are carried over) --------
    #: the subclass holding linear LFTs (`LinearDelaySystem`), declared by
    #: its class statement (``linear_form=True``); None until it is defined
    _linear_form: type[DelaySystem] | None = None

    def __init_subclass__(cls, linear_form: bool = False, **kwargs):
        super().__init_subclass__(**kwargs)
        if linear_form:
            DelaySystem._linear_form = cls

    @classmethod
    def _from_parts(cls, core, delays) -> "DelaySystem":
        """Wrap the ``(core, delays)`` of an algebra result: the linear form
        when the core is a state space (every part linear), else a
        `DelaySystem`."""
        lin = DelaySystem._linear_form
        if lin is not None and isinstance(core, ct.StateSpace) and \
                split_channel_delays(delays)[1] is None:
            return lin(core, delays)
        return DelaySystem(core, delays)

    def _takes(self, op: str, other) -> bool:
        """Whether the algebra takes `other` (a TypeError naming it for a
        kind it never takes)."""
        _algebra.refuse_operand(op, self, other)
        return _algebra.is_operand(other)

    def _operate(self, name: str, other):
        """The operator `name` with a non-system operand: frequency
        response data (`_frd_operation`), else NotImplemented."""
        if isinstance(other, ct.FrequencyResponseData):
            return self._frd_operation(name, other)
        return NotImplemented

    def __mul__(self, other):
        """Series: ``self * other`` applies `other` first (python-control's
        order)."""
        if not self._takes("*", other):
            return self._operate("__mul__", other)
        return self._from_parts(*_algebra.series(other, self))

    def __rmul__(self, other):
        if not self._takes("*", other):
            return self._operate("__rmul__", other)
        return self._from_parts(*_algebra.series(self, other))

    def __truediv__(self, other):
        """``self / other``: series with the inverse of `other`
        (``self * other^-1``), exact; `other` a nonzero number, a SISO
        transfer function with a proper inverse, or a system (delayed or
        not) with an invertible feedthrough (see `inverse`)."""
        if not self._takes("/", other):
            return self._operate("__truediv__", other)
        if _algebra._is_scalar(other):
            if other == 0:
                raise ZeroDivisionError(f"'{self.name}' / 0: division by "
                                        "zero")
            return self * (1 / other)
        if isinstance(other, ct.TransferFunction) and \
                other.ninputs == other.noutputs == 1:
            if not np.any(np.asarray(other.num_array[0, 0])):
                raise ZeroDivisionError(
                    f"'{self.name}' / '{other.name}': division by the zero "
                    "transfer function")
            inv = 1 / other
            if inv.num_array[0, 0].size <= inv.den_array[0, 0].size:
                return inv * self
        return self * self._from_parts(*_algebra.inverse(other))

    def __rtruediv__(self, other):
        """``other / self = other * self^-1`` (``1 / sys``: the inverse),
        exact when the feedthrough of `self` is invertible."""
        if not self._takes("/", other):
            return self._operate("__rtruediv__", other)
        return other * self._from_parts(*_algebra.inverse(self))

    def inverse(self) -> "DelaySystem":
        """The exact inverse ``sys^-1`` (also ``1 / sys``): a delayed
        system with the same channels, for a linear core whose
        feedthrough D11 is invertible.

        Notes
        -----
        ``C*P / (1 + C*P)`` through this inverse has the response of
        ``feedback(C*P, 1)`` but not its realisation: it holds the states
        and channels of both the numerator and the denominator (twice
        those of C*P), and the extra ones cancel; `feedback` gives the
        minimal realisation.
        """
        return self._from_parts(*_algebra.inverse(self))

    def __pow__(self, k):
        """``sys ** k`` for an integer k: k copies in series; ``sys ** 0``
        the unit gain, negative k through the inverse."""
        return _algebra.power(self, k)

    def __add__(self, other):
        """Parallel sum: both fed the same inputs, outputs added."""
        if not self._takes("+", other):
            return self._operate("__add__", other)
        return self._from_parts(*_algebra.parallel(self, other))

    def __radd__(self, other):
        if not self._takes("+", other):
            return self._operate("__radd__", other)
        return self._from_parts(*_algebra.parallel(other, self))

    def __sub__(self, other):
        if not self._takes("-", other):
            return self._operate("__sub__", other)
        return self._from_parts(*_algebra.parallel(self, other, -1.0))

    def __rsub__(self, other):
        if not self._takes("-", other):
            return self._operate("__rsub__", other)
        return self._from_parts(*_algebra.parallel(other, self, -1.0))

    def __neg__(self):
        return self._from_parts(*_algebra.negate(self))

    def feedback(self, other=1, sign=-1, **kwargs) -> "DelaySystem":
        """Feedback loop ``y = self(u + sign * other(y))``, exact (see
        `wavecontrol.feedback`)."""
        new = self._from_parts(*_algebra.feedback(self, other, sign))
        if kwargs:
            new.update_names(**kwargs)
        return new


def feedback(sys1: Any, sys2: Any = 1, sign: int = -1,
             **kwargs: Any) -> DelaySystem:
    """Feedback interconnection ``y = sys1(u + sign * sys2(y))``, exact.

    As `control.feedback`, for any mix of delayed systems, python-control
    systems (``ct.tf``, ``ct.ss``, ``ct.nlsys``), scalars and arrays in
    either place.

    Parameters
    ----------
    sys1 : DelaySystem, python-control system, scalar or array
        The forward path.
    sys2 : DelaySystem, python-control system, scalar or array, optional
        The feedback path (default 1: unity feedback).  A scalar k stands
        for k I of the size the loop needs.
    sign : float, optional
        Gain of the feedback path: -1 (default) negative, +1 positive.
    name, inputs, outputs, states : optional
        Names of the result, as in `control.feedback` (default: the
        signals of `sys1` and a generated name ``sys[k]``).

    Returns
    -------
    DelaySystem
        Its core joins the cores of `sys1` and `sys2` in the loop; its
        channels are those of `sys1` then `sys2`.

    Raises
    ------
    ValueError
        If `sys1` does not have as many inputs as `sys2` has outputs, or
        as many outputs as `sys2` has inputs (python-control's message), or
        if a loop of direct feedthroughs of linear blocks is ill-posed.

    Notes
    -----
    A loop of direct feedthroughs (``D1 D2 != 0``) is closed exactly when
    every core is linear; with a nonlinear core it is left to
    python-control, which solves it when the system is evaluated.  A
    SISO system is not promoted to a MIMO one (python-control's state-space
    algebra does that for transfer functions and state spaces): the sizes
    must match.
    """
    new = DelaySystem._from_parts(
        *_algebra.feedback(sys1, sys2, sign))
    if kwargs:
        new.update_names(**kwargs)
    return new


def series(*sys: Any, **kwargs: Any) -> DelaySystem:
    """Series interconnection ``sysn*...*sys2*sys1`` (`sys1` applied
    first), exact; as `control.series` for delayed systems, python-control
    systems, scalars and arrays.

    Parameters
    ----------
    *sys : DelaySystem, python-control system, scalar or array
        The systems in signal order (at least one a system).
    name, inputs, outputs, states : optional
        Names of the result (default: the inputs of `sys1`, the outputs of
        the last system and a generated name ``sys[k]``).

    Returns
    -------
    DelaySystem

    Notes
    -----
    Sizes must match (no promotion of SISO systems; a scalar is a gain
    k I).  Raises python-control's ValueError otherwise.
    """
    if not sys:
        raise TypeError("series needs at least one system")
    out = sys[0]
    for nxt in sys[1:]:
        out = DelaySystem._from_parts(*_algebra.series(out, nxt))
    if not isinstance(out, DelaySystem):
        out = DelaySystem(_as_iosystem(out, "series"), [])
    if kwargs:
        out.update_names(**kwargs)
    return out


def parallel(*sys: Any, **kwargs: Any) -> DelaySystem:
    """Parallel interconnection ``sys1+sys2+...+sysn`` (the same
    inputs fed to all, outputs added), exact; as `control.parallel` for
    delayed systems, python-control systems, scalars and arrays.

    Parameters
    ----------
    *sys : DelaySystem, python-control system, scalar or array
        The summands (at least one a system); write ``-sys2`` for a
        difference.
    name, inputs, outputs, states : optional
        Names of the result (default: the signals of the first system and
        a generated name ``sys[k]``).

    Returns
    -------
    DelaySystem

    Notes
    -----
    A scalar k added to a MIMO system adds k to every entry (as
    python-control's state-space sum); sizes must otherwise match.
    """
    if not sys:
        raise TypeError("parallel needs at least one system")
    out = sys[0]
    for nxt in sys[1:]:
        out = DelaySystem._from_parts(
            *_algebra.parallel(out, nxt))
    if not isinstance(out, DelaySystem):
        out = DelaySystem(_as_iosystem(out, "parallel"), [])
    if kwargs:
        out.update_names(**kwargs)
    return out
