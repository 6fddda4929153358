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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Mapping, Sequence

import numpy as np
import scipy.sparse as sp
import control as ct

from ..core.delaysys import (CHANNEL_IN, CHANNEL_OUT, DelaySystem, _as_iosystem,
                       _channel_labels, delay, interconnect, set_labels)
from ..sim.simulate import simulate as _simulate

__all__ = ["Network", "Leader", "Link", "consensus_network", "random_delays",
           "chain_graph", "ring_graph", "lattice_graph"]

#: Networks with at most this many nodes use the block-diagram path when
#: ``path='auto'``; larger ones the vectorised core.
BLOCK_DIAGRAM_MAX_NODES = 20


# --------------------------------------------------------------------------
# small public helpers
# --------------------------------------------------------------------------
def chain_graph(n: int, start: int = 1) -> np.ndarray:
    """Edges of the chain start - start+1 - ... as an (n-1, 2) int array.

    Pass it with ``directed=False`` (the default for edge lists) for the
    paper's two-way chain, ``directed=True`` for a one-way chain.
    """
    n = _positive_int(n, "n")
    a = np.arange(start, start + n - 1)
    return np.column_stack([a, a + 1])


def ring_graph(n: int, start: int = 1) -> np.ndarray:
    """Edges of the ring start -> start+1 -> ... -> start+n-1 -> start.

    An (n, 2) int array; with ``directed=True`` it is the unidirectional
    closed ring of Theorems 2-4, otherwise a two-way ring.
    """
    n = _positive_int(n, "n")
    if n < 3:
        raise ValueError(f"a ring needs n >= 3 nodes; got {n}")
    a = np.arange(n)
    return np.column_stack([a, (a + 1) % n]) + start


def lattice_graph(rows: int, cols: int, periodic: bool = False,
                  start: int = 1) -> np.ndarray:
    """Edges of a rows x cols 2-D lattice (4-neighbour), labels row-major.

    Node (r, c) has label ``start + r * cols + c``; `periodic` closes the
    lattice into a torus.  Returns an (E, 2) int array of undirected edges.
    """
    rows, cols = _positive_int(rows, "rows"), _positive_int(cols, "cols")
    idx = np.arange(rows * cols).reshape(rows, cols)
    if periodic:
        if rows < 3 or cols < 3:
            raise ValueError("a periodic lattice needs rows, cols >= 3")
        right = np.column_stack([idx.ravel(), np.roll(idx, -1, 1).ravel()])
        down = np.column_stack([idx.ravel(), np.roll(idx, -1, 0).ravel()])
    else:
        right = np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()])
        down = np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()])
    return np.vstack([right, down]) + start


def random_delays(links, mean: float = 0.5, spread: float = 0.2,
                  seed: int | None = 0, dt=None) -> dict:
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
    rng = np.random.default_rng(seed)
    if dt is not None:
        a, b = math.ceil(lo), math.floor(hi)
        if b < a:
            raise ValueError(f"random_delays: no whole number of samples in "
                             f"[{lo:g}, {hi:g}]")
        vals = rng.integers(a, b + 1, size=len(links)).astype(float)
    else:
        vals = rng.uniform(lo, hi, size=len(links))
    return dict(zip(links, vals.tolist()))


def _positive_int(v, what):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise ValueError(f"{what} must be a positive integer; got {v!r}")
    return int(v)


# --------------------------------------------------------------------------
# data types
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Link:
    """A directed link j -> i: node i receives ``K (x_j(t - delay) - x_i)``."""
    src: Hashable
    dst: Hashable
    gain: np.ndarray
    delay: float

    def __repr__(self) -> str:
        g = self.gain
        gs = f"{g[0, 0]:g}" if g.size == 1 else f"{g.tolist()}"
        return f"Link({self.src!r} -> {self.dst!r}, K={gs}, T={self.delay:g})"


@dataclass(eq=False)
class Leader:
    """A leader x0 linked to chosen followers.

    Parameters
    ----------
    signal : float, array_like, callable or python-control system
        A constant x0 (scalar or m values), a function of time ``x0(t)``
        returning m values (it is evaluated at ``t - T_0i``, also before
        the start), or a python-control system with no inputs and m
        outputs whose states join the network's (after the nodes').
    followers : sequence of node labels or dict
        The followers i with gamma_i = 1; a dict ``{i: K_0i}`` gives each
        its own gain.
    gain : float or (m, m) array, optional
        K_0i for the followers not given a gain in a dict (default 1).
    delays : float, dict or tuple, optional
        T_0i: a scalar, ``{i: T_0i}``, or ``("uniform", low, high, seed)``
        (default 0: no delay).
    name : str, optional
        Used in block names and messages (default ``"x0"``).
    initial_state : array_like, optional
        For a system leader: its state at t0 (default 0), used when the
        network's `simulate` is given the node states only.
    """
    signal: Any
    followers: Any
    gain: Any = 1.0
    delays: Any = 0.0
    name: str = "x0"
    initial_state: Any = None


@dataclass(eq=False)
class _LeaderSpec:
    """A validated leader (internal)."""
    name: str
    kind: str                       # 'const' | 'func' | 'sys'
    fn: Callable | None             # x0(t) -> (m,) for const/func
    sys: Any                        # python-control system for 'sys'
    followers: np.ndarray           # node indices
    gains: np.ndarray               # (k, m, m)
    delays: np.ndarray              # (k,)
    x0: np.ndarray                  # initial state of a system leader


# --------------------------------------------------------------------------
# parsing helpers
# --------------------------------------------------------------------------
def _parse_graph(graph, nodes, directed):
    """Return (labels list, src idx, dst idx, directed flag)."""
    if hasattr(graph, "nodes") and hasattr(graph, "edges"):
        g_dir = graph.is_directed() if hasattr(graph, "is_directed") \
            else None
        if directed is not None and g_dir is not None and directed != g_dir:
            raise ValueError(
                f"directed={directed} contradicts the graph, which is "
                f"{'directed' if g_dir else 'undirected'}: drop the "
                "argument or convert the graph")
        directed = bool(g_dir if g_dir is not None else directed)
        labels = list(graph.nodes) if nodes is None else list(nodes)
        edges = [tuple(e)[:2] for e in graph.edges]
        if nodes is not None:
            extra = set(graph.nodes) - set(labels)
            if extra:
                raise ValueError(f"graph nodes {sorted(map(str, extra))[:5]} "
                                 "are missing from `nodes`")
    else:
        directed = bool(directed)
        if isinstance(graph, np.ndarray):
            arr = graph
        else:
            try:
                edges_l = list(graph)
            except TypeError:
                raise TypeError(
                    "graph must be a networkx-like graph (with .nodes and "
                    "and .edges) or a list of (j, i) pairs; got "
                    f"{type(graph).__name__}") from None
            arr = None
            if edges_l and all(isinstance(e, (tuple, list, np.ndarray))
                               and len(e) == 2 for e in edges_l):
                if all(isinstance(v, (int, np.integer)) for e in edges_l
                       for v in e):
                    arr = np.array(edges_l, dtype=np.int64).reshape(-1, 2)
            elif edges_l:
                bad = next(e for e in edges_l if not (
                    isinstance(e, (tuple, list, np.ndarray)) and len(e) == 2))
                raise ValueError(f"edge {bad!r} is not a (j, i) pair")
            if arr is None:
                edges = [tuple(e) for e in edges_l]
        if arr is not None:
            arr = np.asarray(arr)
            if arr.ndim != 2 or arr.shape[1] != 2:
                raise ValueError("an edge array must have shape (E, 2); got "
                                 f"{arr.shape}")
            if arr.dtype.kind not in "iu":
                raise TypeError("an edge array must hold integer labels; "
                                "give a list of pairs for other labels")
            if nodes is None:
                labels_arr = np.unique(arr)
            else:
                labels_arr = np.asarray(list(nodes))
                if labels_arr.dtype.kind not in "iu":
                    raise ValueError("nodes must be integers for an integer "
                                     "edge array")
            order = np.argsort(labels_arr, kind="stable")
            srt = labels_arr[order]
            if np.any(np.diff(srt) == 0):
                raise ValueError("node labels must be unique")
            pos = np.searchsorted(srt, arr)
            pos = np.clip(pos, 0, srt.size - 1)
            ok = srt[pos] == arr
            if not np.all(ok):
                bad = arr[~ok.all(axis=1)][0]
                raise ValueError(f"edge {tuple(bad.tolist())} names a node "
                                 "not in `nodes`")
            idx = order[pos]
            src, dst = idx[:, 0], idx[:, 1]
            labels = [int(v) for v in labels_arr.tolist()]
            return labels, src.astype(np.int64), dst.astype(np.int64), \
                directed
        labels = None if nodes is None else list(nodes)
        if labels is None:
            labels, seen = [], set()
            for e in edges:
                for v in e:
                    if v not in seen:
                        seen.add(v)
                        labels.append(v)
    if not labels:
        raise ValueError("the network has no nodes")
    index = {}
    for k, v in enumerate(labels):
        if v in index:
            raise ValueError(f"node label {v!r} appears twice")
        index[v] = k
    try:
        src = np.fromiter((index[e[0]] for e in edges), np.int64,
                          len(edges))
        dst = np.fromiter((index[e[1]] for e in edges), np.int64,
                          len(edges))
    except KeyError as exc:
        raise ValueError(f"an edge names node {exc.args[0]!r}, which is not "
                         "in `nodes`") from None
    return labels, src, dst, directed


def _as_gain(v, m, where):
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        a = a * np.eye(m)
    if a.shape != (m, m):
        raise ValueError(f"{where}: gain must be a scalar or an ({m}, {m}) "
                         f"matrix (m = {m} exchanged signals); got shape "
                         f"{a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{where}: gain must be finite; got {a.tolist()}")
    return a


def _is_spd(K, tol=1e-12):
    if not np.allclose(K, K.T, rtol=1e-12, atol=1e-14):
        return False
    return bool(np.linalg.eigvalsh((K + K.T) / 2).min()
                > tol * max(1.0, np.abs(K).max()))


# --------------------------------------------------------------------------
# vectorised node evaluation
# --------------------------------------------------------------------------
class _NodeGroup:
    """Nodes sharing one model, evaluated together on (nx, k) arrays."""

    def __init__(self, model, nodes, m, vectorised, where):
        self.model = model
        self.nodes = np.asarray(nodes, dtype=np.int64)
        self.nx = model.nstates
        self.m = m
        self.kind = "loop"
        if isinstance(model, ct.StateSpace):
            A, B, C, D = (np.asarray(M, dtype=float) for M in
                          (model.A, model.B, model.C, model.D))
            self.A, self.B, self.C = A, B, C
            self.kind = "ss"
            self.identity_out = (C.shape == (self.nx, self.nx)
                                 and np.array_equal(C, np.eye(self.nx)))
            return
        self.identity_out = False
        self.params = dict(model.params)
        f, h = model.updfcn, model.outfcn
        self.f, self.h = f, h
        if vectorised is False:
            return
        ok, why = self._check_broadcast()
        if ok:
            self.kind = "vec"
        elif vectorised is True:
            raise ValueError(f"{where}: vectorised=True but the node model's "
                             f"functions do not broadcast over nodes ({why}); "
                             "make updfcn/outfcn accept states of shape "
                             "(nstates, n) and inputs (m, n), or pass "
                             "vectorised=None to fall back to a loop")

    def _check_broadcast(self):
        rng = np.random.default_rng(2024)
        k = max(self.nx, self.m) + 2
        X = rng.standard_normal((self.nx, k))
        U = rng.standard_normal((self.m, k))
        t = float(rng.uniform(0.1, 1.0))
        try:
            F = np.asarray(self.f(t, X, U, self.params), dtype=float)
            H = np.asarray(self._h(t, X, np.zeros_like(U)), dtype=float)
            if F.size != self.nx * k or H.size != self.m * k:
                return False, "wrong output size on stacked arrays"
            F = F.reshape(self.nx, k)
            H = H.reshape(self.m, k)
            Fr = np.column_stack([np.asarray(self.f(t, X[:, c], U[:, c],
                                                    self.params),
                                             dtype=float).reshape(-1)
                                  for c in range(k)])
            Hr = np.column_stack([np.asarray(
                self._h(t, X[:, c], np.zeros(self.m)),
                dtype=float).reshape(-1) for c in range(k)])
        except Exception as exc:        # any failure: not vectorisable
            return False, f"{type(exc).__name__}: {exc}"
        if not (np.allclose(F, Fr, rtol=1e-12, atol=1e-14)
                and np.allclose(H, Hr, rtol=1e-12, atol=1e-14)):
            return False, "stacked evaluation differs from per-node values"
        return True, ""

    def _h(self, t, x, u):
        if self.h is None:
            return x[:self.m]
        return self.h(t, x, u, self.params)

    def update(self, t, X, U):
        """X (nx, k), U (m, k) -> (nx, k)."""
        if self.kind == "ss":
            return self.A @ X + self.B @ U
        if self.kind == "vec":
            return np.asarray(self.f(t, X, U, self.params),
                              dtype=float).reshape(self.nx, -1)
        out = np.empty_like(X)
        for c in range(X.shape[1]):
            out[:, c] = np.asarray(self.f(t, X[:, c], U[:, c], self.params),
                                   dtype=float).reshape(-1)
        return out

    def output(self, t, X):
        """X (nx, k) -> (m, k) (no feedthrough: the input is not needed)."""
        if self.kind == "ss":
            return X if self.identity_out else self.C @ X
        k = X.shape[1]
        if self.kind == "vec":
            return np.asarray(self._h(t, X, np.zeros((self.m, k))),
                              dtype=float).reshape(self.m, -1)
        out = np.empty((self.m, k))
        z = np.zeros(self.m)
        for c in range(k):
            out[:, c] = np.asarray(self._h(t, X[:, c], z),
                                   dtype=float).reshape(-1)
        return out


def _wrap_nlsys(model, name, dt, inputs, outputs):
    """A copy of `model` with generic signal names whose callbacks close over
    (a copy of) its parameters, so that interconnect's flat params merge
    cannot overwrite them."""
    if isinstance(model, ct.StateSpace) and model.ninputs == 0:
        A, C = np.asarray(model.A, float), np.asarray(model.C, float)
        kw = dict(inputs=inputs, outputs=outputs, name=name, dt=dt,
                  states=model.state_labels)
        return ct.nlsys(lambda t, x, u, p: A @ x, lambda t, x, u, p: C @ x,
                        **kw)
    if isinstance(model, ct.StateSpace):
        return ct.ss(model.A, model.B, model.C, model.D,
                     states=model.state_labels, inputs=inputs,
                     outputs=outputs, name=name, dt=dt)
    p = dict(model.params)
    f, h = model.updfcn, model.outfcn
    nyo = model.noutputs
    upd = None if f is None else (lambda t, x, u, params: f(t, x, u, p))
    if h is None:
        out = (lambda t, x, u, params: x[:nyo])
    else:
        out = (lambda t, x, u, params: h(t, x, u, p))
    kw = dict(inputs=inputs, outputs=outputs, name=name, dt=dt)
    if model.nstates:
        kw["states"] = model.state_labels
    return ct.nlsys(upd, out, **kw)


# --------------------------------------------------------------------------
# Network
# --------------------------------------------------------------------------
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
        time.  Default 0 (no delay: direct connections).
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

    def __init__(self, graph, node_model=None, *, gain=1.0, gain_factor=None,
                 delays=None, leaders=None, scale=None, symmetric=None,
                 directed=None, nodes=None, m=None, dt=None,
                 vectorised=None, name: str = "network"):
        labels, src, dst, directed = _parse_graph(graph, nodes, directed)
        n = len(labels)
        self._labels = labels
        self._index = {v: k for k, v in enumerate(labels)}
        self.directed = directed
        if not directed:
            s2 = np.empty(2 * src.size, np.int64)
            d2 = np.empty(2 * src.size, np.int64)
            s2[0::2], s2[1::2] = src, dst
            d2[0::2], d2[1::2] = dst, src
            src, dst = s2, d2
        if np.any(src == dst):
            k = int(np.flatnonzero(src == dst)[0])
            raise ValueError(f"self-loop {labels[src[k]]!r} -> "
                             f"{labels[dst[k]]!r}: a node does not link to "
                             "itself; remove the edge")
        key = src * n + dst
        uniq, first, counts = np.unique(key, return_index=True,
                                        return_counts=True)
        if np.any(counts > 1):
            k = int(uniq[counts > 1][0])
            raise ValueError(f"link {labels[k // n]!r} -> {labels[k % n]!r} "
                             "is given twice (an undirected edge already "
                             "makes both directions); remove the duplicate")
        self.link_src, self.link_dst = src, dst
        self._key_sorted, self._key_order = uniq, np.argsort(key,
                                                             kind="stable")
        L = src.size

        # -- time base and node models --
        if vectorised not in (None, True, False):
            raise TypeError(f"vectorised must be None, True or False; got "
                            f"{vectorised!r}")
        self._vectorised_flag = vectorised
        models = self._parse_models(node_model, n)
        dts = {self._dt_key(mdl.dt) for mdl in models.values()} \
            if node_model is not None else set()
        if dt is not None and not (dt is True or (np.isscalar(dt)
                                                  and dt > 0)):
            raise ValueError(f"dt must be a sampling time > 0 or True; got "
                             f"{dt!r}")
        if node_model is not None:
            if len(dts) > 1:
                raise ValueError("node models mix continuous and discrete "
                                 f"time ({dts}); give them one time base")
            mdt = next(iter(dts))
            if dt is None:
                dt = None if mdt == 0 else mdt
            elif self._dt_key(dt) != mdt:
                raise ValueError(f"dt={dt!r} but the node model has dt="
                                 f"{mdt!r}: make them agree")
        self.dt = dt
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
            m = self._infer_m(gain if gain_factor is None else gain_factor,
                              gain_factor is not None)
        self.m = m = _positive_int(m, "m")
        if node_model is None:
            mdl = self._default_node(m, dt)
            models = {None: mdl}
            self._default = True
        else:
            self._default = False
        self._models = models
        self._groups_spec = self._group_nodes(models, n)
        for mdl in {id(v): v for v in models.values()}.values():
            self._check_node_model(mdl, m)

        # -- gains and delays --
        self.link_gains = self._parse_gains(gain, gain_factor, L)
        self.link_delays = self._parse_delays(delays, L, "delays")
        self._leaders = self._parse_leaders(leaders)
        self.node_scale = None
        self._apply_scale(scale)
        if symmetric:
            self._check_symmetric_claim()
        elif symmetric not in (None, False):
            raise TypeError("symmetric must be True, False or None")
        for arr in (self.link_src, self.link_dst, self.link_gains,
                    self.link_delays):
            arr.setflags(write=False)
        self.name = name
        self._cache: dict = {}

    # ---------------------------------------------------------------- parse
    @staticmethod
    def _dt_key(dt):
        if dt is None or dt is False or dt == 0:
            return 0
        return dt

    def _parse_models(self, node_model, n):
        if node_model is None:
            return {}
        if isinstance(node_model, Mapping):
            missing = [v for v in self._labels if v not in node_model]
            extra = [k for k in node_model if k not in self._index]
            if extra:
                raise ValueError(f"node_model names unknown nodes {extra[:5]}")
            if missing:
                raise ValueError(f"node_model has no system for nodes "
                                 f"{missing[:5]}: give one per node or one "
                                 "shared system")
            return {k: self._as_node(v, k) for k, v in node_model.items()}
        return {None: self._as_node(node_model, None)}

    @staticmethod
    def _as_node(sys, label):
        where = "node model" + ("" if label is None else f" of {label!r}")
        if isinstance(sys, DelaySystem):
            raise TypeError(f"{where} is a DelaySystem: node models must be "
                            "delay-free python-control systems; put delays "
                            "on the links")
        return _as_iosystem(sys, where)

    def _group_nodes(self, models, n):
        if None in models:
            return [(models[None], np.arange(n))]
        groups: dict[int, list] = {}
        objs = {}
        for k, lab in enumerate(self._labels):
            mdl = models[lab]
            groups.setdefault(id(mdl), []).append(k)
            objs[id(mdl)] = mdl
        return [(objs[g], np.array(v)) for g, v in groups.items()]

    @staticmethod
    def _infer_m(g, is_factor):
        if isinstance(g, Mapping):
            vals = list(g.values())
            g = vals[0] if vals else 1.0
        a = np.asarray(g, dtype=float) if not isinstance(g, str) else \
            np.asarray(1.0)
        if a.ndim == 2 and (is_factor or a.shape[0] == a.shape[1]):
            return a.shape[0]
        if a.ndim == 3:
            return a.shape[1]
        return 1

    @staticmethod
    def _default_node(m, dt):
        st = ["x"] if m == 1 else [f"x[{c}]" for c in range(m)]
        A = np.eye(m) if dt is not None else np.zeros((m, m))
        kw = {} if dt is None else {"dt": dt}
        return ct.ss(A, np.eye(m), np.eye(m), np.zeros((m, m)), states=st,
                     inputs=["u"] if m == 1 else m, outputs=st,
                     name="agent", **kw)

    def _check_node_model(self, mdl, m):
        if mdl.ninputs != m or mdl.noutputs != m:
            raise ValueError(
                f"node model '{mdl.name}' has {mdl.ninputs} inputs and "
                f"{mdl.noutputs} outputs; a node needs m = {m} of each (the "
                "coupling term in, the exchanged signals out)")
        if not mdl.nstates:
            raise ValueError(f"node model '{mdl.name}' has no states")
        if isinstance(mdl, ct.StateSpace):
            fed = np.any(np.asarray(mdl.D) != 0)
        else:
            rng = np.random.default_rng(7)
            x = rng.standard_normal(mdl.nstates)
            y0 = mdl._out(0.3, x, np.zeros(m))
            y1 = mdl._out(0.3, x, rng.standard_normal(m))
            fed = np.any(np.abs(y1 - y0) > 1e-12 * (1 + np.abs(y0)))
        if fed:
            raise ValueError(f"node model '{mdl.name}': its outputs depend "
                             "directly on its inputs (feedthrough); the "
                             "coupling would be an algebraic loop.  Exchange "
                             "signals that are functions of the state only")

    def _link_name(self, k):
        return (f"{self._labels[self.link_src[k]]!r} -> "
                f"{self._labels[self.link_dst[k]]!r}")

    def _link_index(self, key, what):
        try:
            j, i = key
        except (TypeError, ValueError):
            raise ValueError(f"{what}: keys must be (j, i) pairs; got "
                             f"{key!r}") from None
        if j not in self._index or i not in self._index:
            bad = j if j not in self._index else i
            raise ValueError(f"{what}: key {key!r} names node {bad!r}, which "
                             "is not in the network")
        n = len(self._labels)
        kk = self._index[j] * n + self._index[i]
        p = int(np.searchsorted(self._key_sorted, kk))
        if p >= self._key_sorted.size or self._key_sorted[p] != kk:
            raise ValueError(f"{what}: there is no link {j!r} -> {i!r} in "
                             "the network")
        return int(self._key_order[p])

    def _parse_gains(self, gain, gain_factor, L):
        if gain_factor is not None:
            if not (isinstance(gain, (int, float)) and gain == 1.0):
                raise ValueError("give either gain or gain_factor, not both")
            return self._per_link(gain_factor, L, "gain_factor",
                                  self._factor_to_gain)
        if isinstance(gain, str):
            raise ValueError(f"gain={gain!r}: give a number, a matrix or a "
                             "dict; for the per-node averaging use "
                             "scale='average'")
        return self._per_link(gain, L, "gain", _as_gain)

    def _factor_to_gain(self, G, m, where):
        Ga = np.asarray(G, dtype=float)
        if Ga.ndim == 0:
            Ga = Ga * np.eye(m)
        if Ga.ndim != 2 or Ga.shape[0] != m:
            raise ValueError(f"{where}: G must be a scalar or an ({m}, r) "
                             f"matrix; got shape {Ga.shape}")
        if not np.all(np.isfinite(Ga)):
            raise ValueError(f"{where}: G must be finite")
        return Ga @ Ga.T

    def _per_link(self, spec, L, what, conv):
        m = self.m
        out = np.empty((L, m, m))
        if isinstance(spec, Mapping):
            seen = np.zeros(L, bool)
            for key, v in spec.items():
                k = self._link_index(key, what)
                out[k] = conv(v, m, f"{what}[{key!r}]")
                seen[k] = True
            if not seen.all():
                miss = [self._link_name(k) for k in np.flatnonzero(~seen)[:5]]
                raise ValueError(f"{what}: no value for links {miss} "
                                 f"({int((~seen).sum())} missing): give one "
                                 "per directed link j -> i (both directions "
                                 "of an undirected edge) or a single value")
            return out
        try:
            a = np.asarray(spec, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"{what} must be a number, a matrix, a dict "
                            "{(j, i): value} or one value per link; got "
                            f"{spec!r}") from None
        if a.ndim in (0, 2):
            out[:] = conv(a, m, what)
            return out
        if a.shape == (L,):
            for k in range(L):
                out[k] = conv(a[k], m, f"{what} of link {self._link_name(k)}")
            return out
        if a.ndim == 3 and a.shape[0] == L:
            for k in range(L):
                out[k] = conv(a[k], m, f"{what} of link {self._link_name(k)}")
            return out
        raise ValueError(f"{what} of shape {a.shape} does not fit {L} links "
                         f"with m = {m}: give a scalar, an ({m}, {m}) "
                         f"matrix, a dict {{(j, i): value}}, or one value per "
                         "link")

    def _parse_delays(self, spec, L, what, keys=None):
        """Delays for L links (or leader links with `keys` = node labels)."""
        disc = self._discrete
        unit = "samples" if disc else "s"
        if spec is None:
            arr = np.zeros(L)
        elif isinstance(spec, tuple) and spec and isinstance(spec[0], str):
            if spec[0] != "uniform" or len(spec) not in (3, 4):
                raise ValueError(f"{what}: random delays are given as "
                                 "('uniform', low, high[, seed]); got "
                                 f"{spec!r}")
            lo, hi = float(spec[1]), float(spec[2])
            seed = spec[3] if len(spec) == 4 else None
            if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0 or hi < lo:
                raise ValueError(f"{what}: need 0 <= low <= high; got "
                                 f"low={lo}, high={hi}")
            rng = np.random.default_rng(seed)
            if disc:
                a, b = math.ceil(lo), math.floor(hi)
                if b < a:
                    raise ValueError(f"{what}: no whole number of samples in "
                                     f"[{lo:g}, {hi:g}]")
                arr = rng.integers(a, b + 1, size=L).astype(float)
            else:
                arr = rng.uniform(lo, hi, size=L)
        elif isinstance(spec, Mapping):
            arr = np.full(L, np.nan)
            for key, v in spec.items():
                if keys is None:
                    k = self._link_index(key, what)
                    nm = f"link {key[0]!r} -> {key[1]!r}"
                else:
                    if key not in keys:
                        raise ValueError(f"{what}: {key!r} is not a follower "
                                         "of this leader")
                    k = keys.index(key)
                    nm = f"follower {key!r}"
                try:
                    arr[k] = float(v)
                except (TypeError, ValueError):
                    raise TypeError(f"{what}: delay of {nm} must be a "
                                    f"number; got {v!r}") from None
                if not np.isfinite(arr[k]):
                    raise ValueError(f"{what}: delay of {nm} is {v!r}; give a "
                                     f"finite delay in {unit}")
            if np.isnan(arr).any():
                miss = np.flatnonzero(np.isnan(arr))[:5]
                names = [self._link_name(k) for k in miss] if keys is None \
                    else [keys[k] for k in miss]
                raise ValueError(f"{what}: no delay for {names} "
                                 f"({int(np.isnan(arr).sum())} missing): give "
                                 "one per directed link (both directions of "
                                 "an undirected edge), or a single value")
        else:
            try:
                arr = np.asarray(spec, dtype=float)
            except (TypeError, ValueError):
                raise TypeError(f"{what} must be a number, a dict, one value "
                                "per link or ('uniform', low, high, seed); "
                                f"got {spec!r}") from None
            if arr.ndim == 0:
                arr = np.full(L, float(arr))
            elif arr.shape != (L,):
                raise ValueError(f"{what} has shape {arr.shape}; expected one "
                                 f"value or {L} (one per link, in link order)")
            else:
                arr = arr.copy()
        bad = ~np.isfinite(arr) | (arr < 0)
        if disc:
            bad |= arr != np.round(arr)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            nm = self._link_name(k) if keys is None else \
                f"follower {keys[k]!r}"
            need = "a whole number of samples >= 0" if disc else \
                "finite and >= 0 (seconds)"
            raise ValueError(f"{what}: delay of {nm} is {arr[k]!r}; it must "
                             f"be {need}")
        return arr

    def _parse_leaders(self, leaders):
        if leaders is None:
            return []
        if isinstance(leaders, Leader):
            leaders = [leaders]
        out = []
        names = set()
        for q, ld in enumerate(leaders):
            if not isinstance(ld, Leader):
                raise TypeError(f"leaders[{q}] must be a wavecontrol Leader; "
                                f"got {type(ld).__name__}")
            if ld.name in names:
                raise ValueError(f"two leaders are named {ld.name!r}")
            names.add(ld.name)
            out.append(self._leader_spec(ld))
        return out

    def _leader_spec(self, ld):
        m = self.m
        where = f"leader {ld.name!r}"
        fol = ld.followers
        if isinstance(fol, Mapping):
            keys = list(fol.keys())
            gains = [fol[k] for k in keys]
        else:
            if isinstance(fol, (str, bytes)) or not isinstance(
                    fol, (Sequence, np.ndarray, set, frozenset)):
                fol = [fol]
            keys = list(fol)
            gains = [ld.gain] * len(keys)
        if not keys:
            raise ValueError(f"{where} has no followers")
        idx = []
        for k in keys:
            if k not in self._index:
                raise ValueError(f"{where}: follower {k!r} is not a node of "
                                 "the network")
            idx.append(self._index[k])
        if len(set(idx)) != len(idx):
            raise ValueError(f"{where}: a follower is listed twice")
        G = np.array([_as_gain(g, m, f"{where} -> {k!r}")
                      for k, g in zip(keys, gains)])
        delays = self._parse_delays(ld.delays, len(keys), f"{where} delays",
                                    keys=keys)
        sig = ld.signal
        x0 = np.empty(0)
        if isinstance(sig, (ct.InputOutputSystem)):
            if isinstance(sig, DelaySystem):
                raise TypeError(f"{where}: a leader system must be "
                                "delay-free")
            sys = _as_iosystem(sig, where)
            if sys.ninputs:
                raise ValueError(f"{where}: a leader system must have no "
                                 f"inputs; it has {sys.ninputs}")
            if sys.noutputs != m:
                raise ValueError(f"{where}: a leader system needs m = {m} "
                                 f"outputs; it has {sys.noutputs}")
            if self._dt_key(sys.dt) != self._dt_key(self.dt):
                raise ValueError(f"{where}: its dt={sys.dt!r} differs from "
                                 f"the network's dt={self.dt!r}")
            x0 = np.zeros(sys.nstates) if ld.initial_state is None else \
                np.asarray(ld.initial_state, dtype=float).reshape(-1)
            if x0.size != sys.nstates or not np.all(np.isfinite(x0)):
                raise ValueError(f"{where}: initial_state must be "
                                 f"{sys.nstates} finite values")
            return _LeaderSpec(ld.name, "sys", None, sys, np.array(idx), G,
                               delays, x0)
        if ld.initial_state is not None:
            raise ValueError(f"{where}: initial_state is only for leader "
                             "systems")
        if callable(sig):
            v = np.asarray(sig(0.0), dtype=float).reshape(-1)
            if v.size != m:
                raise ValueError(f"{where}: x0(t) returned {v.size} values; "
                                 f"the network exchanges m = {m}")
            fn = (lambda t, f=sig: np.asarray(f(t), dtype=float).reshape(-1))
            kind = "func"
        else:
            try:
                v = np.asarray(sig, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                raise TypeError(f"{where}: signal must be a number, an array, "
                                "a function of time or a python-control "
                                f"system; got {type(sig).__name__}") from None
            if v.size == 1:
                v = np.full(m, v[0])
            if v.size != m or not np.all(np.isfinite(v)):
                raise ValueError(f"{where}: a constant leader needs m = {m} "
                                 f"finite values; got {v.tolist()}")
            fn = (lambda t, c=v.copy(): c)
            kind = "const"
        return _LeaderSpec(ld.name, kind, fn, None, np.array(idx), G, delays,
                           x0)

    def _apply_scale(self, scale):
        if scale is None:
            return
        n = len(self._labels)
        gamma = np.zeros(n)
        for ls in self._leaders:
            np.add.at(gamma, ls.followers, 1.0)
        if isinstance(scale, str):
            if scale != "average":
                raise ValueError(f"scale={scale!r}: give 'average', a dict "
                                 "{node: k_i} or one k_i per node")
            nin = np.bincount(self.link_dst, minlength=n).astype(float)
            k = 1.0 + nin + gamma
        elif isinstance(scale, Mapping):
            k = np.full(n, np.nan)
            for lab, v in scale.items():
                if lab not in self._index:
                    raise ValueError(f"scale names unknown node {lab!r}")
                k[self._index[lab]] = float(v)
            if np.isnan(k).any():
                miss = [self._labels[i] for i in
                        np.flatnonzero(np.isnan(k))[:5]]
                raise ValueError(f"scale has no k_i for nodes {miss}")
        else:
            k = np.asarray(scale, dtype=float).reshape(-1)
            if k.size == 1:
                k = np.full(n, k[0])
            if k.size != n:
                raise ValueError(f"scale must have one k_i per node ({n}); "
                                 f"got {k.size}")
        bad = ~np.isfinite(k) | (k <= 0)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"scale: k_i of node {self._labels[i]!r} is "
                             f"{k[i]!r}; it must be finite and > 0")
        self.node_scale = k
        self.link_gains = self.link_gains / k[self.link_dst][:, None, None]
        for ls in self._leaders:
            ls.gains = ls.gains / k[ls.followers][:, None, None]

    def _check_symmetric_claim(self):
        src, dst = self.link_src, self.link_dst
        n = len(self._labels)
        rev = dst * n + src
        p = np.clip(np.searchsorted(self._key_sorted, rev), 0,
                    self._key_sorted.size - 1)
        has = self._key_sorted[p] == rev
        if not has.all():
            k = int(np.flatnonzero(~has)[0])
            raise ValueError(f"symmetric=True but link {self._link_name(k)} "
                             "has no reverse link; make the graph "
                             "undirected or drop symmetric=True")
        r = self._key_order[p]
        K = self.link_gains
        diff = np.abs(K - K[r]).reshape(len(K), -1).max(axis=1)
        bad = diff > 1e-12 * (1 + np.abs(K).reshape(len(K), -1).max(axis=1))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"symmetric=True but K of link "
                             f"{self._link_name(k)} differs from the reverse "
                             "link's: give K_ij = K_ji")
        for k in range(len(K)):
            if not _is_spd(K[k]):
                raise ValueError(f"symmetric=True but K of link "
                                 f"{self._link_name(k)} is not symmetric "
                                 f"positive definite: {K[k].tolist()}")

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
        return sum(self._node_model(k).nstates for k in range(self.n)) + \
            sum(ls.sys.nstates for ls in self._leaders if ls.kind == "sys")

    def __repr__(self) -> str:
        T = self.link_delays
        dl = (f"delays in [{T.min():g}, {T.max():g}]" if T.size else
              "no links")
        kind = f"discrete (dt={self.dt})" if self._discrete else "continuous"
        return (f"<Network {self.name}: {self.n} nodes, {self.nlinks} links "
                f"({'directed' if self.directed else 'two-way'}), m={self.m},"
                f" {dl}, {len(self._leaders)} leaders, {kind}>")

    def check_structure(self):
        """The structure report of `wavecontrol.structure.check_structure`."""
        from .structure import check_structure
        return check_structure(self)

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
        if "block" in self._cache:
            return self._cache["block"]
        n, m = self.n, self.m
        dtkw = {} if self.dt is None else {"dt": self.dt}
        sysl: list = []
        for k in range(n):
            sysl.append(_wrap_nlsys(self._node_model(k), self._sys_name(k),
                                    self.dt if self._discrete else 0,
                                    [f"u[{c}]" for c in range(m)],
                                    [f"y[{c}]" for c in range(m)]))
        lead_pos = {}
        for q, ls in enumerate(self._leaders):
            if ls.kind == "sys":
                lead_pos[q] = len(sysl)
                sysl.append(_wrap_nlsys(ls.sys, ls.name,
                                        self.dt if self._discrete else 0,
                                        [], [f"y[{c}]" for c in range(m)]))
        conns = []
        # incoming terms per receiver: list of (source spec list, gain)
        terms: list[list] = [[] for _ in range(n)]
        lab = self._labels
        for k in range(self.nlinks):
            j, i = int(self.link_src[k]), int(self.link_dst[k])
            T = float(self.link_delays[k])
            if T > 0:
                d = delay(T, inputs=m, name=f"d{lab[j]}_{lab[i]}", **dtkw)
                pos = len(sysl)
                sysl.append(d)
                for c in range(m):
                    conns.append([(pos, c), (j, c)])
                terms[i].append(([(pos, c) for c in range(m)],
                                 self.link_gains[k]))
            else:
                terms[i].append(([(j, c) for c in range(m)],
                                 self.link_gains[k]))
        for q, ls in enumerate(self._leaders):
            if ls.kind == "sys":
                p0 = lead_pos[q]
                for f, i in enumerate(ls.followers):
                    T = float(ls.delays[f])
                    if T > 0:
                        d = delay(T, inputs=m,
                                  name=f"d{ls.name}_{lab[i]}", **dtkw)
                        pos = len(sysl)
                        sysl.append(d)
                        for c in range(m):
                            conns.append([(pos, c), (p0, c)])
                        terms[i].append(([(pos, c) for c in range(m)],
                                         ls.gains[f]))
                    else:
                        terms[i].append(([(p0, c) for c in range(m)],
                                         ls.gains[f]))
            else:
                uniq = np.unique(ls.delays)
                fn = ls.fn
                shifts = uniq * (1.0 if self.dt in (None, True) else
                                 float(self.dt))

                def src_out(t, x, u, p, fn=fn, shifts=shifts):
                    return np.concatenate([fn(t - s) for s in shifts])
                pos = len(sysl)
                sysl.append(ct.nlsys(None, src_out, inputs=0,
                                     outputs=m * uniq.size,
                                     name=f"{ls.name}src", **dtkw))
                for f, i in enumerate(ls.followers):
                    u = int(np.searchsorted(uniq, ls.delays[f]))
                    terms[i].append(([(pos, u * m + c) for c in range(m)],
                                     ls.gains[f]))
        # coupling blocks
        for i in range(n):
            tl = terms[i]
            ni = len(tl)
            D = np.zeros((m, m * (ni + 1)))
            Ksum = np.zeros((m, m))
            for r, (_, K) in enumerate(tl):
                D[:, r * m:(r + 1) * m] = K
                Ksum += K
            D[:, ni * m:] = -Ksum
            cblk = ct.ss(np.zeros((0, 0)), np.zeros((0, D.shape[1])),
                         np.zeros((m, 0)), D, name=f"c{lab[i]}",
                         inputs=D.shape[1], outputs=m, **dtkw)
            pos = len(sysl)
            sysl.append(cblk)
            for r, (specs, _) in enumerate(tl):
                for c in range(m):
                    conns.append([(pos, r * m + c), specs[c]])
            for c in range(m):
                conns.append([(pos, ni * m + c), (i, c)])
                conns.append([(i, c), (pos, c)])
        outlist = [(k, c) for k in range(n) for c in range(m)]
        sys = interconnect(sysl, connections=conns, inplist=[],
                           outlist=outlist, outputs=self.output_labels,
                           name=self.name, warn_duplicate=False)
        self._cache["block"] = sys
        return sys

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
        so the two give the same trajectories.  The core's parameters are
        closed over (its `params` is empty).
        """
        if "vec" in self._cache:
            return self._cache["vec"]
        n, m = self.n, self.m
        src, dst = self.link_src, self.link_dst
        K = self.link_gains
        T = self.link_delays
        # state offsets
        nxs = np.array([self._node_model(k).nstates for k in range(n)])
        offs = np.concatenate([[0], np.cumsum(nxs)])
        nxn = int(offs[-1])
        groups = [_NodeGroup(mdl, nodes, m, self._vectorised_flag,
                             f"node model '{mdl.name}'")
                  for mdl, nodes in self._groups_spec]
        single = len(groups) == 1
        if single:
            g0 = groups[0]
            nx1 = g0.nx
            fast_identity = g0.kind == "ss" and g0.identity_out
        sys_leaders = [ls for ls in self._leaders if ls.kind == "sys"]
        fn_leaders = [ls for ls in self._leaders if ls.kind != "sys"]
        lead_off, lo = [], nxn
        for ls in sys_leaders:
            lead_off.append(slice(lo, lo + ls.sys.nstates))
            lo += ls.sys.nstates
        ly_off = {id(ls): q * m for q, ls in enumerate(sys_leaders)}
        nly = m * len(sys_leaders)

        # -- channels: delayed links then delayed system-leader links --
        cdx = np.arange(m)
        dl = np.flatnonzero(T > 0)
        ch_src = (src[dl][:, None] * m + cdx).reshape(-1)      # into y_flat
        ch_delay = np.repeat(T[dl], m)
        nch_links = ch_src.size
        lch_src, lch_delay, lch_rows, lch_vals, lch_cols = [], [], [], [], []
        # leader channel coupling entries
        for ls in sys_leaders:
            for f, i in enumerate(ls.followers):
                if ls.delays[f] > 0:
                    base = nch_links + len(lch_src)
                    for c in range(m):
                        lch_src.append(ly_off[id(ls)] + c)
                        lch_delay.append(ls.delays[f])
                    for a in range(m):
                        for c in range(m):
                            lch_rows.append(i * m + a)
                            lch_cols.append(base + c)
                            lch_vals.append(ls.gains[f][a, c])
        lch_src = np.array(lch_src, dtype=np.int64)
        nch = nch_links + lch_src.size
        delays_all = np.concatenate([ch_delay, np.asarray(lch_delay, float)])
        if self._discrete:
            delays_all = np.round(delays_all)
        # Kw: (n m, nch)
        a_i, c_i = np.meshgrid(cdx, cdx, indexing="ij")
        a_i, c_i = a_i.ravel(), c_i.ravel()
        rows = (dst[dl][:, None] * m + a_i).reshape(-1)
        cols = (np.arange(dl.size)[:, None] * m + c_i).reshape(-1)
        vals = K[dl][:, a_i, c_i].reshape(-1)
        rows = np.concatenate([rows, np.asarray(lch_rows, np.int64)])
        cols = np.concatenate([cols, np.asarray(lch_cols, np.int64)])
        vals = np.concatenate([vals, np.asarray(lch_vals, float)])
        Kw = sp.csr_matrix((vals, (rows, cols)), shape=(n * m, nch))
        Kw.eliminate_zeros()
        # Ky: direct (zero-delay) links and the -sum K self terms
        zl = np.flatnonzero(T == 0)
        r_d = (dst[zl][:, None] * m + a_i).reshape(-1)
        c_d = (src[zl][:, None] * m + c_i).reshape(-1)
        v_d = K[zl][:, a_i, c_i].reshape(-1)
        r_s = (dst[:, None] * m + a_i).reshape(-1)
        c_s = (dst[:, None] * m + c_i).reshape(-1)
        v_s = -K[:, a_i, c_i].reshape(-1)
        extra_r, extra_c, extra_v = [], [], []
        Kly_r, Kly_c, Kly_v = [], [], []
        for ls in self._leaders:
            for f, i in enumerate(ls.followers):
                G = ls.gains[f]
                extra_r.append(i * m + a_i)
                extra_c.append(i * m + c_i)
                extra_v.append(-G[a_i, c_i])
                if ls.kind == "sys" and ls.delays[f] == 0:
                    Kly_r.append(i * m + a_i)
                    Kly_c.append(ly_off[id(ls)] + c_i)
                    Kly_v.append(G[a_i, c_i])
        cat = (lambda parts, dt_: np.concatenate(parts) if parts else
               np.empty(0, dt_))
        Ky = sp.csr_matrix(
            (np.concatenate([v_d, v_s, cat(extra_v, float)]),
             (np.concatenate([r_d, r_s, cat(extra_r, np.int64)]),
              np.concatenate([c_d, c_s, cat(extra_c, np.int64)]))),
            shape=(n * m, n * m))
        Ky.sum_duplicates()
        Ky.eliminate_zeros()
        Kly = sp.csr_matrix((cat(Kly_v, float), (cat(Kly_r, np.int64),
                                                 cat(Kly_c, np.int64))),
                            shape=(n * m, nly)) if Kly_v else None
        # function / constant leaders: Kl (n m, m * ndistinct)
        fl = []
        tscale = 1.0 if self.dt in (None, True) else float(self.dt)
        for ls in fn_leaders:
            uniq = np.unique(ls.delays)
            r_, c_, v_ = [], [], []
            for f, i in enumerate(ls.followers):
                u = int(np.searchsorted(uniq, ls.delays[f]))
                r_.append(i * m + a_i)
                c_.append(u * m + c_i)
                v_.append(ls.gains[f][a_i, c_i])
            Kl = sp.csr_matrix((np.concatenate(v_), (np.concatenate(r_),
                                                     np.concatenate(c_))),
                               shape=(n * m, m * uniq.size))
            const = ls.kind == "const"
            cval = Kl @ np.tile(ls.fn(0.0), uniq.size) if const else None
            fl.append((ls.fn, uniq * tscale, Kl, const, cval))
        const_sum = sum((c[4] for c in fl if c[3]), np.zeros(n * m))
        fl_var = [c for c in fl if not c[3]]
        # leader systems
        lsys = [(ls.sys, sl) for ls, sl in zip(sys_leaders, lead_off)]
        has_const = bool(fl) and np.any(const_sum != 0)
        gather = None if single else [
            (g, (offs[g.nodes][None, :] + np.arange(g.nx)[:, None]))
            for g in groups]

        def node_outputs(t, x):
            """y_flat (n m,) node-major."""
            if single:
                if fast_identity:
                    return x[:nxn] if nx1 == m else \
                        x[:nxn].reshape(n, nx1)[:, :m].reshape(-1)
                X = x[:nxn].reshape(n, nx1).T
                return g0.output(t, X).T.reshape(-1)
            Y = np.empty((m, n))
            for g, idx in gather:
                Y[:, g.nodes] = g.output(t, x[idx])
            return Y.T.reshape(-1)

        def leader_outputs(t, x):
            if not lsys:
                return np.empty(0)
            return np.concatenate([s_._out(t, x[sl], np.empty(0))
                                   for s_, sl in lsys])

        # Ky is often diagonal (the -sum K self terms, no zero-delay links):
        # then a product with its diagonal
        Ky_diag = Ky.diagonal() if Ky.nnz == np.count_nonzero(
            Ky.diagonal()) else None

        def coupling(t, x, w, yf, yl):
            if nch:
                uc = Kw @ w
                if Ky_diag is not None:
                    uc += Ky_diag * yf
                else:
                    uc += Ky @ yf
            else:
                uc = Ky @ yf
            if Kly is not None:
                uc += Kly @ yl
            if has_const:
                uc += const_sum
            for fn, shifts, Kl, _, _ in fl_var:
                uc += Kl @ np.concatenate([fn(t - s) for s in shifts])
            return uc

        def updfcn(t, x, u, params):
            yf = node_outputs(t, x)
            yl = leader_outputs(t, x)
            uc = coupling(t, x, u, yf, yl)
            if single:
                if g0.kind == "ss" and fast_identity and nx1 == m:
                    A, B = g0.A, g0.B
                    if m == 1:
                        a, b = A[0, 0], B[0, 0]
                        xd = uc if b == 1.0 else b * uc
                        if a != 0.0:
                            xd = xd + a * x[:nxn]
                    else:
                        X = x[:nxn].reshape(n, m)
                        xd = (X @ A.T + uc.reshape(n, m) @ B.T).reshape(-1)
                else:
                    X = x[:nxn].reshape(n, nx1).T
                    U = uc.reshape(n, m).T
                    xd = g0.update(t, X, U).T.reshape(-1)
            else:
                xd = np.empty(nxn)
                U = uc.reshape(n, m).T
                for g, idx in gather:
                    xd[idx] = g.update(t, x[idx], U[:, g.nodes])
            if lsys:
                parts = [xd] + [s_._rhs(t, x[sl], np.empty(0))
                                for s_, sl in lsys]
                xd = np.concatenate(parts)
            return xd

        def outfcn(t, x, u, params):
            yf = node_outputs(t, x)
            if lch_src.size:
                yl = leader_outputs(t, x)
                return np.concatenate([yf, yf[ch_src], yl[lch_src]])
            return np.concatenate([yf, yf[ch_src]])

        kw = {} if self.dt is None else {"dt": self.dt}
        # (counts of 0, then the names in one pass: python-control would
        # make up default names for every signal first)
        core = ct.nlsys(updfcn, outfcn, states=0, inputs=0, outputs=0,
                        name=self.name, **kw)
        set_labels(core, _channel_labels(CHANNEL_IN, nch),
                   self.output_labels + _channel_labels(CHANNEL_OUT, nch),
                   self.state_labels)
        # channels leaving the same node output carry one signal: one
        # history row per sender (memory / fan-out)
        key = np.concatenate([ch_src, n * m + lch_src]).astype(np.int64)
        _, first, inv = np.unique(key, return_index=True,
                                  return_inverse=True)
        # identity node outputs: the entries are states, z = E x, and the
        # channel pieces come straight from the states' dense output
        emap = None
        if single and fast_identity and nx1 == m and lch_src.size == 0 \
                and nch and not self._discrete:
            emap = sp.csr_matrix((np.ones(nch), (np.arange(nch), ch_src)),
                                 shape=(nch, lo))
        # and with no zero-delay links and no leader systems the nodes
        # interact only through the delay lines: each node is a block that
        # may take its own sub-steps at kinks.  LTI nodes are time-invariant,
        # and so are the followers of constant leaders (a constant input);
        # the followers of leaders that are functions of time are not (they
        # step over their kinks)
        blocks = None
        if emap is not None and zl.size == 0 and all(
                ls.kind in ("const", "func") for ls in self._leaders):
            blocks = (np.repeat(np.arange(n), nx1), np.repeat(dst[dl], m))
            timed = [np.asarray(ls.followers, dtype=np.int64)
                     for ls in self._leaders if ls.kind == "func"]
            if timed:
                blocks += (np.unique(np.concatenate(timed)),)
        # identity node outputs: the outputs are states too
        ymap = None
        if single and fast_identity:
            cols = (np.arange(n)[:, None] * nx1 + np.arange(m)).reshape(-1)
            ymap = sp.csr_matrix((np.ones(n * m), (np.arange(n * m), cols)),
                                 shape=(n * m, lo))
        sys = DelaySystem(core, delays_all,
                          shared_entries=first[inv.reshape(-1)],
                          entry_map=emap, state_output_map=ymap,
                          state_blocks=blocks)
        self._cache["vec"] = sys
        self._cache["vec_info"] = dict(Kw=Kw, Ky=Ky, groups=groups)
        return sys

    # ------------------------------------------------------------- simulate
    def _full_state(self, v, what):
        """Node-wise state spec -> full state vector (or pass through)."""
        N = self.nstates
        nxn = sum(self._node_model(k).nstates for k in range(self.n))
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
                a = np.asarray(v[lab], dtype=float).reshape(-1)
                if a.size == 1:
                    a = np.full(nx, a[0])
                if a.size != nx:
                    raise ValueError(f"{what}[{lab!r}] has {a.size} values; "
                                     f"the node has {nx} states")
                parts.append(a)
            return np.concatenate(parts + lead)
        a = np.asarray(v, dtype=float)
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

    def simulate(self, timepts, initial_state=None, history=None, *,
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
        if "inputs" in kwargs:
            raise TypeError("Network.simulate takes no inputs: the network "
                            "has no external inputs; drive it with a Leader")
        sys = self.system(path)
        if initial_state is not None:
            initial_state = self._full_state(initial_state, "initial_state")
        if history is not None and not callable(history):
            history = self._full_state(history, "history")
        if initial_state is None and history is None:
            lead = [ls.x0 for ls in self._leaders if ls.kind == "sys"]
            if lead:
                nxn = self.nstates - sum(v.size for v in lead)
                initial_state = np.concatenate([np.zeros(nxn)] + lead)
        return _simulate(sys, timepts, 0, initial_state, history, **kwargs)


# --------------------------------------------------------------------------
# factory
# --------------------------------------------------------------------------
def consensus_network(graph, gain=1.0, delays=None, leader=None, dt=None, *,
                      followers=None, leader_gain=1.0, leader_delays=0.0,
                      gain_factor=None, scale="auto", m=None, directed=None,
                      nodes=None, symmetric=None, name: str = "consensus"
                      ) -> Network:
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
