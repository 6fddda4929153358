"""Graphs of a network: edge lists of the usual topologies (chain, ring,
2-D lattice) and the parsing of a graph into node labels and directed
links (`_Links`: senders, receivers and a sorted key to find a link)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["chain_graph", "ring_graph", "lattice_graph"]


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


def _positive_int(v, what):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise ValueError(f"{what} must be a positive integer; got {v!r}")
    return int(v)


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
            if labels_arr.size == 0:
                raise ValueError("the network has no nodes")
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
                    if not _hashable(v):
                        raise TypeError(
                            f"node label {v!r} in edge {tuple(e)!r} cannot "
                            "be a label: labels must be hashable (numbers, "
                            "strings, tuples)")
                    if v not in seen:
                        seen.add(v)
                        labels.append(v)
    if not labels:
        raise ValueError("the network has no nodes")
    bad = next((v for v in labels if not _hashable(v)), None)
    if bad is not None:
        raise TypeError(f"node label {bad!r} cannot be a label: labels must "
                        "be hashable (numbers, strings, tuples)")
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


@dataclass(eq=False)
class _Links:
    """The directed links of a network (internal): node labels in state
    order, the label -> position index, each link's sender and receiver
    (node positions) and the sorted keys ``src * n + dst`` to find one."""
    labels: list
    index: dict
    src: np.ndarray
    dst: np.ndarray
    directed: bool
    key_sorted: np.ndarray
    key_order: np.ndarray

    def name(self, k):
        """``'j' -> 'i'`` of link k, for messages."""
        return (f"{self.labels[self.src[k]]!r} -> "
                f"{self.labels[self.dst[k]]!r}")

    def find(self, key, what):
        """Position of the link named by the pair ``(j, i)`` of labels."""
        try:
            j, i = key
        except (TypeError, ValueError):
            raise ValueError(f"{what}: keys must be (j, i) pairs; got "
                             f"{key!r}") from None
        if j not in self.index or i not in self.index:
            bad = j if j not in self.index else i
            raise ValueError(f"{what}: key {key!r} names node {bad!r}, which "
                             "is not in the network")
        n = len(self.labels)
        kk = self.index[j] * n + self.index[i]
        p = int(np.searchsorted(self.key_sorted, kk))
        if p >= self.key_sorted.size or self.key_sorted[p] != kk:
            raise ValueError(f"{what}: there is no link {j!r} -> {i!r} in "
                             "the network")
        return int(self.key_order[p])


def _parse_links(graph, nodes, directed):
    """The graph as `_Links`: an undirected edge gives two links j -> i and
    i -> j, in that order; self-loops and duplicate links are refused."""
    labels, src, dst, directed = _parse_graph(graph, nodes, directed)
    n = len(labels)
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
    uniq, counts = np.unique(key, return_counts=True)
    if np.any(counts > 1):
        k = int(uniq[counts > 1][0])
        raise ValueError(f"link {labels[k // n]!r} -> {labels[k % n]!r} "
                         "is given twice (an undirected edge already "
                         "makes both directions); remove the duplicate")
    return _Links(labels, {v: k for k, v in enumerate(labels)}, src, dst,
                  directed, uniq, np.argsort(key, kind="stable"))


def _hashable(v) -> bool:
    try:
        hash(v)
    except TypeError:
        return False
    return True
