"""Joining (core, delays) pairs into one bigger core: the step shared by
`interconnect` and the block-diagram algebra (``*``, ``+``, ``-``,
``feedback``).

A member is a python-control system or a *delayed* system: any object with
a delay-free ``core`` (inputs ``[u; w]``, outputs ``[y; z]``) and its
``delays`` (one per channel).  Such members are recognised by these two
attributes, not by their class, so that this module sits below the one that
defines `DelaySystem` (imports point downward only).  Joining the members
puts their cores side by side in one python-control interconnection and
appends every member's channels after the external signals; when all cores
are linear the result is closed into one exact state space, algebraic loops
of direct feedthrough included (ill-posed loops are refused).
"""

from __future__ import annotations

import copy
import functools

import numpy as np
import control as ct
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from . import pcontrol
from .checks import _is_discrete

__all__: list[str] = []

#: Base names of the channel signals of a core (``w$[k]`` in, ``z$[k]`` out).
#: The ``$`` marks them as generated, as python-control's own ``$copy``; it
#: keeps them apart from user signal names in implicit interconnection.
CHANNEL_IN = "w$"
CHANNEL_OUT = "z$"


def _channel_labels(base: str, n: int, start: int = 0) -> list[str]:
    """``[base[start], ..., base[start + n - 1]]``, a new list each call; the
    names of the last two calls' sizes are kept (a network's core and its
    `DelaySystem` ask for the same 10^5 names in turn: they are made once,
    and compared as the same objects)."""
    return list(_labels_kept(base, n, start))


@functools.lru_cache(maxsize=2)
def _labels_kept(base: str, n: int, start: int) -> tuple[str, ...]:
    return tuple([f"{base}[{k}]" for k in range(start, start + n)])


class DeferredNames(dict):
    """python-control's name -> index dictionary of a core's inputs or
    outputs, ``external names + [base[0], ..., base[n - 1]]``, filled when
    first read.

    A large network's core has 10^5 to 10^6 channel signals; making their
    names and dictionaries took most of the network's build, and nothing
    on the way to a simulation reads them (`DelaySystem` asks
    `deferred_channels` instead).  Every dict operation fills it first, so
    python-control and any other reader see the plain dictionary; a deep
    copy of a core keeps it deferred.
    """

    __slots__ = ("_spec",)

    def __init__(self, external=(), base: str | None = None, n: int = 0):
        super().__init__()
        self._spec: tuple | None = None if base is None else (
            list(external), base, int(n))

    def _filled(self) -> dict:
        spec = self._spec
        if spec is not None:
            self._spec = None
            ext, base, n = spec
            dict.update(self, zip(ext + _channel_labels(base, n),
                                  range(len(ext) + n)))
        return self

    def deferred(self, base: str, n: int) -> list | None:
        """The external names while the last `n` names are still the
        deferred ``base[k]``, else None."""
        spec = self._spec
        if spec is None or spec[1:] != (base, n):
            return None
        return list(spec[0])

    def __deepcopy__(self, memo):
        spec = self._spec
        if spec is not None:
            return DeferredNames(*spec)
        return copy.deepcopy(dict(self), memo)

    def __reduce_ex__(self, protocol):
        return dict, (dict(self._filled()),)


def _filling(name):
    method = getattr(dict, name)

    def filled(self, *args, **kwargs):
        return method(self._filled(), *args, **kwargs)
    filled.__name__ = name
    filled.__doc__ = method.__doc__
    return filled


for _name in ("__getitem__", "__setitem__", "__delitem__", "__contains__",
              "__iter__", "__reversed__", "__len__", "__eq__", "__ne__",
              "__repr__", "__or__", "__ror__", "__ior__", "__sizeof__",
              "get", "keys", "values", "items", "copy", "pop", "popitem",
              "setdefault", "update", "clear"):
    setattr(DeferredNames, _name, _filling(_name))
del _name


def name_core_deferred(core, inputs, outputs, states, nchannels: int
                       ) -> None:
    """Name `core`'s signals: its external inputs and outputs (lists of
    str) and its states, then `nchannels` channel signals ``w$[k]`` in and
    ``z$[k]`` out whose names are deferred (`DeferredNames`)."""
    from .checks import set_labels
    if isinstance(nchannels, bool) or not isinstance(
            nchannels, (int, np.integer)) or nchannels < 0:
        raise ValueError(f"nchannels must be a whole number >= 0; got "
                         f"{nchannels!r}")
    nd = int(nchannels)
    inputs, outputs = list(inputs), list(outputs)
    set_labels(core, inputs, outputs, states)
    core.input_index = DeferredNames(inputs, CHANNEL_IN, nd)
    core.output_index = DeferredNames(outputs, CHANNEL_OUT, nd)
    core.ninputs = len(inputs) + nd
    core.noutputs = len(outputs) + nd


def deferred_channels(core, nchannels: int):
    """(external input names, external output names) of a core whose last
    `nchannels` inputs and outputs still carry deferred channel names (see
    `name_core_deferred`), else None."""
    i, o = getattr(core, "input_index", None), getattr(
        core, "output_index", None)
    if not (isinstance(i, DeferredNames) and isinstance(o, DeferredNames)):
        return None
    ext_in = i.deferred(CHANNEL_IN, nchannels)
    ext_out = o.deferred(CHANNEL_OUT, nchannels)
    return None if ext_in is None or ext_out is None else (ext_in, ext_out)


def lft_parts(sys):
    """``(core, delays)`` of a delayed system (an object with a ``core``
    and ``delays``, as `DelaySystem`), or None for anything else."""
    core = getattr(sys, "core", None)
    delays = getattr(sys, "delays", None)
    if core is None or delays is None or not isinstance(
            core, ct.InputOutputSystem):
        return None
    if getattr(sys, "timing", None) is not None:
        # timed channels: an object array of floats and TimedChannels
        out = np.empty(len(sys.timing), dtype=object)
        out[:] = sys.channel_delays
        return core, out
    return core, np.asarray(delays, dtype=float)


class _InSamples:
    """A continuous-time delayed member re-read in a discrete time base:
    its core with the sampling time, its delays counted in samples (what
    `lft_parts` reads)."""

    def __init__(self, sys, core, delays):
        self.name, self.core, self.delays = sys.name, core, delays
        self.timing = None
        self.dt = core.dt


def _timebase_text(dt) -> str:
    if dt is None:
        return "dt=None (unspecified: a static block)"
    if dt is True:
        return "discrete, dt=True (unspecified sampling time)"
    return f"discrete, dt={dt:g}" if _is_discrete(dt) else \
        "continuous, dt=0"


def adopt_timebase(members: list) -> list:
    """The members of an interconnection on one time base.

    A delayed member with no time base of its own (``dt=None``: static
    cores, as `delay(T)` without `dt`) whose delays are in seconds meets a
    discrete-time member (sampling time h): each delay becomes T / h
    samples when that is a whole number (within rounding), exactly; else a
    ValueError names both time bases.  A continuous-time member (dt = 0)
    with a discrete one is refused, as python-control refuses mixing time
    bases, naming both.  Other members are returned as they are.
    """
    ref = next((m for m in members if _is_discrete(getattr(m, "dt", None))),
               None)
    if ref is None:
        return list(members)
    out = []
    for m in members:
        dt = getattr(m, "dt", None)
        if dt == 0 and dt is not False and not _is_discrete(dt):
            raise ValueError(
                f"'{m.name}' is continuous-time ({_timebase_text(dt)}) and "
                f"'{ref.name}' is {_timebase_text(ref.dt)}: python-control "
                "does not mix time bases; discretise the continuous system "
                "(wavecontrol.c2d(sys, Ts), exact for input and output "
                "delays) or make the other continuous")
        parts = lft_parts(m)
        if dt is not None or parts is None or parts[1].size == 0:
            out.append(m)
            continue
        out.append(_in_samples(m, parts, ref))
    return out


def _in_samples(m, parts, ref):
    """`m` (delays in seconds, dt=None) in the discrete time base of `ref`
    when every delay is a whole number of its samples."""
    core, tau = parts
    h = ref.dt
    where = (f"'{m.name}' has delays in seconds ({_timebase_text(None)}) "
             f"and '{ref.name}' is {_timebase_text(h)}")
    if tau.dtype == object:
        raise ValueError(f"{where}, a discrete-time system: time-varying, "
                         "switched and sampled channels need a "
                         "continuous-time diagram")
    if h is True:
        raise ValueError(f"{where}: a delay in seconds has no length in "
                         "samples there; give the delay in samples, "
                         "wavecontrol.delay(n, dt=True), or a sampling time")
    n = tau / h
    frac = np.abs(n - np.round(n))
    if np.any(frac > 1e-9 * np.maximum(1.0, np.abs(n))):
        k = int(np.argmax(frac))
        raise ValueError(
            f"{where}: its delay {tau[k]:g} s is {n[k]:.6g} samples of "
            f"{h:g} s, not a whole number, so it has no exact discrete "
            "form; give a multiple of the sampling time, or a fractional "
            "delay as wavecontrol.thiran(T, dt)")
    core = copy.deepcopy(core)
    core.dt = h
    return _InSamples(m, core, np.round(n).astype(float))


def join(members, connect, inmap, outmap, *, inputs, outputs, name=None):
    """The ``(core, delays)`` of an interconnection of `members`.

    Parameters
    ----------
    members : list
        python-control state-space / nonlinear systems or delayed systems
        (see `lft_parts`); transfer functions must be converted before.
    connect : (sum of member inputs, sum of member outputs) array
        Member input i is the sum of ``connect[i, j]`` times member output j
        (external signals only: the members' channels stay closed through
        their own delays).
    inmap : (sum of member inputs, len(inputs)) array
        How the new system's inputs drive the member inputs.
    outmap : (len(outputs), sum of member outputs + sum of member inputs)
        The new system's outputs as combinations of the member outputs and
        member inputs.
    inputs, outputs : list of str
        External signal names of the result.
    name : str, optional
        Name of the result (default: python-control's generated 'sys[k]').

    Returns
    -------
    (core, delays)
        A core with inputs ``[u; w]`` and outputs ``[y; z]`` (the channels
        of the members in their order) and the delays of those channels.
        A plain `control.StateSpace` when every core is linear.

    Notes
    -----
    The joined core has no parameters of its own (``params={}``): each
    member keeps its own defaults, so that same-named parameters of
    different members do not overwrite each other (python-control merges
    them into one namespace).  Parameters passed when the result is
    evaluated still reach every member, as in python-control.
    """
    cores, chans, delays = [], [], []
    nu, ny = [], []
    for isys, m in enumerate(adopt_timebase(members)):
        parts = lft_parts(m)
        core, tau = parts if parts is not None else (m, np.zeros(0))
        cores.append(core)
        nu.append(core.ninputs - tau.size)
        ny.append(core.noutputs - tau.size)
        chans.extend((isys, nu[-1] + k, ny[-1] + k) for k in range(tau.size))
        delays.extend(tau.tolist())
    # expansions: external member signals -> all core signals
    in_off = np.cumsum([0] + [c.ninputs for c in cores])
    out_off = np.cumsum([0] + [c.noutputs for c in cores])
    Ein = np.zeros((in_off[-1], sum(nu)))
    Eout = np.zeros((out_off[-1], sum(ny)))
    ei = eo = 0
    for i in range(len(cores)):
        Ein[in_off[i] + np.arange(nu[i]), ei + np.arange(nu[i])] = 1.0
        Eout[out_off[i] + np.arange(ny[i]), eo + np.arange(ny[i])] = 1.0
        ei, eo = ei + nu[i], eo + ny[i]
    outmap = np.asarray(outmap, dtype=float)
    states = [s for c in cores for s in c.state_labels]
    core = close(cores, chans, Ein @ np.asarray(connect, float) @ Eout.T,
                 Ein @ np.asarray(inmap, float),
                 np.hstack([outmap[:, :sum(ny)] @ Eout.T,
                            outmap[:, sum(ny):] @ Ein.T]),
                 inputs=list(inputs), outputs=list(outputs),
                 states=states if len(set(states)) == len(states) else None,
                 params={}, name=name, exact=True)
    return core, _channel_array(delays)


def _channel_array(delays: list) -> np.ndarray:
    """The joined channel list: floats, or an object array when some
    channel has a timing law (see `timing.TimedChannel`)."""
    if any(not isinstance(d, float) for d in delays):
        out = np.empty(len(delays), dtype=object)
        out[:] = delays
        return out
    return np.asarray(delays, dtype=float)


def close(subs, chans, connect_map, input_map, output_map, *, inputs,
          outputs, states=None, params=None, dt=None, name=None,
          exact=False):
    """The core of an interconnection of the member cores `subs` with the
    channels `chans` appended after the external signals.

    `connect_map`, `input_map` and `output_map` are python-control's maps
    of the interconnection over all member signals (channels included,
    left unconnected); ``chans[c] = (member, core input of w, core output
    of z)``.  With all members linear the result is a state space: a
    ``LinearICSystem`` (unless `exact`), else, or when python-control
    finds an algebraic loop, the exact closed form of `_closed_linear`.
    """
    n_sub_in = sum(s.ninputs for s in subs)
    n_sub_out = sum(s.noutputs for s in subs)
    in_off = np.cumsum([0] + [s.ninputs for s in subs])
    out_off = np.cumsum([0] + [s.noutputs for s in subs])
    nd = len(chans)
    W = np.zeros((n_sub_in, nd))
    Z = np.zeros((nd, n_sub_out + n_sub_in))
    for c, (isys, iw, iz) in enumerate(chans):
        W[in_off[isys] + iw, c] = 1.0
        Z[c, out_off[isys] + iz] = 1.0
    kw = {} if states is None else {"states": states}
    if params is not None:
        kw["params"] = params
    new = ct.InterconnectedSystem(
        subs, connections=[], inplist=[], outlist=[],
        inputs=inputs + _channel_labels(CHANNEL_IN, nd),
        outputs=outputs + _channel_labels(CHANNEL_OUT, nd), dt=dt,
        name=name, warn_duplicate=False, **kw)
    new.set_connect_map(np.asarray(connect_map, dtype=float).copy())
    new.set_input_map(np.hstack([input_map, W]))
    new.set_output_map(np.vstack([output_map, Z]))
    if not all(isinstance(s, ct.StateSpace) for s in subs):
        return new
    if exact:
        return _closed_linear(new)
    _loop_matrix(new)
    try:
        return ct.LinearICSystem(new, None)
    except (ct.ControlDimension, RuntimeError, ValueError) as err:
        if isinstance(err, RuntimeError) and \
                "algebraic loop" not in str(err):
            raise
        return _closed_linear(new)


def _closed_linear(ic):
    """The exact state space of an interconnection of linear blocks,
    loops of direct feedthrough included (where they are well posed).

    With the members' stacked matrices (A, B, C, D), sub-inputs v and
    sub-outputs q: v = M q + N u, q = C x + D v, so
    q = (I - D M)^-1 (C x + D N u); the outputs are ``output_map @ [q; v]``.
    """
    maps = pcontrol.interconnection_maps(ic)
    blocks = maps.syslist
    A = _block_diag([np.asarray(b.A, dtype=float) for b in blocks])
    B = _block_diag([np.asarray(b.B, dtype=float) for b in blocks])
    C = _block_diag([np.asarray(b.C, dtype=float) for b in blocks])
    D = _block_diag([np.asarray(b.D, dtype=float) for b in blocks])
    M = np.asarray(maps.connect_map, dtype=float)
    N = np.asarray(maps.input_map, dtype=float)
    O = np.asarray(maps.output_map, dtype=float)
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
    maps = pcontrol.interconnection_maps(ic)
    for b in maps.syslist:
        _check_finite(b)
    if D is None:
        D = _block_diag([np.asarray(b.D, dtype=float)
                         for b in maps.syslist])
        M = np.asarray(maps.connect_map, dtype=float)
    G = D @ M
    L = np.eye(D.shape[0]) - G
    part = singular_loop(L, G)
    if part is not None:
        sub = L[np.ix_(part, part)]
        null = np.zeros(L.shape[0])
        null[part] = np.linalg.svd(sub)[2][-1]
        names = [b.name for b, o0 in zip(maps.syslist, maps.output_offset)
                 if np.any(np.abs(null[o0:o0 + b.noutputs]) > 1e-8)]
        raise ValueError(
            f"ill-posed algebraic loop through {names}: the loop of direct "
            "feedthroughs has gain 1 (I - D singular), so its signals are "
            "not determined; add dynamics or change a gain in the loop")
    return L


def _check_finite(sys) -> None:
    """A ValueError naming `sys` when its state-space matrices hold NaN or
    inf (where numpy's solvers would fail with no name)."""
    bad = [k for k in "ABCD" if not np.all(np.isfinite(np.asarray(
        getattr(sys, k), dtype=float)))]
    if bad:
        raise ValueError(
            f"system '{sys.name}' has NaN or inf entries in its "
            f"{'/'.join(bad)} matrix: every gain and coefficient must be "
            "finite")


#: past this condition number (after equilibration), a loop is singular
_SINGULAR = 1e12


def singular_loop(L: np.ndarray, G: np.ndarray):
    """The indices of a singular part of the loop matrix ``L = I - G``,
    or None when it is invertible.

    Decided on the structure first: after a permutation to the strongly
    connected components of G's graph, L is block triangular, so only the
    components that hold a cycle of G can make it singular (a series
    chain with no loop never does, however large its gains).  Each such
    diagonal block is judged by its condition number after Ruiz
    equilibration (row and column scalings, which change no singularity),
    so that entries of very different sizes (a gain of 1e6 closing a loop
    with one of 1) do not read as singular.
    """
    if L.size == 0:
        return None
    pattern = G != 0
    ncomp, labels = connected_components(csr_matrix(pattern),
                                         directed=True, connection="strong")
    for c in range(ncomp):
        idx = np.flatnonzero(labels == c)
        if idx.size == 1 and not pattern[idx[0], idx[0]]:
            continue                      # no cycle through it: L_ii = 1
        if _equilibrated_cond(L[np.ix_(idx, idx)]) > _SINGULAR:
            return idx
    return None


def _equilibrated_cond(M: np.ndarray) -> float:
    """Condition number of M after Ruiz equilibration (rows and columns
    scaled to unit largest entry)."""
    M = np.array(M, dtype=float)
    for _ in range(30):
        r = np.sqrt(np.max(np.abs(M), axis=1))
        c = np.sqrt(np.max(np.abs(M), axis=0))
        if np.any(r == 0) or np.any(c == 0):
            return np.inf                 # a zero row or column
        M = M / r[:, None] / c[None, :]
        if np.all(np.abs(r - 1) < 1e-3) and np.all(np.abs(c - 1) < 1e-3):
            break
    return float(np.linalg.cond(M))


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
