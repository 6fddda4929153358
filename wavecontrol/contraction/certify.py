"""Which of the paper's results applies to a diagram, and does it hold?

Wang & Slotine, "Contraction analysis of time-delayed communications using
simplified wave variables".  `certify` takes what the user built and returns
a `Certificate`: the result that matches it, each hypothesis with the
numbers checked, and what the result then guarantees -- or which hypothesis
fails, or that no result of the paper applies.

====================================  ======================================
given                                 result checked
====================================  ======================================
`DiffusionPair` (two subsystems,      Theorem 1 with the coupling-metric
explicit gains K, optional metric)    remark: f_i contracting in Theta,
                                      Theta K Theta^-1 symmetric PSD
`CoupledSystem`, 'feedback' form      Theorem 1 (f_i contracting in the
                                      identity metric)
`CoupledSystem`, 'tau' form           Section 2.4: G G^T > 2 k (df/dx)_s
`Network`, continuous time            Theorems 2-4 (`check_structure`)
`Network`, discrete time              Theorem 5 (and its leader version)
====================================  ======================================

Conditions on the subsystems' Jacobians are checked at finitely many states
(a sampled box, given points or the states of a response); such conditions
are marked ``sampled`` and the verdict says that they are evidence, not a
proof.  Structural conditions on networks are exact.
"""

from __future__ import annotations

from numpy.typing import ArrayLike

import copy
from typing import Any

import numpy as np
import control as ct

from ..core import pcontrol
from ..core.delaysys import DelaySystem
from ..networks.network import Network
from ..networks.switching import SwitchingNetwork
from ..networks.structure import (StructureCheck, _paper_protocol,
                                  check_structure)
from ..waves.channels import CoupledSystem
from ._checks import _fmt_array
from .certificate import _NO_THEOREM, Certificate, Condition
from .conditions import coupling_metric_condition, tau_form_condition
from .rates import contraction_rate
from .switched import certify_switching

__all__ = ["Certificate", "Condition", "DiffusionPair", "certify"]



class DiffusionPair:
    """Two subsystems with time-delayed diffusion-like coupling.

    ``x1' = f1(x1, t) + K21 (x2(t - T21) - x1(t))``,
    ``x2' = f2(x2, t) + K12 (x1(t - T12) - x2(t))``: the form of Theorem 1
    (eq. two-delayed-diffusion, K = G G^T / k) and of the paper's two-mass
    PD example, where the gain is stated in transformed coordinates
    (`wavecontrol.pd_coupling_gain`).

    Parameters
    ----------
    f1, f2 : python-control system or callable
        The uncoupled subsystems: a continuous-time ``control.nlsys`` /
        ``control.ss`` (evaluated with zero inputs) or ``f(t, x)``.
    gain : array_like, shape (n, n)
        K21, the gain into node 1.
    gain12 : array_like, shape (n, n), optional
        K12, the gain into node 2 (default: `gain`).
    T12, T21 : float, optional
        The delays (informational: the theorem holds for any delays).
    name : str, optional
        Used in the verdict (default ``"diffusion pair"``).

    Notes
    -----
    A description only; it is not a simulatable system.  Both subsystems
    have the same dimension n (the coupling is ``x2 - x1``).
    """

    def __init__(self, f1: Any, f2: Any, gain: ArrayLike,
                 gain12: ArrayLike | None = None, *, T12: float | None = None,
                 T21: float | None = None, name: str = "diffusion pair"):
        for nm, f in (("f1", f1), ("f2", f2)):
            if isinstance(f, DelaySystem):
                raise TypeError(f"DiffusionPair: {nm} has delays; the "
                                "subsystems of Theorem 1 are delay-free")
            if not (isinstance(f, ct.InputOutputSystem) or callable(f)):
                raise TypeError(f"DiffusionPair: {nm} must be a "
                                "python-control system or a callable f(t, "
                                f"x); got {type(f).__name__}")
        K21 = _square(gain, "gain")
        K12 = K21.copy() if gain12 is None else _square(gain12, "gain12")
        if K12.shape != K21.shape:
            raise ValueError(f"DiffusionPair: gain {K21.shape} and gain12 "
                             f"{K12.shape} differ in size")
        n = K21.shape[0]
        for nm, f in (("f1", f1), ("f2", f2)):
            if isinstance(f, ct.InputOutputSystem) and f.nstates != n:
                raise ValueError(f"DiffusionPair: {nm} has {f.nstates} "
                                 f"states but the gain is {n} x {n}")
        for nm, T in (("T12", T12), ("T21", T21)):
            if T is not None:
                try:
                    Tv = float(T)
                except (TypeError, ValueError):
                    raise TypeError(f"DiffusionPair: {nm} must be a number "
                                    f"of seconds; got {T!r}") from None
                if not np.isfinite(Tv) or Tv < 0:
                    raise ValueError(f"DiffusionPair: {nm} must be finite "
                                     f"and >= 0; got {T!r}")
        if not isinstance(name, str):
            raise TypeError("DiffusionPair: name must be a string")
        self.f1, self.f2 = f1, f2
        self.gain, self.gain12 = K21, K12
        self.T12, self.T21 = T12, T21
        self.n = n
        self.name = name

    def __repr__(self) -> str:
        return (f"<DiffusionPair {self.name}: n = {self.n}, K21 = "
                f"{_fmt_array(self.gain)}, K12 = {_fmt_array(self.gain12)}>")


def _square(K, what):
    if isinstance(K, (str, bytes)) or K is None:
        raise TypeError(f"DiffusionPair: {what} must be a real matrix; got "
                        f"{K!r}")
    try:
        A = np.asarray(K, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"DiffusionPair: {what} must be a real matrix; got "
                        f"{K!r}") from None
    if A.ndim == 0:
        A = A.reshape(1, 1)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.size == 0:
        raise ValueError(f"DiffusionPair: {what} must be a square matrix; "
                         f"got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"DiffusionPair: {what} must be finite")
    return A


# --------------------------------------------------------------------------
# region handling
# --------------------------------------------------------------------------
def _region_parts(region, slices, nstates, samples, seed, fname):
    """Split `region` over the full state into per-subsystem point specs.

    Returns a list (one per slice) of ``(points, kwargs)`` for the
    contraction functions, and a text."""
    if region is None:
        raise TypeError(f"{fname}: region is required to check conditions on "
                        "the subsystems' Jacobians: a box (lower, upper) over "
                        "the states, an (N, nstates) array of states, or a "
                        "TimeResponseData of the system")
    if isinstance(region, ct.TimeResponseData):
        X = np.asarray(region.x, dtype=float)
        if X.ndim == 3:
            X = X.reshape(X.shape[0], -1)
        X = X.reshape(X.shape[0], -1) if X.ndim == 2 else X
        if X.shape[0] != nstates:
            raise ValueError(f"{fname}: the response has {X.shape[0]} states;"
                             f" the system has {nstates}")
        t = np.asarray(region.t, dtype=float).reshape(-1)
        t = np.resize(t, X.shape[1])
        parts = [(X[s].T.copy(), dict(t=t)) for s in slices]
        return parts, f"{X.shape[1]} states of a response"
    if isinstance(region, tuple):
        if len(region) != 2:
            raise ValueError(f"{fname}: a tuple region is a box (lower, "
                             f"upper); got {len(region)} entries")
        lo = np.atleast_1d(np.asarray(region[0], dtype=float))
        hi = np.atleast_1d(np.asarray(region[1], dtype=float))
        if lo.shape != (nstates,) or hi.shape != (nstates,):
            raise ValueError(f"{fname}: box bounds must have one value per "
                             f"state ({nstates}); got {lo.shape}, "
                             f"{hi.shape}")
        parts = [((lo[s], hi[s]), dict(samples=samples, seed=seed))
                 for s in slices]
        return parts, "a sampled box"
    if isinstance(region, (str, bytes, dict, set)):
        raise TypeError(f"{fname}: region must be a box tuple, an array of "
                        f"states or a TimeResponseData; got "
                        f"{type(region).__name__}")
    try:
        X = np.asarray(region, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{fname}: region must be a box tuple, an array of "
                        "states or a TimeResponseData") from None
    X = np.atleast_2d(X)
    if X.ndim != 2 or X.shape[1] != nstates:
        raise ValueError(f"{fname}: region points must have shape (N, "
                         f"{nstates}); got {X.shape}")
    return [(X[:, s].copy(), {}) for s in slices], f"{X.shape[0]} given states"


def _rate_condition(f, pts, kw, metric, label, tol):
    """'f contracting in metric' from contraction_rate; semi-contracting
    (|rate| <= tol * scale) counts as holding, flagged."""
    res = contraction_rate(f, pts, metric, **kw)
    scale = max(1.0, float(getattr(res, "_scale", 1.0)))
    mtext = "identity metric" if metric is None else "metric Theta"
    strict = res.rate < -tol * scale
    semi = not strict and res.rate <= tol * scale
    if strict:
        det = (f"max lambda_max(F_s) = {res.rate:.6g} < 0 over "
               f"{res.npoints} states ({res.source})")
    elif semi:
        det = (f"max lambda_max(F_s) = {res.rate:.3g}, zero within "
               f"tolerance: semi-contracting (F_s negative semi-definite) "
               f"over {res.npoints} states ({res.source}); slowest "
               f"direction {np.round(res.eigenvector, 4).tolist()}")
    else:
        det = (f"max lambda_max(F_s) = {res.rate:.6g} > 0 at x = "
               f"{np.round(res.worst_point, 4).tolist()}: not contracting "
               f"({res.source})")
    name = f"{label} contracting in the {mtext}"
    return Condition(name, bool(strict or semi), det, res.sampled or
                     "box" in res.source, res), semi


# --------------------------------------------------------------------------
# Theorem 1: DiffusionPair
# --------------------------------------------------------------------------
_T1 = "Theorem 1 (time-delayed diffusion-like coupling)"
_T1_GUAR = ("the overall system is asymptotically contracting for any "
            "delays T12, T21 >= 0: all solutions converge to a single "
            "trajectory, independently of the initial conditions "
            "(time-invariant f_i: to a unique equilibrium, the delay-free "
            "one)")
_SEMI_GUAR = ("the differential length V of Section 2.3 is non-increasing "
              "for any delays (contraction is preserved in the non-strict "
              "sense), as in the paper's D-control example; convergence to "
              "a single trajectory additionally needs that V' -> 0 forces "
              "dx -> 0, which the paper argues for its example and which is "
              "not checked here")


def _subsystem_conditions(f1, f2, parts, metric, tol):
    """'f1, f2 contracting in metric', each by `_rate_condition`, and
    whether one of them is only semi-contracting."""
    conds, semis = [], []
    for lab, f, (pts, kw) in (("subsystem f1", f1, parts[0]),
                              ("subsystem f2", f2, parts[1])):
        c, semi = _rate_condition(f, pts, kw, metric, lab, tol)
        conds.append(c)
        semis.append(semi)
    return conds, any(semis)


def _pair_conditions(f1, f2, K21, K12, parts, metric, tol):
    conds, semi = _subsystem_conditions(f1, f2, parts, metric, tol)
    Th = None if metric is None else np.asarray(metric, dtype=float)
    same = np.array_equal(K21, K12)
    for lab, K in ((("gain into node 1", K21), ("gain into node 2", K12))
                   if not same else (("gains K12 = K21", K21),)):
        r = coupling_metric_condition(K, Th)
        conds.append(Condition(f"coupling-metric condition ({lab})",
                               r.holds, r.explanation, False, r))
    if not same:
        # Theorem 1's form: K21 = G G^T / k21, K12 = G G^T / k12
        c = float(np.sum(K12 * K21) / max(np.sum(K21 * K21), 1e-300))
        prop = c > 0 and np.allclose(K12, c * K21, rtol=1e-9,
                                     atol=1e-12 * np.abs(K21).max())
        conds.append(Condition(
            "gains proportional (G G^T / k21, G G^T / k12)", bool(prop),
            f"K12 = {c:.6g} K21" if prop else
            f"K12 is not a positive multiple of K21:\n{_fmt_array(K12)}\nvs\n"
            f"{_fmt_array(K21)}", False, c))
    return conds, semi


def _certify_pair(pair, region, metric, samples, seed, tol):
    n = pair.n
    parts, _ = _region_parts(region, [slice(0, n), slice(n, 2 * n)],
                             2 * n, samples, seed, "certify")
    if metric is not None and callable(metric):
        raise TypeError("certify: metric must be a constant matrix Theta "
                        "(the coupling-metric condition is for constant "
                        "metrics)")
    conds, semi = _pair_conditions(pair.f1, pair.f2, pair.gain, pair.gain12,
                                   parts, metric, tol)
    return _finish(f"DiffusionPair {pair.name!r}", _T1, conds,
                   _SEMI_GUAR if semi else _T1_GUAR, semi, metric,
                   ["the Jacobian conditions were evaluated at t = 0 (box "
                    "or given points) or at the response's times; "
                    "time-varying Jacobians are not explored in t"])


def _finish(subject, theorem, conds, guarantee, semi, metric, notes):
    holds = all(c.holds for c in conds)
    notes = list(notes)
    if metric is not None:
        notes.append("with a metric Theta the theorem is applied in the "
                     "coordinates z = Theta x (Theorem 1 is stated in the "
                     "identity metric; the remark after it asks the gain to "
                     "be symmetric PSD in the subsystems' metric)")
    if semi and holds:
        notes.append("a subsystem is only semi-contracting (rate 0): the "
                     "guarantee is the non-increase of V, not exponential "
                     "or asymptotic contraction by itself")
    if not holds:
        guarantee = ("the theorem does not apply, so nothing is "
                     "guaranteed by it; this does not prove instability "
                     "(simulate). Failing: "
                     + "; ".join(c.name for c in conds if not c.holds))
    return Certificate(subject, theorem, holds, conds, guarantee, notes)


# --------------------------------------------------------------------------
# CoupledSystem
# --------------------------------------------------------------------------
def _coupled_parts(sys):
    """Node systems, their tau-input and read-output indices (via the
    interconnection map of the core)."""
    core = sys.core
    if not pcontrol.has_interconnection_maps(core):
        return None, "the core is not an interconnection of the nodes"
    syslist, M = pcontrol.interconnection_maps(core)[:2]
    names = [s.name for s in syslist]
    n1, n2 = sys.system_names
    ch = sys.channel
    try:
        k1, k2, kc = names.index(n1), names.index(n2), names.index(ch.name)
    except ValueError:
        return None, "the nodes or the channel are not found in the core"
    M = np.asarray(M)
    in_off = np.cumsum([0] + [s.ninputs for s in syslist])
    out_off = np.cumsum([0] + [s.noutputs for s in syslist])
    chs = syslist[kc]
    p = ch.p

    def tau_in(k, base):
        idx = []
        for j in range(p):
            o = out_off[kc] + list(chs.output_labels).index(f"{base}[{j}]")
            rows = np.flatnonzero(M[in_off[k]:in_off[k + 1], o])
            if rows.size != 1:
                return None
            idx.append(int(rows[0]))
        return idx

    def read_out(k, base, n):
        idx = []
        for i in range(n):
            r = in_off[kc] + list(chs.input_labels).index(f"{base}[{i}]")
            cols = np.flatnonzero(M[r, out_off[k]:out_off[k + 1]])
            if cols.size != 1:
                return None
            idx.append(int(cols[0]))
        return idx
    t1, t2 = tau_in(k1, "tau21"), tau_in(k2, "tau12")
    r1, r2 = read_out(k1, "x1", ch.n1), read_out(k2, "x2", ch.n2)
    if None in (t1, t2, r1, r2):
        return None, "the channel's connections to the nodes are not simple"
    return ((syslist[k1], t1, r1, ch.G21), (syslist[k2], t2, r2, ch.G12)), ""


def _node_f(node):
    nd = copy.deepcopy(node)
    params = dict(getattr(nd, "params", {}) or {})
    m = nd.ninputs

    def call(t, x, u):
        if isinstance(nd, ct.StateSpace):
            return np.asarray(nd.dynamics(t, x, u), dtype=float).reshape(-1)
        return np.asarray(nd.dynamics(t, x, u, params),
                          dtype=float).reshape(-1)

    def out(t, x, u):
        if isinstance(nd, ct.StateSpace):
            return np.asarray(nd.output(t, x, u), dtype=float).reshape(-1)
        return np.asarray(nd.output(t, x, u, params), dtype=float).reshape(-1)

    def f(t, x):
        return call(t, np.asarray(x, dtype=float), np.zeros(m))
    return f, call, out


def _form_condition(label, node, tau_idx, read_idx, G, pts):
    """Node i has the paper's form x' = f(x, t) + G tau and the channel
    reads its state."""
    f, call, out = _node_f(node)
    nx = node.nstates
    m = node.ninputs
    G = np.asarray(G, dtype=float)
    name = f"{label} has the paper's form x' = f(x, t) + G tau, channel " \
           "reads x"
    if G.shape[0] != nx:
        return Condition(name, False, f"the channel reads {G.shape[0]} "
                         f"signals but the node has {nx} states; the "
                         "paper's wave variables use G^T x")
    rng = np.random.default_rng(12345)
    if isinstance(pts, tuple):
        lo, hi = np.asarray(pts[0], float), np.asarray(pts[1], float)
        X = lo + (hi - lo) * rng.random((8, nx))
    else:
        X = np.atleast_2d(np.asarray(pts, dtype=float))
    X = X[rng.choice(X.shape[0], size=min(8, X.shape[0]), replace=False)]
    err_in, err_out, scale = 0.0, 0.0, 1.0
    for x in X:
        r = rng.standard_normal(len(tau_idx))
        u = np.zeros(m)
        u[tau_idx] = r
        d = call(0.3, x, u) - call(0.3, x, np.zeros(m))
        err_in = max(err_in, float(np.max(np.abs(d - G @ r))))
        y = out(0.3, x, np.zeros(m))[read_idx]
        err_out = max(err_out, float(np.max(np.abs(y - x))))
        scale = max(scale, float(np.max(np.abs(x))), float(np.max(np.abs(
            G @ r))))
    ok = err_in <= 1e-7 * scale and err_out <= 1e-9 * scale
    det = (f"at {X.shape[0]} states: max |dx'(tau) - G tau| = {err_in:.3g}, "
           f"max |y_read - x| = {err_out:.3g}")
    return Condition(name, bool(ok), det, True)


def _certify_coupled(sys, region, metric, samples, seed, tol):
    ch = sys.channel
    subject = (f"CoupledSystem {sys.name!r} ('{ch.form}' form, T12 = "
               f"{np.round(ch.T12, 4).tolist()}, T21 = "
               f"{np.round(ch.T21, 4).tolist()})")
    if ch.form not in ("feedback", "tau"):
        why = {"original": "the original wave variables' result is quoted "
               "from [winni00] (Section 2.2), not proved in this paper",
               "negative": "the 'negative' form is only remarked upon "
               "(x1 -> -x2) without a stated condition",
               "scattering": "the scattering form is the teleoperation "
               "(passivity) design, not one of the paper's results"}
        return Certificate(subject, None, False, [], "", [
            f"{_NO_THEOREM} to the '{ch.form}' form: {why[ch.form]}; "
            "Theorem 1 covers the 'feedback' form, Section 2.4 the 'tau' "
            "form"])
    if sys.timing is not None:
        k = next(i for i, tc in enumerate(sys.timing) if tc is not None)
        return Certificate(subject, None, False, [], "", [
            f"{_NO_THEOREM}: channel {k} has a {sys.timing[k].law.kind}; "
            "Theorem 1 and Section 2.4 hold for any constant delays, not "
            "for delays that vary, switch or drop packets (simulate it; "
            "wavecontrol.channel_energy shows whether a scattering channel "
            "stays passive)"])
    if sys.channel_offset:
        return Certificate(subject, None, False, [], "", [
            f"{_NO_THEOREM}: a node has delays of its own; the paper's "
            "subsystems are delay-free"])
    nodes, why = _coupled_parts(sys)
    if nodes is None:
        return Certificate(subject, None, False, [], "", [
            f"{_NO_THEOREM}: {why}"])
    s1, s2 = sys.state_slices
    parts, _ = _region_parts(region, [s1, s2], sys.nstates, samples,
                             seed, "certify")
    forms = [_form_condition(f"node {i + 1}", nd[0], nd[1], nd[2], nd[3],
                             parts[i][0]) for i, nd in enumerate(nodes)]
    f1 = _node_f(nodes[0][0])[0]
    f2 = _node_f(nodes[1][0])[0]
    notes = ["external inputs are held at zero when evaluating f_i",
             "the Jacobian conditions were evaluated at t = 0 (box or given "
             "points) or at the response's times"]
    if ch.form == "feedback":
        G12, G21 = np.asarray(ch.G12), np.asarray(ch.G21)
        if metric is not None:
            if G12.shape != G21.shape or not np.allclose(G12, G21):
                raise ValueError("certify: a metric can be used with the "
                                 "'feedback' form only when G12 = G21 (the "
                                 "coupling is then K (x_j(t-T) - x_i) with "
                                 "K = G G^T / k)")
            K21 = G21 @ G21.T / ch.k21
            K12 = G12 @ G12.T / ch.k12
            conds, semi = _pair_conditions(f1, f2, K21, K12, parts, metric,
                                           tol)
        else:
            conds, semi = _subsystem_conditions(f1, f2, parts, None, tol)
            notes.append("with G12 != G21 or different dimensions the "
                         "coupling is not literally diffusive; the proof of "
                         "Theorem 1 (V' <= 0 in Section 2.3) covers it")
        return _finish(subject, _T1, forms + conds,
                       _SEMI_GUAR if semi else _T1_GUAR, semi, metric,
                       notes)
    # tau form
    if metric is not None:
        raise ValueError("certify: the tau-form condition is stated in the "
                         "identity metric; drop metric")
    conds = []
    for lab, f, G, k, (pts, kw) in (
            ("node 1: G21 G21^T > 2 k21 (df1/dx1)_s", f1, ch.G21, ch.k21,
             parts[0]),
            ("node 2: G12 G12^T > 2 k12 (df2/dx2)_s", f2, ch.G12, ch.k12,
             parts[1])):
        r = tau_form_condition(f, G, k, pts, **kw)
        det = (f"min lambda_min(G G^T - 2 k J_s) = {r.margin:.6g} "
               f"{'> 0' if r.holds else '<= 0'} over {r.npoints} states "
               f"({r.source}); worst x = "
               f"{np.round(r.worst_point, 4).tolist()}, k = {r.k:g}")
        conds.append(Condition(f"tau-form condition, {lab}", r.holds, det,
                               True, r))
    guar = ("the coupled system is asymptotically contracting for any "
            "delays: all solutions converge to a single trajectory; for "
            "time-invariant f_i to a unique equilibrium with G21^T x1 = "
            "G12^T x2 (remote tracking), while the trajectories stay where "
            "the condition was checked")
    notes.append("the paper needs the inequality uniformly on every state "
                 "the trajectories visit; it was evaluated on the region "
                 "given")
    return _finish(subject, "Section 2.4 tau-form stabilisation condition",
                   forms + conds, guar, False, None, notes)


# --------------------------------------------------------------------------
# networks
# --------------------------------------------------------------------------
def _from_check(c: StructureCheck) -> Condition:
    det = c.detail
    if c.offending:
        shown = ", ".join(map(str, c.offending[:8]))
        det += f"; offending: {shown}" + (
            f" (+{len(c.offending) - 8} more)" if len(c.offending) > 8
            else "")
    return Condition(c.name, bool(c.holds), det, False, c)


def _certify_network(net, region, metric):
    if region is not None or metric is not None:
        raise ValueError("certify: region and metric do not apply to a "
                         "Network (its theorems are structural); drop them")
    kind = "discrete-time" if net.isdtime() else "continuous-time"
    subject = (f"Network {net.name!r} ({net.n} nodes, {net.nlinks} links, "
               f"{len(net.leaders)} leaders, {kind})")
    ok, why = _paper_protocol(net)
    if not ok:
        return Certificate(subject, None, False, [], "", [
            f"{_NO_THEOREM}: {why}; Theorems 2-5 are about the linear "
            "consensus protocol x_i' = sum K_ji (x_j(t - T_ji) - x_i)"])
    rep = check_structure(net)
    conds = [_from_check(c) for c in rep.checks]
    if net.link_timing is not None:
        k = next(i for i, tc in enumerate(net.link_timing) if tc is not None)
        return Certificate(subject, None, False, conds, "", [
            f"{_NO_THEOREM}: link {net.links[k].src!r} -> "
            f"{net.links[k].dst!r} has a "
            f"{net.link_timing[k].law.kind}; Theorems 2-5 hold for any "
            "constant delays, not for delays that vary, switch or drop "
            "packets: the structural conditions are listed, agreement is "
            "to be simulated"])
    notes = []
    if rep.details:
        notes.append("supporting checks: " + "; ".join(
            f"{d.name}: {'holds' if d.holds else 'fails'}"
            for d in rep.details))
    theorem = rep.theorem
    guar = rep.conclusion
    kinds = {ld["kind"] for ld in net.leaders}
    if net.leaders and kinds != {"const"}:
        if net.isdtime():
            return Certificate(subject, None, False, conds, "", [
                f"{_NO_THEOREM}: the discrete-time leader version is for a "
                "constant leader x0"])
        theorem = "Theorem 4, time-varying leader remark"
        guar = ("all solutions converge to a single trajectory, which "
                "depends on x0(t) and the delays (a periodic leader gives "
                "followers periodic with the same period); agreement x_i = "
                "x0 is guaranteed only for a constant leader")
    elif rep.holds and not net.isdtime():
        guar = guar.replace("for any delays", "for any constant delays")
        if theorem == "Theorem 3":
            guar += (" (the agreement value depends on the delays and the "
                     "initial history; in general it is not the average)")
    if not rep.holds:
        guar = ("the theorem does not apply, so nothing is guaranteed by it; "
                "the network may still agree (simulate it). Failing: "
                + "; ".join(c.name for c in conds if not c.holds))
    notes.append("structural conditions are exact (gains compared to a "
                 "relative tolerance of 1e-9); delays are constant, as in "
                 "the paper")
    return Certificate(subject, theorem, bool(rep.holds), conds, guar, notes)


# --------------------------------------------------------------------------
# certify
# --------------------------------------------------------------------------
def certify(system_or_network: Any, *, region: Any = None, metric: Any = None,
            samples: int = 200, seed: Any = 0, tol: float = 1e-9
            ) -> Certificate:
    """Apply the paper's results to a diagram and say which one holds.

    Parameters
    ----------
    system_or_network : DiffusionPair, CoupledSystem or Network
        - `DiffusionPair`: Theorem 1 with the coupling-metric remark (each
          f_i contracting in the metric Theta, each ``Theta K Theta^-1``
          symmetric positive semi-definite, the two gains proportional);
        - `CoupledSystem` (from `wavecontrol.couple`) of the 'feedback'
          form: Theorem 1 (nodes ``x' = f(x, t) + G tau`` contracting in the
          identity metric); of the 'tau' form: the stabilisation condition
          ``G G^T > 2 k (df/dx)_s`` of Section 2.4 for both nodes; other
          forms: no theorem of the paper applies;
        - `Network`: Theorems 2-4 (continuous time) or Theorem 5 (discrete
          time) through `wavecontrol.check_structure`, for the paper's
          integrator agents; other agents: no theorem applies.
        - `SwitchingNetwork`: each mode certified as a `Network`; agreement
          under switching is certified only for delay-free modes that all
          meet Theorem 2 (a common metric), never with delays (see
          `contraction.switched`).

        Links or channels with timing laws (time-varying, switched,
        sampled delays) are outside the paper's theorems: the certificate
        says so.
    region : tuple, array_like or TimeResponseData, optional
        Where the Jacobian conditions are evaluated (required for a pair or
        a coupled system, refused for a network): a box ``(lower, upper)``
        over all states of the pair or coupled system (state order: node 1
        then node 2), sampled; an ``(N, nstates)`` array of states; or a
        response of the system (its visited states).
    metric : array_like, optional
        A constant invertible Theta for the coupling-metric condition (a
        `DiffusionPair`, or a 'feedback' coupled system with G12 = G21).
        Default: the identity.
    samples : int, optional
        Random samples of a box (plus its corners), default 200.
    seed : int, Generator or None, optional
        Seed of the box sampling (default 0: reproducible).
    tol : float, optional
        Relative tolerance under which a contraction rate counts as zero
        (semi-contraction), default 1e-9.

    Returns
    -------
    Certificate
        `theorem`, `holds`, `conditions` (name, holds, detail, sampled),
        `guarantee`, `notes`; readable ``str``.

    Raises
    ------
    TypeError
        For an argument of the wrong type (an unknown subject that is not
        a python-control or wavecontrol object, a region that is not a box,
        array or response, a callable metric).
    ValueError
        For bad values (region of the wrong size, a metric where none
        applies, a non-positive tol or samples).

    Notes
    -----
    What is not proven: conditions on Jacobians hold at the evaluated
    states only (``sampled=True``); a box is explored by samples and
    corners, and the time-dependence of f is not explored (the Jacobians
    are evaluated at t = 0, or at the response's times).  Subsystems whose
    largest symmetric-part eigenvalue is zero (semi-contracting, like the
    paper's mass-spring-dampers in the identity metric) are accepted, as
    the paper does in its D-control example, but the guarantee is then
    only that V does not increase.  Failing a condition is not a proof of
    instability.  Node forms of a coupled system (``f + G tau``, the
    channel reading the state) are checked numerically at a few states.
    Any python-control system or DelaySystem that is none of the above
    gets a "no theorem of the paper applies" certificate.
    """
    if isinstance(tol, (bool, np.bool_)) or not isinstance(
            tol, (int, float, np.floating, np.integer)):
        raise TypeError(f"certify: tol must be a number; got {tol!r}")
    if not np.isfinite(tol) or tol < 0:
        raise ValueError(f"certify: tol must be finite and >= 0; got {tol}")
    if isinstance(samples, (bool, np.bool_)) or not isinstance(
            samples, (int, np.integer)):
        raise TypeError(f"certify: samples must be an integer; got "
                        f"{samples!r}")
    if samples < 1:
        raise ValueError(f"certify: samples must be >= 1; got {samples}")
    if metric is not None and callable(metric):
        raise TypeError("certify: metric must be a constant matrix Theta")
    obj = system_or_network
    if isinstance(obj, SwitchingNetwork):
        if region is not None or metric is not None:
            raise ValueError("certify: region and metric do not apply to a "
                             "SwitchingNetwork; drop them")
        return certify_switching(obj, [certify(q) for q in obj.modes])
    if isinstance(obj, Network):
        return _certify_network(obj, region, metric)
    if isinstance(obj, DiffusionPair):
        return _certify_pair(obj, region, metric, samples, seed, tol)
    if isinstance(obj, CoupledSystem):
        return _certify_coupled(obj, region, metric, samples, seed, tol)
    if isinstance(obj, ct.InputOutputSystem):
        if region is not None or metric is not None:
            raise ValueError("certify: region and metric apply to a "
                             "DiffusionPair or a CoupledSystem only")
        what = ("DelaySystem" if isinstance(obj, DelaySystem) else
                type(obj).__name__)
        return Certificate(f"{what} {obj.name!r}", None, False, [], "", [
            f"{_NO_THEOREM}: its structure is not recognised; build it "
            "with wavecontrol.couple (two subsystems through a wave "
            "channel), describe it as a DiffusionPair, or as a Network"])
    raise TypeError(f"certify: expected a DiffusionPair, CoupledSystem, "
                    f"Network or python-control system; got "
                    f"{type(obj).__name__}")
