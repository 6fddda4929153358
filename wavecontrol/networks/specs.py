"""Link and leader specifications: the `Link` and `Leader` records and the
parsing of gains K_ji (or factors G_ji), delays T_ji, leaders and the
per-node gain scaling into validated arrays (functions of the parsed
`_Links` and the signal dimension m, used by `Network`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Mapping, Sequence

import numpy as np
import control as ct

from ..core.delaysys import DelaySystem, _as_iosystem
from ..core.timing import ChannelTiming, TimedChannel
from .nodes import _dt_key

__all__ = ["Link", "Leader"]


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


def _as_gain(v, m, where):
    """A gain K: a scalar (times I) or a finite (m, m) matrix."""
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
    """Whether K is symmetric positive definite (to round-off)."""
    if not np.allclose(K, K.T, rtol=1e-12, atol=1e-14):
        return False
    return bool(np.linalg.eigvalsh((K + K.T) / 2).min()
                > tol * max(1.0, np.abs(K).max()))


def _infer_m(g, is_factor):
    """The signal dimension m implied by a gain (or gain factor) spec."""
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


def _parse_gains(gain, gain_factor, links, m):
    """K_ji per link, shape (L, m, m), from `gain` or `gain_factor`."""
    L = links.src.size
    if gain_factor is not None:
        if not (isinstance(gain, (int, float)) and gain == 1.0):
            raise ValueError("give either gain or gain_factor, not both")
        return _per_link(gain_factor, L, "gain_factor", _factor_to_gain,
                         links, m)
    if isinstance(gain, str):
        raise ValueError(f"gain={gain!r}: give a number, a matrix or a "
                         "dict; for the per-node averaging use "
                         "scale='average'")
    return _per_link(gain, L, "gain", _as_gain, links, m)


def _factor_to_gain(G, m, where):
    """K = G G^T from a factor G: a scalar (times I) or an (m, r) matrix."""
    Ga = np.asarray(G, dtype=float)
    if Ga.ndim == 0:
        Ga = Ga * np.eye(m)
    if Ga.ndim != 2 or Ga.shape[0] != m:
        raise ValueError(f"{where}: G must be a scalar or an ({m}, r) "
                         f"matrix; got shape {Ga.shape}")
    if not np.all(np.isfinite(Ga)):
        raise ValueError(f"{where}: G must be finite")
    return Ga @ Ga.T


def _per_link(spec, L, what, conv, links, m):
    """One (m, m) value per link from a single value, a dict or an
    array, each converted by ``conv(value, m, where)``."""
    out = np.empty((L, m, m))
    if isinstance(spec, Mapping):
        seen = np.zeros(L, bool)
        for key, v in spec.items():
            k = links.find(key, what)
            out[k] = conv(v, m, f"{what}[{key!r}]")
            seen[k] = True
        if not seen.all():
            miss = [links.name(k) for k in np.flatnonzero(~seen)[:5]]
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
    if a.shape == (L,) or (a.ndim == 3 and a.shape[0] == L):
        for k in range(L):
            out[k] = conv(a[k], m, f"{what} of link {links.name(k)}")
        return out
    raise ValueError(f"{what} of shape {a.shape} does not fit {L} links "
                     f"with m = {m}: give a scalar, an ({m}, {m}) "
                     f"matrix, a dict {{(j, i): value}}, or one value per "
                     "link")


def _draw_uniform(lo, hi, size, seed, disc, what):
    """`size` seeded delays uniform on [lo, hi]: whole numbers of samples
    (drawn from the integers in it) if `disc`."""
    rng = np.random.default_rng(seed)
    if disc:
        a, b = math.ceil(lo), math.floor(hi)
        if b < a:
            raise ValueError(f"{what}: no whole number of samples in "
                             f"[{lo:g}, {hi:g}]")
        return rng.integers(a, b + 1, size=size).astype(float)
    return rng.uniform(lo, hi, size=size)


def _split_link_timing(spec, L, what, disc, links):
    """(spec with numbers in place of timing laws, per-link timing tuple
    or None): a law spanning one channel (shared by every link) or one per
    link, or a dict / sequence whose values may be laws or numbers."""
    def entry(v, name):
        if isinstance(v, TimedChannel):
            return float(v), v
        if isinstance(v, ChannelTiming):
            if v.size != 1:
                raise ValueError(f"{what}: the timing law of {name} spans "
                                 f"{v.size} channels; give a law of one "
                                 "channel per link")
            return float(v.bound[0]), TimedChannel(v, 0)
        return v, None
    if isinstance(spec, ChannelTiming):
        if spec.size not in (1, L):
            raise ValueError(f"{what}: the timing law spans {spec.size} "
                             f"channels for {L} links; give a law of one "
                             "channel (shared) or one per link, in link "
                             "order")
        timing = tuple(TimedChannel(spec, 0 if spec.size == 1 else k)
                       for k in range(L))
        vals = np.array([float(t) for t in timing])
    elif isinstance(spec, Mapping) and any(isinstance(
            v, (ChannelTiming, TimedChannel)) for v in spec.values()):
        vals, tim = {}, {}
        for key, v in spec.items():
            vals[key], tim[key] = entry(v, f"link {key!r}")
        vals = _parse_delays(vals, L, what, disc, links)
        timing = [None] * L
        for key, tc in tim.items():
            timing[links.find(key, what)] = tc
        timing = tuple(timing)
    elif isinstance(spec, (list, tuple)) and not (
            spec and isinstance(spec[0], str)) and any(isinstance(
                v, (ChannelTiming, TimedChannel)) for v in spec):
        if len(spec) != L:
            raise ValueError(f"{what} has {len(spec)} entries; expected one "
                             f"per link ({L}, in link order)")
        pairs = [entry(v, links.name(k)) for k, v in enumerate(spec)]
        vals = np.array([float(a) for a, _ in pairs])
        timing = tuple(tc for _, tc in pairs)
    else:
        return spec, None
    if disc:
        raise ValueError(f"{what}: timing laws need a continuous-time "
                         "network (a discrete one counts whole samples)")
    return vals, timing


def _parse_delays(spec, L, what, disc, links, keys=None):
    """Delays for L links (or leader links with `keys` = node labels; then
    `links` is not used); whole numbers of samples if `disc`."""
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
        arr = _draw_uniform(lo, hi, L, seed, disc, what)
    elif isinstance(spec, Mapping):
        arr = np.full(L, np.nan)
        for key, v in spec.items():
            if keys is None:
                k = links.find(key, what)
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
            names = [links.name(k) for k in miss] if keys is None \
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
        nm = links.name(k) if keys is None else \
            f"follower {keys[k]!r}"
        need = "a whole number of samples >= 0" if disc else \
            "finite and >= 0 (seconds)"
        raise ValueError(f"{what}: delay of {nm} is {arr[k]!r}; it must "
                         f"be {need}")
    return arr


def _parse_leaders(leaders, index, m, dt):
    """The leaders as validated `_LeaderSpec` records."""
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
        out.append(_leader_spec(ld, index, m, dt))
    return out


def _leader_spec(ld, index, m, dt):
    """One `Leader` checked against the nodes (`index`: label -> position),
    the signal dimension m and the time base dt."""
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
        if k not in index:
            raise ValueError(f"{where}: follower {k!r} is not a node of "
                             "the network")
        idx.append(index[k])
    if len(set(idx)) != len(idx):
        raise ValueError(f"{where}: a follower is listed twice")
    G = np.array([_as_gain(g, m, f"{where} -> {k!r}")
                  for k, g in zip(keys, gains)])
    delays = _parse_delays(ld.delays, len(keys), f"{where} delays",
                           dt is not None, None, keys=keys)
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
        if _dt_key(sys.dt) != _dt_key(dt):
            raise ValueError(f"{where}: its dt={sys.dt!r} differs from "
                             f"the network's dt={dt!r}")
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


def _apply_scale(scale, links, gains, leaders):
    """Divide the incoming gains of each node i by k_i (`scale`).

    Returns ``(k, gains / k_dst)``, or ``(None, gains)`` for ``scale=None``;
    the leaders' gains (our own `_LeaderSpec` records) are divided in place.
    """
    if scale is None:
        return None, gains
    n = len(links.labels)
    gamma = np.zeros(n)
    for ls in leaders:
        np.add.at(gamma, ls.followers, 1.0)
    if isinstance(scale, str):
        if scale != "average":
            raise ValueError(f"scale={scale!r}: give 'average', a dict "
                             "{node: k_i} or one k_i per node")
        nin = np.bincount(links.dst, minlength=n).astype(float)
        k = 1.0 + nin + gamma
    elif isinstance(scale, Mapping):
        k = np.full(n, np.nan)
        for lab, v in scale.items():
            if lab not in links.index:
                raise ValueError(f"scale names unknown node {lab!r}")
            k[links.index[lab]] = float(v)
        if np.isnan(k).any():
            miss = [links.labels[i] for i in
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
        raise ValueError(f"scale: k_i of node {links.labels[i]!r} is "
                         f"{k[i]!r}; it must be finite and > 0")
    gains = gains / k[links.dst][:, None, None]
    for ls in leaders:
        ls.gains = ls.gains / k[ls.followers][:, None, None]
    return k, gains


def _check_symmetric_claim(links, K):
    """Refuse ``symmetric=True`` unless each link has its reverse with the
    same symmetric positive definite gain K."""
    src, dst = links.src, links.dst
    n = len(links.labels)
    rev = dst * n + src
    p = np.clip(np.searchsorted(links.key_sorted, rev), 0,
                links.key_sorted.size - 1)
    has = links.key_sorted[p] == rev
    if not has.all():
        k = int(np.flatnonzero(~has)[0])
        raise ValueError(f"symmetric=True but link {links.name(k)} "
                         "has no reverse link; make the graph "
                         "undirected or drop symmetric=True")
    r = links.key_order[p]
    diff = np.abs(K - K[r]).reshape(len(K), -1).max(axis=1)
    bad = diff > 1e-12 * (1 + np.abs(K).reshape(len(K), -1).max(axis=1))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"symmetric=True but K of link "
                         f"{links.name(k)} differs from the reverse "
                         "link's: give K_ij = K_ji")
    for k in range(len(K)):
        if not _is_spd(K[k]):
            raise ValueError(f"symmetric=True but K of link "
                             f"{links.name(k)} is not symmetric "
                             f"positive definite: {K[k].tolist()}")
