"""Delayed block diagrams: the `DelaySystem` (LFT) form, delay blocks and
their interconnection.

A `DelaySystem` is a delay-free python-control *core* with inputs ``[u; w]``
and outputs ``[y; z]`` plus one pure delay per scalar channel::

    w_k(t) = z_k(t - tau_k),   k = 0, ..., nchannels - 1

(in discrete time ``w_k[n] = z_k[n - tau_k]`` with ``tau_k`` a whole number
of samples).  Joining delayed systems only concatenates their channel lists
around a bigger core, so the form is closed under interconnection.
"""

from __future__ import annotations

import copy
import sys as _sys
from typing import Sequence

import numpy as np
import control as ct

from .arrays import real_array

__all__ = ["DelaySystem", "delay", "interconnect"]

#: Base names of the channel signals of a core (``w$[k]`` in, ``z$[k]`` out).
#: The ``$`` marks them as generated, as python-control's own ``$copy``; it
#: keeps them apart from user signal names in implicit interconnection.
CHANNEL_IN = "w$"
CHANNEL_OUT = "z$"


def _channel_labels(base: str, n: int, start: int = 0) -> list[str]:
    return [f"{base}[{k}]" for k in range(start, start + n)]


def set_labels(sys, inputs=None, outputs=None, states=None) -> None:
    """Name a system's signals, as python-control's ``set_inputs`` /
    ``set_outputs`` / ``set_states`` with lists of names do, but with one
    pass over each list (python-control matches a regular expression per
    name, which for the 10^5 signals of a large network costs a tenth of a
    second).  The same rule: names are strings without '.'."""
    for kind, labels in (("input", inputs), ("output", outputs),
                         ("state", states)):
        if labels is None:
            continue
        labels = list(labels)
        try:
            joined = "".join(labels)
        except TypeError:
            raise TypeError(f"{kind} names must be strings") from None
        if "." in joined:
            bad = next(v for v in labels if "." in v)
            raise ValueError(f"invalid signal name '{bad}' ('.' not "
                             "allowed)")
        setattr(sys, f"n{kind}s", len(labels))
        setattr(sys, f"{kind}_index", dict(zip(labels, range(len(labels)))))


def _is_discrete(dt) -> bool:
    return dt is not None and dt is not False and dt is not True and dt > 0 \
        or dt is True


def check_delays(delays, *, dt=0, what="delays", allow_zero=False
                 ) -> np.ndarray:
    """Validate delays and return them as a 1-D float array.

    Continuous time: finite and > 0 (>= 0 with `allow_zero`).  Discrete
    time (``dt`` > 0 or True): whole numbers of samples (rounded, within
    1e-9), >= 1 (>= 0 with `allow_zero`).  Errors name the offending entry.
    """
    arr = real_array(delays, what)
    if arr.ndim > 1:
        raise ValueError(f"{what} must be a scalar or a 1-D sequence (one "
                         f"delay per channel); got an array of shape "
                         f"{arr.shape}")
    arr = arr.reshape(-1)
    bad = ~np.isfinite(arr)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{what}[{k}] = {arr[k]} is not finite: give each "
                         "delay as a finite number of seconds (samples in "
                         "discrete time)")
    neg = arr < 0 if allow_zero else arr <= 0
    if neg.any():
        k = int(np.flatnonzero(neg)[0])
        if allow_zero:
            raise ValueError(f"{what}[{k}] = {arr[k]} is not non-negative: "
                             "delays must be >= 0")
        raise ValueError(f"{what}[{k}] = {arr[k]} is not positive: delays "
                         "must be > 0 (a zero delay is a direct connection: "
                         "use delay(0), which returns a pass-through)")
    if _is_discrete(dt):
        frac = np.abs(arr - np.round(arr))
        if (frac > 1e-9 * np.maximum(1, np.abs(arr))).any():
            k = int(np.argmax(frac))
            raise ValueError(
                f"{what}[{k}] = {arr[k]} is not an integer number of "
                "samples: in discrete time delays count samples and must be "
                "a whole number; round it, or approximate a fractional delay "
                "with wavecontrol.thiran")
        arr = np.round(arr)
    return arr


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


def _check_shared(shared, nd):
    if shared is None:
        return None
    a = np.asarray(shared)
    if a.shape != (nd,) or (nd and not np.issubdtype(a.dtype, np.integer)):
        raise ValueError(f"shared_entries must be {nd} integers (one "
                         f"representative channel per channel); got shape "
                         f"{a.shape}, dtype {a.dtype}")
    a = a.astype(np.int64)
    k = np.arange(nd)
    bad = np.flatnonzero((a < 0) | (a > k))
    if bad.size:
        raise ValueError(f"shared_entries[{bad[0]}] = {a[bad[0]]}: each "
                         "channel's representative must be itself or an "
                         "earlier channel")
    bad = np.flatnonzero(a[a] != a)
    if bad.size:
        raise ValueError(f"shared_entries[{bad[0]}] = {a[bad[0]]} names "
                         f"channel {a[bad[0]]}, which is not its own "
                         "representative")
    a.setflags(write=False)
    return a


def _check_state_map(M, n, nx, name="entry_map", what="channels"):
    """A declared map of the states (entry_map, state_output_map) as CSR."""
    if M is None:
        return None
    import scipy.sparse as sp
    try:
        M = sp.csr_matrix(M, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a numeric (n{what}, nstates) "
                        f"matrix: {exc}") from None
    if M.shape != (n, nx):
        raise ValueError(f"{name} has shape {M.shape}; the system has "
                         f"{n} {what} and {nx} states, so it needs "
                         f"({n}, {nx})")
    if not np.all(np.isfinite(M.data)):
        raise ValueError(f"{name} has entries that are not finite")
    return M


def _check_state_blocks(blocks, nd, nx, nu, entry_map):
    if blocks is None:
        return None
    try:
        parts = tuple(blocks)
    except TypeError:
        parts = ()
    if len(parts) not in (2, 3):
        raise TypeError("state_blocks must be a pair (state_block, "
                        "channel_block) of integer arrays, or a triple "
                        "with the time-dependent blocks")
    sb, cb, timed = parts[0], parts[1], parts[2:]
    out = []
    for name, a, n in (("state_block", sb, nx), ("channel_block", cb, nd)):
        a = np.asarray(a)
        if a.shape != (n,) or (n and not np.issubdtype(a.dtype, np.integer)):
            raise ValueError(f"state_blocks: {name} must be {n} integers "
                             f"(one block number per "
                             f"{'state' if name[0] == 's' else 'channel'});"
                             f" got shape {a.shape}, dtype {a.dtype}")
        if n and a.min() < 0:
            raise ValueError(f"state_blocks: {name} has the negative block "
                             f"number {a.min()}")
        a = a.astype(np.int64)
        a.setflags(write=False)
        out.append(a)
    missing = np.setdiff1d(out[1], out[0])
    if missing.size:
        raise ValueError(f"state_blocks: channels are received by block "
                         f"{missing[0]}, which has no states")
    if timed:
        tb = np.asarray(timed[0])
        if tb.ndim != 1 or (tb.size and not np.issubdtype(tb.dtype,
                                                          np.integer)):
            raise ValueError(f"state_blocks: the time-dependent blocks must "
                             f"be a list of block numbers; got shape "
                             f"{tb.shape}, dtype {tb.dtype}")
        unknown = np.setdiff1d(tb, out[0])
        if unknown.size:
            raise ValueError(f"state_blocks: time-dependent block "
                             f"{unknown[0]} has no states")
        tb = np.unique(tb).astype(np.int64)
        tb.setflags(write=False)
        out.append(tb)
    if nu:
        raise ValueError(f"state_blocks needs a core without external "
                         f"inputs (it has {nu}): a block's derivative may "
                         "depend only on its states and delayed values")
    if entry_map is None:
        raise ValueError("state_blocks needs entry_map (the channel entries "
                         "as a map of the states)")
    if entry_map.nnz:
        rows = np.repeat(np.arange(nd), np.diff(entry_map.indptr))
        blk = out[0][entry_map.indices]
        lo = np.full(nd, np.iinfo(np.int64).max)
        hi = np.full(nd, -1)
        np.minimum.at(lo, rows, blk)
        np.maximum.at(hi, rows, blk)
        bad = np.flatnonzero((hi >= 0) & (lo != hi))
        if bad.size:
            k = bad[0]
            raise ValueError(
                f"state_blocks: entry_map row {k} reads the states of blocks "
                f"{lo[k]} and {hi[k]}; each channel entry must be a map of "
                "one block's states")
    return tuple(out)


class DelaySystem(ct.InputOutputSystem):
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
        Needs `entry_map` and no external inputs.  `simulate` then lets
        the time-invariant blocks that receive a kink t0 + tau_k within a
        step take sub-steps at it (see `wavecontrol.sim.kinks`; the others
        step over theirs), and checks the declaration at t0.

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
    The core is copied when its channel signals must be renamed or a new
    `name` is given; the user's object is never modified.  A channel whose
    entry ``z`` depends directly on delayed values ``w`` (``D22 != 0`` in
    the linear case: wave reflections) makes the system of neutral /
    delay-algebraic type; `simulate` handles it, each linear analysis says
    whether it does.
    """

    def __init__(self, core, delays, *, name: str | None = None,
                 shared_entries=None, entry_map=None, state_output_map=None,
                 state_blocks=None):
        core = _as_iosystem(core, "DelaySystem core")
        if isinstance(core, DelaySystem):
            raise TypeError("DelaySystem core must be delay-free; to add "
                            "delays to a DelaySystem use interconnect()")
        if core.ninputs is None or core.noutputs is None \
                or core.nstates is None:
            raise ValueError(f"core '{core.name}' must define its numbers of "
                             "inputs, outputs and states")
        dt = core.dt
        tau = check_delays(delays, dt=dt if _is_discrete(dt) else 0,
                           what=f"delays of '{name or core.name}'")
        nd = tau.size
        if nd > core.ninputs or nd > core.noutputs:
            raise ValueError(
                f"core '{core.name}' has {core.ninputs} inputs and "
                f"{core.noutputs} outputs but {nd} delays were given: the "
                "last len(delays) inputs/outputs of the core are the "
                "channel signals w and z, so it needs at least that many")
        nu, ny = core.ninputs - nd, core.noutputs - nd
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
        self._shared = _check_shared(shared_entries, nd)
        self._entry_map = _check_state_map(entry_map, nd, core.nstates)
        self._state_output_map = _check_state_map(
            state_output_map, ny, core.nstates, "state_output_map", "outputs")
        self._state_blocks = _check_state_blocks(
            state_blocks, nd, core.nstates, nu, self._entry_map)
        super().__init__(name=core.name, inputs=0, outputs=0, states=0,
                         dt=dt)
        set_labels(self, core.input_labels[:nu], core.output_labels[:ny],
                   core.state_labels)

    # -- read-only structure -------------------------------------------------
    @property
    def core(self):
        """The delay-free python-control core (inputs [u; w], outputs [y; z])."""
        return self._core

    @property
    def delays(self) -> np.ndarray:
        """Channel delays (seconds; samples in discrete time), read-only."""
        return self._delays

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
    def state_blocks(self):
        """The declared (state_block, channel_block) pair (or triple, with
        the time-dependent blocks), or None."""
        return self._state_blocks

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
        """The same diagram with other channel delays (one per channel)."""
        tau = np.asarray(delays, dtype=float).reshape(-1)
        if tau.size != self.nchannels:
            raise ValueError(f"'{self.name}' has {self.nchannels} channels; "
                             f"got {tau.size} delays")
        new = copy.copy(self)
        new._delays = check_delays(tau, dt=self.dt if self.isdtime(
            strict=True) else 0, what=f"delays of '{self.name}'")
        new._delays.setflags(write=False)
        return new

    def scaled(self, factor: float) -> "DelaySystem":
        """The same diagram with every delay multiplied by `factor` > 0."""
        factor = float(factor)
        if not np.isfinite(factor) or factor <= 0:
            raise ValueError(f"factor must be finite and > 0; got {factor}")
        return self.with_delays(self._delays * factor)

    # -- printing ------------------------------------------------------------
    def __repr__(self) -> str:
        unit = "samples" if self.isdtime(strict=True) else "s"
        if self.nchannels <= 6:
            dl = ", ".join(f"{d:g}" for d in self._delays)
        else:
            dl = (f"{self.nchannels} delays in "
                  f"[{self._delays.min():g}, {self._delays.max():g}]")
        return (f"<DelaySystem {self.name}: {self.ninputs} inputs, "
                f"{self.noutputs} outputs, {self.nstates} states, "
                f"{self.nchannels} channels ({dl} {unit}); "
                f"core {type(self._core).__name__}>")

    def __str__(self) -> str:
        out = ct.InputOutputSystem.__str__(self)
        unit = "samples" if self.isdtime(strict=True) else "s"
        lines = [f"\nDelay channels ({self.nchannels}): "
                 f"w_k(t) = z_k(t - tau_k)"]
        for k, d in enumerate(self._delays[:20]):
            lines.append(f"  k={k}: tau = {d:g} {unit}")
        if self.nchannels > 20:
            lines.append(f"  ... ({self.nchannels - 20} more)")
        lines.append(f"Core: {type(self._core).__name__} "
                     f"'{self._core.name}'")
        return out + "\n" + "\n".join(lines)

    def __call__(self, *args, **kwargs):
        # control.nlsys(sys) takes the system as its update function and
        # calls it as f(t, x, u, params)
        _refuse_python_control("control.nlsys")

    # Arithmetic of python-control systems does not know about delays.
    def _no_arithmetic(self, other):
        raise TypeError("DelaySystem does not support arithmetic (*, +, -): "
                        "connect it with wavecontrol.interconnect")

    __mul__ = __rmul__ = __add__ = __radd__ = __sub__ = __rsub__ = \
        _no_arithmetic


def _refuse_python_control(what):
    raise TypeError(
        f"a DelaySystem cannot be used in {what}: python-control knows "
        "nothing of its delay channels; build the diagram with "
        "wavecontrol.interconnect (same arguments and signal names)")


def _signal_count(arg, prefix, what):
    """Normalise an inputs/outputs argument to a list of labels."""
    if isinstance(arg, (int, np.integer)) and not isinstance(arg, bool):
        if arg < 1:
            raise ValueError(f"{what} must be >= 1; got {arg}")
        return [f"{prefix}[{i}]" for i in range(int(arg))]
    if isinstance(arg, str):
        return [arg]
    if isinstance(arg, Sequence) and arg and all(
            isinstance(s, str) for s in arg):
        if len(set(arg)) != len(arg):
            raise ValueError(f"{what} names must be unique; got {list(arg)}")
        return list(arg)
    raise TypeError(f"{what} must be a positive count or a list of signal "
                    f"names; got {arg!r}")


def delay(T, inputs=1, outputs=None, name: str | None = None, dt=None
          ) -> DelaySystem:
    """A pure transport delay block, y(t) = u(t - T), of any width.

    Parameters
    ----------
    T : float or array_like
        Delay in seconds (> 0 and finite); one value for all signals or one
        per signal.  In discrete time (`dt` given) T counts samples and must
        be a whole number; the delay is then exact.  ``T = 0`` gives a
        pass-through (y = u) without delay channel, so that sweeps of the
        delay down to zero stay valid; note that a loop closed through a
        zero delay is algebraic.
    inputs : int or list of str, optional
        Number of signals or their names (default one signal, ``u[0]``).
    outputs : int or list of str, optional
        Output names (default ``y[i]``); must match the number of inputs.
    name : str, optional
        Block name, used in ``'name.signal'`` specifications.
    dt : float or True, optional
        Sampling time: makes a discrete-time delay of T samples.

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
    if dt is not None and not (dt is True or (np.isscalar(dt) and dt > 0)):
        raise ValueError(f"dt must be a sampling time > 0 or True; got {dt!r}")
    tau = check_delays(T, dt=dt if dt is not None else 0, what="delay T",
                       allow_zero=True)
    if tau.size == 1:
        tau = np.full(n, tau[0])
    elif tau.size != n:
        raise ValueError(f"delay: got {tau.size} delays for {n} signals; "
                         "give one delay or one per signal")
    chan = np.flatnonzero(tau > 0)
    m = chan.size
    # Static core: y_i = w_c (delayed) or u_i (zero delay); z_c = u_i.
    D = np.zeros((n + m, n + m))
    direct = np.setdiff1d(np.arange(n), chan)
    D[direct, direct] = 1.0
    D[chan, n + np.arange(m)] = 1.0
    D[n + np.arange(m), chan] = 1.0
    kw = {} if dt is None else {"dt": dt}
    core = ct.ss(np.zeros((0, 0)), np.zeros((0, n + m)),
                 np.zeros((n + m, 0)), D,
                 inputs=in_labels + _channel_labels(CHANNEL_IN, m),
                 outputs=out_labels + _channel_labels(CHANNEL_OUT, m),
                 name=name, **kw)
    return DelaySystem(core, tau[chan])


def interconnect(syslist, connections=None, inplist=None, outlist=None,
                 **kwargs) -> DelaySystem:
    """Interconnect python-control systems, delay blocks and DelaySystems.

    Takes the same arguments and signal-name syntax as
    `control.interconnect` (connections, inplist, outlist, inputs, outputs,
    states, params, name, dt, check_unused, add_unused, ignore_inputs,
    ignore_outputs, warn_duplicate, debug).  Signals of a `DelaySystem` or
    delay block are its external ones (``'D.u'``, ``'D.y'``); its channels
    are carried over.

    Returns
    -------
    DelaySystem
        Core: the python-control interconnection of the members' cores
        (`control.interconnect` semantics; a ``LinearICSystem`` when all are
        linear), with the channel inputs ``w`` and outputs ``z`` of every
        member appended after the external inputs and outputs; delays: the
        members' channels in the order of `syslist`.

    Notes
    -----
    Each member's internal channel signals are reserved (``w$[k]``,
    ``z$[k]``) and never take part in the user's connections.  Without delay
    channels the result is still a `DelaySystem` (with none), so code can
    treat every result alike; its `core` is the plain python-control system.
    """
    if not isinstance(syslist, (list, tuple)) or not syslist:
        raise TypeError("syslist must be a non-empty list of systems")
    members = [_as_iosystem(s, f"syslist[{i}]") for i, s in
               enumerate(syslist)]
    cores, chans, delays = [], [], []
    for isys, s in enumerate(members):
        if isinstance(s, DelaySystem):
            cores.append(s.core)
            for k in range(s.nchannels):
                chans.append((isys, s.ninputs + k, s.noutputs + k))
            delays.extend(s.delays.tolist())
        else:
            cores.append(s)
    check_unused = kwargs.pop("check_unused", True)
    add_unused = kwargs.pop("add_unused", False)
    ign_in = list(kwargs.pop("ignore_inputs", None) or [])
    ign_out = list(kwargs.pop("ignore_outputs", None) or [])
    if check_unused or add_unused:
        ign_in += [(isys, iw) for isys, iw, _ in chans]
        ign_out += [(isys, iz) for isys, _, iz in chans]
        extra = {"ignore_inputs": ign_in, "ignore_outputs": ign_out}
    else:
        if ign_in or ign_out:
            raise ValueError("check_unused is False, but either "
                             "ignore_inputs or ignore_outputs non-empty")
        extra = {}
    if isinstance(connections, list) and not connections:
        # python-control reads [] as a single empty connection
        connections = ()
    linear = all(isinstance(c, ct.StateSpace) for c in cores)
    try:
        sys1 = ct.interconnect(cores, connections, inplist, outlist,
                               check_unused=check_unused,
                               add_unused=add_unused, **extra, **kwargs)
        exact = False
    except (ct.ControlDimension, RuntimeError, ValueError) as err:
        if not linear or (isinstance(err, RuntimeError)
                          and "algebraic loop" not in str(err)):
            raise
        # python-control could not make the linear interconnection: no
        # inputs (an autonomous loop whose inputs are all channels), or a
        # loop of direct feedthroughs.  Lay it out with nonlinear stand-ins
        # of the same signals and close it exactly below; an error of the
        # user's (a bad signal name) is raised as python-control raised it.
        try:
            sys1 = ct.interconnect(
                [_stand_in(c) for c in cores], connections, inplist,
                outlist, check_unused=check_unused, add_unused=add_unused,
                **extra, **kwargs)
        except Exception:
            raise err from None
        exact = True
    if not chans and not exact:
        return DelaySystem(sys1, [])
    subs = [_same_name(c, m) for c, m in zip(cores, sys1.syslist)]

    # Append the channels: inputs w -> member w inputs, outputs z <- member z.
    n_sub_in = sum(s.ninputs for s in subs)
    n_sub_out = sum(s.noutputs for s in subs)
    nd = len(chans)
    W = np.zeros((n_sub_in, nd))
    Z = np.zeros((nd, n_sub_out + n_sub_in))
    for c, (isys, iw, iz) in enumerate(chans):
        W[sys1.input_offset[isys] + iw, c] = 1.0
        Z[c, sys1.output_offset[isys] + iz] = 1.0
    # The channel inputs of members are not externally driven in sys1.
    in_labels = sys1.input_labels + _channel_labels(CHANNEL_IN, nd)
    out_labels = sys1.output_labels + _channel_labels(CHANNEL_OUT, nd)
    new = ct.InterconnectedSystem(
        subs, connections=[], inplist=[], outlist=[], inputs=in_labels,
        outputs=out_labels, states=sys1.state_labels, params=sys1.params,
        dt=sys1.dt, name=sys1.name, warn_duplicate=False)
    new.set_connect_map(sys1.connect_map.copy())
    new.set_input_map(np.hstack([sys1.input_map, W]))
    new.set_output_map(np.vstack([sys1.output_map, Z]))
    if linear:
        _loop_matrix(new)
        try:
            new = ct.LinearICSystem(new, None)
        except (ct.ControlDimension, RuntimeError, ValueError) as err:
            if isinstance(err, RuntimeError) and \
                    "algebraic loop" not in str(err):
                raise
            new = _closed_linear(new)
    return DelaySystem(new, delays)


def _closed_linear(ic):
    """The exact state space of an interconnection of linear blocks,
    loops of direct feedthrough included (where they are well posed).

    With the members' stacked matrices (A, B, C, D), sub-inputs v and
    sub-outputs q: v = M q + N u, q = C x + D v, so
    q = (I - D M)^-1 (C x + D N u); the outputs are ``output_map @ [q; v]``.
    """
    blocks = ic.syslist
    A = _block_diag([np.asarray(b.A, dtype=float) for b in blocks])
    B = _block_diag([np.asarray(b.B, dtype=float) for b in blocks])
    C = _block_diag([np.asarray(b.C, dtype=float) for b in blocks])
    D = _block_diag([np.asarray(b.D, dtype=float) for b in blocks])
    M = np.asarray(ic.connect_map, dtype=float)
    N = np.asarray(ic.input_map, dtype=float)
    O = np.asarray(ic.output_map, dtype=float)
    L = _loop_matrix(ic, D, M)
    Lx = np.linalg.solve(L, C)                     # q = Lx x + Lu u
    Lu = np.linalg.solve(L, D @ N)
    Vx, Vu = M @ Lx, M @ Lu + N                    # v = Vx x + Vu u
    Ox, Ov = O[:, :D.shape[0]], O[:, D.shape[0]:]
    if ic.ninputs == 0:
        # python-control has no state space without inputs
        Ac, Cc = A + B @ Vx, Ox @ Lx + Ov @ Vx
        return ct.nlsys(lambda t, x, u, p: Ac @ x, lambda t, x, u, p: Cc @ x,
                        inputs=0, outputs=ic.output_labels,
                        states=ic.state_labels, name=ic.name, dt=ic.dt)
    return ct.ss(A + B @ Vx, B @ Vu, Ox @ Lx + Ov @ Vx, Ox @ Lu + Ov @ Vu,
                 inputs=ic.input_labels, outputs=ic.output_labels,
                 states=ic.state_labels, name=ic.name, dt=ic.dt)


def _loop_matrix(ic, D=None, M=None):
    """I - D M of an interconnection of linear blocks (D: the members'
    feedthroughs, M: the connections), or a ValueError naming the blocks
    of an ill-posed algebraic loop (I - D M singular)."""
    if D is None:
        D = _block_diag([np.asarray(b.D, dtype=float) for b in ic.syslist])
        M = np.asarray(ic.connect_map, dtype=float)
    L = np.eye(D.shape[0]) - D @ M
    if L.size and np.linalg.cond(L) > 1e12:
        null = np.linalg.svd(L)[2][-1]
        names = [b.name for b, o0 in zip(ic.syslist, ic.output_offset)
                 if np.any(np.abs(null[o0:o0 + b.noutputs]) > 1e-8)]
        raise ValueError(
            f"ill-posed algebraic loop through {names}: the loop of direct "
            "feedthroughs has gain 1 (I - D singular), so its signals are "
            "not determined; add dynamics or change a gain in the loop")
    return L


def _block_diag(mats):
    """Block-diagonal stack of dense matrices (any of them may be empty)."""
    rows = sum(m.shape[0] for m in mats)
    cols = sum(m.shape[1] for m in mats)
    out = np.zeros((rows, cols))
    r = c = 0
    for m in mats:
        out[r:r + m.shape[0], c:c + m.shape[1]] = m
        r, c = r + m.shape[0], c + m.shape[1]
    return out


def _stand_in(core):
    """A nonlinear system with the signals of a linear `core` (its maps
    only serve to lay out an interconnection)."""
    return ct.nlsys(None if core.nstates == 0 else
                    (lambda t, x, u, p: np.zeros(core.nstates)),
                    lambda t, x, u, p: np.zeros(core.noutputs),
                    inputs=core.input_labels, outputs=core.output_labels,
                    states=core.state_labels or None, name=core.name,
                    dt=core.dt)


def _same_name(core, member):
    """The member of an interconnection for `core`: the core itself, or the
    copy python-control made of it (a duplicate), or, for a stand-in, the
    core under the stand-in's name."""
    if isinstance(member, ct.StateSpace) or member is core:
        return member
    if type(member) is ct.NonlinearIOSystem and isinstance(core,
                                                          ct.StateSpace):
        if member.name == core.name:
            return core
        return core.copy(name=member.name)
    return member
