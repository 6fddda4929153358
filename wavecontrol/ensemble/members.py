"""The members of an ensemble: built from a builder and points, taken as
delayed systems, checked to share one structure, and sorted into the way
their cores are evaluated (linear, vectorised, loop)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import control as ct

from ..core.delaysys import DelaySystem
from ..sweep_points import _normalise_points
from .stacked import Broadcast

__all__: list[str] = []


def build_members(build, points) -> tuple[tuple, list[dict]]:
    """(members, points) from a builder and points (a list of dicts or a
    dict of axes, as `sweep` takes them)."""
    if not callable(build):
        raise TypeError("ensemble: build must be a callable build(**point) "
                        f"returning a system; got {type(build).__name__}")
    pts = _normalise_points(points, None, None)
    members = []
    for i, p in enumerate(pts):
        try:
            members.append(build(**p))
        except Exception as exc:
            raise type(exc)(f"ensemble: build(**points[{i}]) with "
                            f"{p!r} failed: {exc}") from exc
    return tuple(members), pts


def as_delay_system(m, i: int) -> DelaySystem:
    """Member i as a DelaySystem (a python-control system: no channels)."""
    if isinstance(m, DelaySystem):
        return m
    if isinstance(m, ct.TransferFunction):
        try:
            return DelaySystem(ct.ss(m), [])
        except ValueError as exc:
            raise ValueError(f"ensemble: member {i} ('{m.name}') has no "
                             f"state-space form: {exc}; give proper "
                             "transfer functions") from exc
    if isinstance(m, ct.InputOutputSystem):
        return DelaySystem(m, [])
    raise TypeError(f"ensemble: member {i} is a {type(m).__name__}; give "
                    "delayed systems or python-control systems (a Network: "
                    "its vectorised() system)")


def check_structure(systems) -> None:
    """Refuse members that differ from member 0 in their signals."""
    s0 = systems[0]
    checks = (("number of inputs", lambda s: s.ninputs),
              ("number of outputs", lambda s: s.noutputs),
              ("input names", lambda s: list(s.input_labels)),
              ("output names", lambda s: list(s.output_labels)),
              ("time base (dt)", lambda s: s.dt))
    first = [get(s0) for _, get in checks]
    for i, s in enumerate(systems[1:], start=1):
        for (what, get), a in zip(checks, first):
            b = get(s)
            if a != b:
                raise ValueError(
                    f"ensemble: member {i} ('{s.name}') differs from member "
                    f"0 ('{s0.name}') in its {what}: {b!r} instead of "
                    f"{a!r}; the members must be variants of one diagram "
                    "(same inputs and outputs, by number and name)")


def _linearised(s: DelaySystem, i: int):
    """(A, B, C, D) of member i's core, which must be affine: taken at
    the origin (python-control's linearize) and checked at two random
    points."""
    core = s.core
    nu = core.ninputs
    lin = ct.linearize(core, np.zeros(core.nstates), np.zeros(nu))
    A, B, C, D = (np.asarray(M, float) for M in (lin.A, lin.B, lin.C,
                                                  lin.D))
    rng = np.random.default_rng(7)
    from ..sim.evaluator import core_evaluator
    ro, _ = core_evaluator(core)
    for _ in range(2):
        x = rng.standard_normal(core.nstates)
        uw = rng.standard_normal(nu)
        f, yz = ro(0.37, x, uw[:s.ninputs], uw[s.ninputs:])
        fl, yl = A @ x + B @ uw, C @ x + D @ uw
        if not (np.allclose(f, fl, rtol=1e-6, atol=1e-8)
                and np.allclose(yz, yl, rtol=1e-6, atol=1e-8)):
            raise ValueError(
                f"ensemble: linear=True, but the core of member {i} "
                f"('{s.name}') is not affine (its derivative or outputs at "
                "a random point differ from its linearisation at the "
                "origin); drop linear=True to evaluate it as it is")
    return A, B, C, D


def _is_linear(s: DelaySystem) -> bool:
    return isinstance(s.core, ct.StateSpace)


def check_flags(linear, vectorised) -> None:
    """Refuse `ensemble`'s linear/vectorised of the wrong type or both."""
    for flag, name in ((linear, "linear"), (vectorised, "vectorised")):
        if flag is not None and not isinstance(flag, (bool, np.bool_)):
            raise TypeError(f"ensemble: {name} must be True, False or None; "
                            f"got {flag!r}")
    if linear and vectorised:
        raise ValueError("ensemble: give linear=True or vectorised=True, not "
                         "both (linear cores are stacked as sparse matrices)")


def choose_kind(systems, linear, vectorised):
    """('linear', mats) | ('vectorised', Broadcast) | ('loop', None)."""
    check_flags(linear, vectorised)
    if linear is not False and all(_is_linear(s) for s in systems):
        return "linear", [tuple(np.asarray(M, float) for M in
                                (s.core.A, s.core.B, s.core.C, s.core.D))
                          for s in systems]
    if linear:
        return "linear", [_linearised(s, i) for i, s in enumerate(systems)]
    if vectorised:
        return "vectorised", _broadcast(systems)
    return "loop", None


def _same_function(f, g) -> bool:
    """f and g compute the same: the same object, or functions of the same
    code (e.g. lambdas of one builder) with equal defaults and closures
    holding the same values (numbers compared by value, others by
    identity)."""
    if f is g:
        return True
    cf, cg = getattr(f, "__code__", None), getattr(g, "__code__", None)
    if cf is None or cf is not cg or f.__defaults__ != g.__defaults__:
        return False
    for a, b in zip(f.__closure__ or (), g.__closure__ or ()):
        va, vb = a.cell_contents, b.cell_contents
        if va is vb:
            continue
        if isinstance(va, (int, float, str, np.number)) and \
                type(va) is type(vb) and va == vb:
            continue
        return False
    return True


def _broadcast(systems) -> Broadcast:
    """The checked `Broadcast` of members that are one nlsys model."""
    c0 = systems[0].core
    if type(c0) is not ct.NonlinearIOSystem:
        raise ValueError(
            "ensemble: vectorised=True needs members whose cores are one "
            f"control.nlsys (member 0's is a {type(c0).__name__}); build "
            "the diagram as one nlsys (with DelaySystem(core, delays)) or "
            "drop vectorised=True to evaluate the members in a loop")
    for i, s in enumerate(systems):
        c = s.core
        why = None
        if type(c) is not ct.NonlinearIOSystem:
            why = f"its core is a {type(c).__name__}"
        elif not (_same_function(c.updfcn, c0.updfcn)
                  and _same_function(c.outfcn, c0.outfcn)):
            why = "its core has other update/output functions"
        elif (c.nstates, s.nchannels) != (c0.nstates, systems[0].nchannels):
            why = "it has other numbers of states or channels"
        elif sorted(c.params) != sorted(c0.params):
            why = "its parameters have other names"
        elif not all(isinstance(v, (int, float, np.number)) and not
                     isinstance(v, bool) for v in c.params.values()):
            why = "a parameter is not a number"
        if why:
            raise ValueError(
                f"ensemble: vectorised=True, but member {i} ('{s.name}') "
                f"is not the same model as member 0: {why}; the members "
                "must share one nlsys's functions and differ in their "
                "numeric params only")
    bc = Broadcast(systems)
    why = bc.check()
    if why:
        raise ValueError(
            f"ensemble: vectorised=True, but the model's functions do not "
            f"broadcast over members ({why}): make updfcn/outfcn accept "
            "states of shape (nstates, N), inputs (ninputs, N) and each "
            "parameter an array of N values, or drop vectorised=True")
    return bc


def check_points(points, n) -> list[dict] | None:
    """Points given beside members: a list of n dicts, or None."""
    if points is None:
        return None
    if isinstance(points, Mapping) or not isinstance(points, Sequence) or \
            isinstance(points, str):
        raise TypeError("ensemble: with a list of systems, points must be a "
                        "list of dicts (one per member) or None")
    pts = list(points)
    if len(pts) != n:
        raise ValueError(f"ensemble: points must be {n} dicts, one per "
                         f"member; got {len(pts)} entries")
    for i, p in enumerate(pts):
        if not isinstance(p, Mapping):
            raise TypeError(f"ensemble: points[{i}] must be a dict of the "
                            f"member's parameters; got {type(p).__name__}")
    return [dict(p) for p in pts]


def normalise_systems(systems: Any) -> tuple:
    if isinstance(systems, (DelaySystem, ct.InputOutputSystem)) or \
            not isinstance(systems, Sequence) or isinstance(systems, str):
        raise TypeError("ensemble: give a list of systems, or a builder "
                        "and points: ensemble(build, points)")
    members = tuple(systems)
    if not members:
        raise ValueError("ensemble: the list of systems is empty")
    return members
