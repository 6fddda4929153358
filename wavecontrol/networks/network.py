"""Networks of python-control subsystems joined by time-delayed links.

Wang & Slotine, "Contraction analysis of time-delayed communications using
simplified wave variables", Section 3: agents i = 1, ..., n run

    x_i' = sum_{j in N_i} K_ji (x_j(t - T_ji) - x_i(t))
           + sum_leaders gamma_i K_0i (x_0(t - T_0i) - x_i(t))

(continuous time) or, in discrete time with integer delays,

    x_i(t+1) = x_i(t) + 1/k_i sum_j (x_j(t - T_ji) - x_i(t)) [+ leader],
    k_i = 1 + n_i (+ gamma_i).

A `Network` holds the nodes (each a python-control system whose inputs are
the m-dimensional coupling term and whose m outputs are the exchanged
signals, usually its state), the directed links j -> i with gain K_ji and
delay T_ji, and the leaders.  It builds the same dynamics two ways:

- `Network.block_diagram` -- python-control blocks (one per node, one static
  coupling block per node, one `delay` block per delayed link) joined by
  `wavecontrol.interconnect`: readable, for small networks;
- `Network.vectorised` -- one `control.nlsys` core evaluating all nodes at
  once with scipy.sparse coupling matrices: for large networks.

Both are `DelaySystem` objects with the same states, outputs and delays, so
`wavecontrol.simulate` gives the same trajectories (to the integrator's
round-off).  `consensus_network` is the short factory for the paper's
linear protocol.

This module holds `Network` (its state, properties, `system`, `simulate`)
and the factories `consensus_network` and `random_delays`; the parts it
delegates to are `graphs` (graph parsing), `specs` (links, leaders, gains,
delays), `nodes` (node models), `diagram` and `vectorised` (the two build
paths).
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from typing import Any, Mapping

import numpy as np
import control as ct

from ..core.delaysys import DelaySystem
from ..sim.simulate import simulate as _simulate
from ..sim.problem import resolve_aliases
from .diagram import _block_diagram
from .graphs import _parse_graph, _parse_links, _positive_int
from .nodes import (_check_node_model, _default_node, _group_nodes,
                    _parse_models, _time_base)
from .specs import (Leader, Link, _apply_scale, _check_symmetric_claim,
                    _draw_uniform, _infer_m, _parse_delays, _parse_gains,
                    _split_link_timing,
                    _parse_leaders)
from .structure import check_structure as _check_structure
from .vectorised import _vectorised_core

__all__ = ["Network", "consensus_network", "random_delays"]

#: Networks with at most this many nodes use the block-diagram path when
#: ``path='auto'``; larger ones the vectorised core.
BLOCK_DIAGRAM_MAX_NODES = 20


def random_delays(links: Any, mean: float = 0.5, spread: float = 0.2,
                  seed: int | None = 0, dt: float | None = None) -> dict:
    """Seeded random delays, one per link, uniform around `mean`.

    Parameters
    ----------
    links : Network, sequence of (j, i) pairs
        The links to draw for (a `Network`'s own links when one is given).
    mean, spread : float
        Delays are uniform on ``[mean - spread, mean + spread]`` (seconds);
        in discrete time (`dt` given) whole numbers of samples drawn
        uniformly from the integers in that interval.
    seed : int or None
        Seed of ``numpy.random.default_rng``.
    dt : float, optional
        Draw integer sample delays.

    Returns
    -------
    dict
        ``{(j, i): T_ji}``, usable as the `delays` argument of `Network`.

    Notes
    -----
    "Around 0.5 s" in the paper's examples is not quantified; the default
    spread of 0.2 s is this toolbox's choice.
    """
    if isinstance(links, Network):
        links = [(lk.src, lk.dst) for lk in links.links]
    links = [tuple(lk) for lk in links]
    lo, hi = float(mean) - float(spread), float(mean) + float(spread)
    if not (np.isfinite(lo) and np.isfinite(hi)) or spread < 0 or lo < 0:
        raise ValueError(f"random_delays: need 0 <= mean - spread and "
                         f"spread >= 0; got mean={mean}, spread={spread}")
    vals = _draw_uniform(lo, hi, len(links), seed, dt is not None,
                         "random_delays")
    return dict(zip(links, vals.tolist()))


class Network:
    """Agents joined by time-delayed, weighted, directed links.

    Parameters
    ----------
    graph : networkx graph, object with ``.nodes`` and ``.edges``, list of
        (j, i) pairs or an (E, 2) integer array
        The links.  An undirected graph (or an edge list with
        ``directed=False``, the default for edge lists) gives two links
        j -> i and i -> j per edge, in that order; a directed one a link
        j -> i per edge (j sends, i receives).
    node_model : python-control system or dict, optional
        The agents: one system shared by all nodes, or ``{label: system}``.
        Each has m inputs (the coupling term u_i) and m outputs (the
        exchanged signals y_i, usually its state) without direct
        feedthrough.  Default: the integrator ``x' = u`` (``x(t+1) = x +
        u`` in discrete time) of dimension `m`: the paper's protocol.
    gain : float, (m, m) array, dict or array_like, optional
        K_ji: one value for all links, ``{(j, i): K_ji}`` for every link,
        or an array with one scalar or (m, m) matrix per link in link
        order.  Default 1.
    gain_factor : (m, r) array or dict, optional
        G_ji instead of `gain`: K_ji = G_ji G_ji^T.
    delays : float, dict, array_like or tuple, optional
        T_ji: one value, ``{(j, i): T_ji}`` for every link, one per link in
        link order, or ``("uniform", low, high, seed)`` (integers in
        [low, high] in discrete time).  Seconds, or samples in discrete
        time.  Default 0 (no delay: direct connections).  In continuous
        time a value may be a timing law (`wavecontrol.varying_delay`,
        `piecewise_delay`, `sampled`); a law spanning one channel per link
        (in link order) gives every link its own, one of one channel is
        shared by all links (one realisation: the same losses).
    leaders : Leader or sequence of Leader, optional
        Leaders x0 with links gamma_i K_0i to chosen followers.
    scale : None, "average", dict or array_like, optional
        Divide all incoming gains of node i (links and leader links) by
        k_i: the per-node gain K_i = G G^T / k_i of the remark after
        Theorem 3.  ``"average"`` takes k_i = 1 + n_i + gamma_i (n_i
        incoming links, gamma_i incoming leader links): the discrete-time
        law of Theorem 5.
    symmetric : bool, optional
        Claim that links come in pairs with K_ij = K_ji symmetric positive
        definite; checked (ValueError naming the link otherwise).
    directed : bool, optional
        For edge lists: whether each pair is one directed link (default
        False).  For graph objects it must agree with the graph.
    nodes : sequence, optional
        Node labels and their order (default: the graph's, or order of
        first appearance in an edge list; sorted for an integer array).
    m : int, optional
        Dimension of the exchanged signals (default: from the node model or
        the gains, else 1).
    dt : float or True, optional
        Sampling time: a discrete-time network (integer sample delays).
    vectorised : bool, optional
        For the vectorised path: None (default) tries the node model's
        functions on stacked arrays ``(nstates, n)`` and uses them when
        they agree with per-node evaluation at a random point, else loops
        over nodes; True requires it (ValueError if they do not agree);
        False always loops.
    name : str, optional
        System name.

    Attributes
    ----------
    nodes : list
        Node labels.
    n, m, nlinks : int
    link_src, link_dst : ndarray of int
        Node indices of each link's sender and receiver.
    link_gains : ndarray, shape (nlinks, m, m)
    link_delays : ndarray, shape (nlinks,)
        Constant delays; a timed link's bound.
    link_timing : tuple or None
        Per link its `TimedChannel` or None (constant); None when every
        delay is constant.
    output_labels, state_labels : list of str
        Labels of the network system (outputs ``x1``, ``x2``, ... for the
        default node model; ``x1[0]``, ... for m > 1).

    Notes
    -----
    Channels are one per delayed link and signal component: z = the
    sender's output y_j, and w enters node i's coupling term
    ``K_ji (w - y_i)``; zero-delay links are direct connections.  A
    sender's signal is therefore stored once per outgoing delayed link by
    the simulator's history.  Node models with direct feedthrough from the
    coupling input to the exchanged output are refused (the coupling would
    be an algebraic loop).  Leader functions are evaluated at ``t - T_0i``
    for every distinct leader delay at every stage (a Python loop over the
    distinct delays, not over followers).  The network object holds
    validated copies; it never changes the user's systems.
    """

    def __init__(self, graph: Any, node_model: Any = None, *,
                 gain: ArrayLike = 1.0, gain_factor: ArrayLike | None = None,
                 delays: ArrayLike | None = None, leaders: Any = None,
                 scale: Any = None, symmetric: bool | None = None,
                 directed: bool | None = None, nodes: Any = None,
                 m: int | None = None, dt: float | bool | None = None,
                 vectorised: bool | None = None, name: str = "network"):
        links = _parse_links(graph, nodes, directed)
        self._labels, self._index = links.labels, links.index
        self.directed = links.directed
        self.link_src, self.link_dst = links.src, links.dst
        L = links.src.size

        # -- time base and node models --
        if vectorised not in (None, True, False):
            raise TypeError(f"vectorised must be None, True or False; got "
                            f"{vectorised!r}")
        self._vectorised_flag = vectorised
        models = _parse_models(node_model, self._labels, self._index)
        self.dt = dt = _time_base(models, node_model is not None, dt)
        self._discrete = dt is not None

        # -- signal dimension --
        if node_model is not None:
            ms = {mdl.ninputs for mdl in models.values()}
            m_model = ms.pop()
            if ms:
                raise ValueError("node models must all have the same number "
                                 "m of inputs (coupling) and outputs")
            if m is not None and m != m_model:
                raise ValueError(f"m={m} but the node model has {m_model} "
                                 "inputs")
            m = m_model
        if m is None:
            m = _infer_m(gain if gain_factor is None else gain_factor,
                         gain_factor is not None)
        self.m = m = _positive_int(m, "m")
        if node_model is None:
            mdl = _default_node(m, dt)
            models = {None: mdl}
            self._default = True
        else:
            self._default = False
        self._models = models
        self._groups_spec = _group_nodes(models, self._labels)
        for mdl in {id(v): v for v in models.values()}.values():
            _check_node_model(mdl, m)

        # -- gains and delays --
        self.link_gains = _parse_gains(gain, gain_factor, links, m)
        delays, self.link_timing = _split_link_timing(
            delays, L, "delays", self._discrete, links)
        self.link_delays = _parse_delays(delays, L, "delays", self._discrete,
                                         links)
        self._leaders = _parse_leaders(leaders, self._index, m, dt)
        self._leader_objects = leaders
        self.node_scale, self.link_gains = _apply_scale(
            scale, links, self.link_gains, self._leaders)
        if symmetric:
            _check_symmetric_claim(links, self.link_gains)
        elif symmetric not in (None, False):
            raise TypeError("symmetric must be True, False or None")
        for arr in (self.link_src, self.link_dst, self.link_gains,
                    self.link_delays):
            arr.setflags(write=False)
        self.name = name
        self._cache: dict = {}

    # ------------------------------------------------------------ structure
    @property
    def nodes(self) -> list:
        """Node labels, in state order."""
        return list(self._labels)

    @property
    def n(self) -> int:
        """Number of nodes (followers)."""
        return len(self._labels)

    @property
    def nlinks(self) -> int:
        return int(self.link_src.size)

    @property
    def links(self) -> list[Link]:
        """The links as `Link` records (j, i, K_ji, T_ji), in link order."""
        lab = self._labels
        return [Link(lab[s], lab[d], self.link_gains[k].copy(),
                     float(self.link_delays[k])) for k, (s, d) in
                enumerate(zip(self.link_src.tolist(),
                              self.link_dst.tolist()))]

    @property
    def leaders(self) -> list[dict]:
        """Leader links: dicts with name, kind, followers, gains, delays."""
        return [dict(name=ls.name, kind=ls.kind,
                     followers=[self._labels[i] for i in ls.followers],
                     gains=ls.gains.copy(), delays=ls.delays.copy())
                for ls in self._leaders]

    def isdtime(self, strict: bool = False) -> bool:
        """Whether the network is discrete-time."""
        return self._discrete

    def index(self, label) -> int:
        """Position of node `label` in the state and output order."""
        try:
            return self._index[label]
        except KeyError:
            raise ValueError(f"{label!r} is not a node of the network") \
                from None

    @property
    def node_models(self) -> dict:
        """The node models: ``{label: model}`` for per-node models, or
        ``{None: model}`` when one model is shared by all nodes."""
        return dict(self._models)

    @property
    def default_nodes(self) -> bool:
        """True when the nodes are the paper's integrators (no node model
        was given)."""
        return bool(self._default)

    def _node_model(self, k):
        return self._models[None] if None in self._models else \
            self._models[self._labels[k]]

    def _sys_name(self, k):
        return f"node{self._labels[k]}"

    @property
    def output_labels(self) -> list[str]:
        if None in self._models:
            # one shared model: its outputs' parts once, one pass over the
            # nodes (a large network's 10^5 names)
            parts = [o.partition("[") for o in
                     self._models[None].output_labels]
            return [f"{base}{lab}{br}{rest}" for lab in self._labels
                    for base, br, rest in parts]
        out = []
        for k, lab in enumerate(self._labels):
            mdl = self._node_model(k)
            for o in mdl.output_labels:
                base, br, rest = o.partition("[")
                out.append(f"{base}{lab}{br}{rest}")
        return out

    @property
    def state_labels(self) -> list[str]:
        dl = ct.config.defaults["iosys.state_name_delim"]
        if None in self._models:
            # (as output_labels; the node names as `_sys_name`'s)
            states = self._models[None].state_labels
            out = [f"node{lab}{dl}{s}" for lab in self._labels
                   for s in states]
        else:
            out = []
            for k in range(self.n):
                nm = self._sys_name(k)
                out.extend(f"{nm}{dl}{s}" for s in
                           self._node_model(k).state_labels)
        for ls in self._leaders:
            if ls.kind == "sys":
                out.extend(f"{ls.name}{dl}{s}" for s in ls.sys.state_labels)
        return out

    @property
    def nstates(self) -> int:
        return self._node_states() + sum(ls.sys.nstates for ls in
                                         self._leaders if ls.kind == "sys")

    def _node_states(self) -> int:
        """The nodes' states (all nodes, the leader systems' apart)."""
        if None in self._models:
            return self.n * self._models[None].nstates
        return sum(self._node_model(k).nstates for k in range(self.n))

    def __repr__(self) -> str:
        T = self.link_delays
        dl = (f"delays in [{T.min():g}, {T.max():g}]" if T.size else
              "no links")
        if self.link_timing is not None:
            kinds = sorted({tc.law.kind for tc in self.link_timing
                            if tc is not None})
            dl += f" ({', '.join(kinds)}: bounds)"

        kind = f"discrete (dt={self.dt})" if self._discrete else "continuous"
        return (f"<Network {self.name}: {self.n} nodes, {self.nlinks} links "
                f"({'directed' if self.directed else 'two-way'}), m={self.m},"
                f" {dl}, {len(self._leaders)} leaders, {kind}>")

    def check_structure(self):
        """The structure report of `wavecontrol.check_structure`."""
        return _check_structure(self)

    # ---------------------------------------------------------- build paths
    def system(self, path: str = "auto") -> DelaySystem:
        """The network as a `DelaySystem`.

        Parameters
        ----------
        path : {'auto', 'block', 'vectorised'}
            'auto' uses the block diagram for networks of at most
            `BLOCK_DIAGRAM_MAX_NODES` nodes, the vectorised core above.
        """
        if path == "auto":
            path = "block" if self.n <= BLOCK_DIAGRAM_MAX_NODES else \
                "vectorised"
        if path == "block":
            return self.block_diagram()
        if path in ("vectorised", "vectorized"):
            return self.vectorised()
        raise ValueError(f"path must be 'auto', 'block' or 'vectorised'; got "
                         f"{path!r}")

    def block_diagram(self) -> DelaySystem:
        """Path (a): python-control blocks joined by `wavecontrol.interconnect`.

        One block per node (``node<label>``), one static coupling block per
        node (``c<label>``, output ``sum K_ji (w_ji - y_i)`` plus leader
        terms), one `delay` block per delayed link (``d<j>_<i>``), and per
        leader either a source block (constant / function leaders, output
        ``x0(t - T_0i)`` for each distinct T_0i) or the leader system with
        delay blocks.

        Notes
        -----
        Readable and inspectable, but each evaluation loops over all
        blocks: use `vectorised` for more than a few dozen nodes.
        """
        if "block" not in self._cache:
            self._cache["block"] = _block_diagram(self)
        return self._cache["block"]

    def vectorised(self) -> DelaySystem:
        """Path (b): one `control.nlsys` core evaluating all nodes at once.

        The coupling is a scipy.sparse matrix acting on the stacked delayed
        channel values and on the stacked node outputs; the node dynamics
        are evaluated on arrays of shape (nstates, n) (see the `vectorised`
        argument of `Network`); the channel entries z are a selection of
        the stacked outputs.

        Notes
        -----
        States and outputs are ordered and labelled as in `block_diagram`,
        so the two give the same trajectories.  The delay channels are
        ordered by sending node (one sender's links in link order, each
        link's m components together), then the delayed system-leader
        links: the channels that read one sender's history are neighbours,
        so that a read of all channels walks the history's storage forward
        (see `wavecontrol.sim.history`).  The core's parameters are
        closed over (its `params` is empty).
        """
        if "vec" not in self._cache:
            self._cache["vec"], self._cache["vec_info"] = \
                _vectorised_core(self)
        return self._cache["vec"]

    # ------------------------------------------------------------- simulate
    def _full_state(self, v, what):
        """Node-wise state spec -> full state vector (or pass through)."""
        N = self.nstates
        nxn = self._node_states()
        lead = [ls.x0 for ls in self._leaders if ls.kind == "sys"]
        if isinstance(v, Mapping):
            missing = [lab for lab in self._labels if lab not in v]
            extra = [k for k in v if k not in self._index]
            if extra:
                raise ValueError(f"{what} names unknown nodes {extra[:5]}")
            if missing:
                raise ValueError(f"{what} has no value for nodes "
                                 f"{missing[:5]}")
            parts = []
            for k, lab in enumerate(self._labels):
                nx = self._node_model(k).nstates
                a = _real_values(v[lab], f"{what}[{lab!r}]")
                if a.size == 1:
                    a = np.full(nx, a[0])
                if a.size != nx:
                    raise ValueError(f"{what}[{lab!r}] has {a.size} values; "
                                     f"the node has {nx} states")
                parts.append(a)
            return np.concatenate(parts + lead)
        a = _real_values(v, what, keep_shape=True)
        if a.ndim == 0:
            return a
        a = a.reshape(-1)
        if a.size == N:
            return a
        if a.size == nxn and lead:
            return np.concatenate([a] + lead)
        raise ValueError(f"{what} has {a.size} values; the network has {N} "
                         f"states ({nxn} in the nodes"
                         + (f", {N - nxn} in leader systems)" if lead else ")")
                         + ": give a scalar, one value per state, or a dict "
                         "{node: state}")

    def simulate(self, timepts=None, initial_state=None, history=None, *,
                 path: str = "auto", **kwargs) -> ct.TimeResponseData:
        """Time response of the network (`wavecontrol.simulate`).

        Parameters
        ----------
        timepts : array_like
            Output times (discrete time: spaced by dt).
        initial_state : scalar, array_like or dict, optional
            x(t0): a scalar, one value per state (node-major; leader
            system states last, which may be omitted to use their
            `Leader.initial_state`), or ``{label: state}``.
        history : scalar, array_like, dict or callable, optional
            The states for t <= t0 (as `wavecontrol.simulate`; a dict or a
            node-only vector is expanded as for `initial_state`).  Default:
            held at `initial_state`, so every link's delayed signal is the
            sender's initial output before t0.
        path : {'auto', 'block', 'vectorised'}
            Which build path to simulate (see `system`).
        **kwargs
            Passed to `wavecontrol.simulate` (rtol, atol, max_step,
            fixed_step, channel_history, ...).  `inputs` is refused: a
            network has no external inputs (leaders are part of it).

        Returns
        -------
        control.TimeResponseData
            Outputs labelled per node (``x1``, ``x2``, ... by default).
        """
        if "inputs" in kwargs or "U" in kwargs or "u" in kwargs:
            raise TypeError("Network.simulate takes no inputs: the network "
                            "has no external inputs; drive it with a Leader")
        # python-control's aliases (T, X0, ...) before the states are
        # expanded, so that X0={node: state} is expanded as initial_state
        named = resolve_aliases(
            "Network.simulate", dict(timepts=timepts,
                                     initial_state=initial_state),
            dict(timepts=None, initial_state=None),
            {k: kwargs.pop(k) for k in _STATE_ALIASES if k in kwargs})
        timepts, initial_state = named["timepts"], named["initial_state"]
        if timepts is None:
            raise TypeError("Network.simulate: timepts (the output times) "
                            "is missing")
        sys, initial_state, history = self.__delay_system__(
            initial_state, history, path=path)
        return _simulate(sys, timepts, 0, initial_state, history, **kwargs)

    def __delay_system__(self, initial_state=None, history=None, *,
                         path: str = "auto"):
        """The network as `wavecontrol.simulate` takes it: ``(system,
        initial_state, history)``, the states expanded as `simulate`
        documents (dicts, node-only vectors, the leaders' initial states).
        `wavecontrol.simulate(net, ...)` calls this, so its result is that
        of ``net.simulate(...)``."""
        return (self.system(path),) + self._expanded(initial_state, history)

    def _expanded(self, initial_state, history):
        """(initial_state, history) as full state vectors (see
        `__delay_system__`)."""
        if initial_state is not None:
            initial_state = self._full_state(initial_state, "initial_state")
        if history is not None and not callable(history):
            history = self._full_state(history, "history")
        if initial_state is None and history is None:
            lead = [ls.x0 for ls in self._leaders if ls.kind == "sys"]
            if lead:
                nxn = self.nstates - sum(v.size for v in lead)
                initial_state = np.concatenate([np.zeros(nxn)] + lead)
        return initial_state, history


# --------------------------------------------------------------------------
# factory
# --------------------------------------------------------------------------
def consensus_network(graph: Any, gain: ArrayLike = 1.0,
                      delays: ArrayLike | None = None, leader: Any = None,
                      dt: float | bool | None = None, *, followers: Any = None,
                      leader_gain: ArrayLike = 1.0,
                      leader_delays: ArrayLike = 0.0,
                      gain_factor: ArrayLike | None = None,
                      scale: Any = "auto", m: int | None = None,
                      directed: bool | None = None, nodes: Any = None,
                      symmetric: bool | None = None,
                      name: str = "consensus") -> Network:
    """The paper's linear consensus protocol on a graph.

    Continuous time (eq. linear_schooling_delayed, with leaders eq.
    linear_schooling_leader_delayed)::

        x_i' = sum_j K_ji (x_j(t - T_ji) - x_i) + gamma_i K_0i (x0(t - T_0i) - x_i)

    Discrete time (`dt` given; eq. discrete_schooling_delayed)::

        x_i(t+1) = x_i(t) + 1/k_i (sum_j (x_j(t - T_ji) - x_i(t))
                                   + gamma_i (x0 - x_i(t))),
        k_i = 1 + n_i + gamma_i.

    Parameters
    ----------
    graph : graph, edge list or (E, 2) array
        As for `Network` (undirected edges give two-way links).
    gain : float, (m, m) array or dict, optional
        K_ji (default 1; in discrete time multiplied by 1/k_i).
    delays : float, dict, array_like or tuple, optional
        T_ji, as for `Network` (e.g. ``("uniform", 0.3, 0.7, seed)``).
    leader : Leader, list of Leader, float, array, callable or system
        A leader; a bare signal is linked to `followers` with
        `leader_gain` and `leader_delays`.
    dt : float or True, optional
        Discrete time with integer sample delays.
    followers : sequence, optional
        Followers of a bare-signal leader (default: the first node).
    leader_gain, leader_delays : optional
        K_0i and T_0i of a bare-signal leader.
    gain_factor : optional
        G with K = G G^T instead of `gain`.
    scale : 'auto', None, 'average', dict or array_like
        Per-node division of incoming gains (see `Network`); 'auto' is
        'average' in discrete time and None in continuous time.
    m, directed, nodes, symmetric, name :
        As for `Network`.

    Returns
    -------
    Network
        With the integrator node model (``x' = u`` or ``x(t+1) = x + u``).

    Notes
    -----
    Only the paper's linear protocol; build other agents with `Network` and
    a node model.
    """
    if scale == "auto":
        scale = "average" if dt is not None else None
    leaders = None
    if leader is not None:
        if isinstance(leader, Leader):
            leaders = [leader]
        elif isinstance(leader, (list, tuple)) and leader and all(
                isinstance(v, Leader) for v in leader):
            leaders = list(leader)
        else:
            if followers is None:
                labels, _, _, _ = _parse_graph(graph, nodes, directed)
                followers = [labels[0]]
            leaders = [Leader(leader, followers, gain=leader_gain,
                              delays=leader_delays)]
    elif followers is not None:
        raise ValueError("followers given without a leader")
    return Network(graph, None, gain=gain, gain_factor=gain_factor,
                   delays=delays, leaders=leaders, scale=scale,
                   symmetric=symmetric, directed=directed, nodes=nodes, m=m,
                   dt=dt, name=name)


#: python-control's aliases that Network.simulate resolves itself
_STATE_ALIASES = ("T", "X0", "x0")


def _real_values(v, what, keep_shape=False):
    """`v` as a float array, or an error naming `what` and what it takes."""
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be real numbers (a scalar, one value "
                        f"per state, or a dict {{node: state}}); got "
                        f"{v!r:.80}") from None
    return a if keep_shape else a.reshape(-1)
