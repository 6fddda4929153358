"""Block-diagram algebra of delayed systems, exact through the LFT form.

Each operation of python-control's algebra -- series (``*``), parallel
sum and difference (``+``, ``-``), negation, feedback -- is built here as
the ``(core, delays)`` pair of its result: the operands' cores joined by
`join.join`, their delay channels carried over unchanged.  No delay is
approximated.  Operands may be delayed systems (anything with ``core`` and
``delays``, see `join.lft_parts`), python-control systems (``ct.tf``,
``ct.ss``, ``ct.nlsys``), scalars and numpy arrays (static gains).  The
class that wraps the pair (`DelaySystem`, or a subclass) lives above this
module and is not imported here.

Names follow one rule: series keeps the inputs of the system applied first
and the outputs of the one applied last; parallel and feedback keep those
of the first operand (of the second if the first is a gain); a scalar gain
takes the names of the signals it scales; a matrix gain has python-control's
defaults ``u[i]`` / ``y[i]``.  The result gets python-control's generated
name ``sys[k]``.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np
import control as ct

from .arrays import real_array
from .join import close, join, lft_parts

__all__: list[str] = []

#: python-control's wording of its dimension errors (StateSpace.__mul__,
#: StateSpace.__add__, NonlinearIOSystem.__sub__ / feedback, array gains),
#: with the sizes appended
_MUL = "can't multiply systems with incompatible inputs and outputs"
_ADD = "can't add systems with incompatible inputs and outputs"
_SUB = ("can't subtract systems with incompatible numbers of inputs or "
        "outputs")
_FBK = "Can't connect systems with incompatible inputs and outputs"
_ARRAY = "array has incompatible shape"


def is_operand(x) -> bool:
    """Whether the algebra takes `x` (else the operators return
    NotImplemented, so that Python tries the other operand)."""
    return (lft_parts(x) is not None or isinstance(x, ct.InputOutputSystem)
            and not isinstance(x, ct.FrequencyResponseData)
            or _is_scalar(x) or isinstance(x, np.ndarray))


def _is_scalar(x) -> bool:
    return isinstance(x, (numbers.Number, np.number)) and not isinstance(
        x, (bool, np.bool_))


@dataclass
class _Block:
    """One operand: its system (or None for a gain still to size) and its
    external signals."""
    sys: Any                     # a DelaySystem, a python-control system
    nu: int
    ny: int
    inputs: list
    outputs: list
    gain: float | np.ndarray | None = None   # the scalar or matrix, gains

    @property
    def is_gain(self) -> bool:
        return self.gain is not None

    def label(self) -> str:
        if self.is_gain:
            return f"a gain of shape ({self.ny}, {self.nu})"
        return f"'{self.sys.name}' ({self.nu} inputs, {self.ny} outputs)"


def _block(x, where: str) -> _Block:
    parts = lft_parts(x)
    if parts is not None:
        core, tau = parts
        return _Block(x, core.ninputs - tau.size, core.noutputs - tau.size,
                      list(x.input_labels), list(x.output_labels))
    if isinstance(x, ct.TransferFunction):
        x = ct.ss(x, name=x.name, inputs=x.input_labels,
                  outputs=x.output_labels)
    if isinstance(x, ct.NonlinearIOSystem):          # includes StateSpace
        if x.ninputs is None or x.noutputs is None or x.nstates is None:
            raise ValueError(f"{where}: system '{x.name}' must define its "
                             "numbers of inputs, outputs and states")
        return _Block(x, x.ninputs, x.noutputs, list(x.input_labels),
                      list(x.output_labels))
    if _is_scalar(x):
        if isinstance(x, (complex, np.complexfloating)):
            raise TypeError(f"{where}: a gain must be real; got {x!r}")
        if not np.isfinite(float(x)):
            raise ValueError(f"{where}: a gain must be finite; got {x!r}")
        return _Block(None, 0, 0, [], [], gain=float(x))
    if isinstance(x, np.ndarray):
        K = np.atleast_2d(real_array(x, f"{where} gain"))
        if K.ndim != 2:
            raise ValueError(f"{where}: a matrix gain must be 2-D; got shape "
                             f"{K.shape}")
        if not np.all(np.isfinite(K)):
            raise ValueError(f"{where}: a matrix gain must be finite; got "
                             f"{np.array2string(K, threshold=20)}")
        return _Block(None, K.shape[1], K.shape[0],
                      [f"u[{i}]" for i in range(K.shape[1])],
                      [f"y[{i}]" for i in range(K.shape[0])], gain=K)
    raise TypeError(
        f"{where}: expected a delayed system, a python-control system "
        f"(control.tf, control.ss, control.nlsys), a number or a numpy array; "
        f"got {type(x).__name__}")


def _sized(b: _Block, nu: int, ny: int, labels_in, labels_out, message,
           other: _Block, *, fill=False) -> _Block:
    """A gain block as a static system of size (ny, nu): a scalar k is k I
    (k everywhere with `fill`, as python-control's sums), named after the
    signals it faces; a matrix must have that shape."""
    gain = b.gain
    if gain is None:                   # not a gain
        return b
    if np.ndim(gain) == 0:
        if fill:
            K = np.full((ny, nu), gain)
        elif nu != ny:
            raise ValueError(f"{message}: a scalar gain k stands for k I, "
                             f"but {other.label()} needs a {ny} x {nu} gain")
        else:
            K = gain * np.eye(nu)
        inputs, outputs = list(labels_in), list(labels_out)
    else:
        K = np.asarray(gain)             # already the 2-D array
        if K.shape != (ny, nu):
            need = [f"{n} {side}" for n, m, side in
                    ((ny, K.shape[0], "rows"), (nu, K.shape[1], "columns"))
                    if n != m]
            raise ValueError(f"{_ARRAY}: {other.label()} needs a gain with "
                             f"{' and '.join(need)}; got shape {K.shape}")
        inputs, outputs = b.inputs, b.outputs
    sys = ct.ss(np.zeros((0, 0)), np.zeros((0, nu)), np.zeros((ny, 0)), K,
                inputs=inputs, outputs=outputs, name="gain", dt=None)
    return _Block(sys, nu, ny, inputs, outputs)


def _both_gains(a: _Block, b: _Block, what: str):
    if a.is_gain and b.is_gain:
        raise TypeError(f"{what} of two gains: at least one operand must be "
                        "a system")


def series(first, then):
    """``(core, delays)`` of ``then * first``: `first`'s outputs drive
    `then`'s inputs."""
    f, t = _block(first, "series"), _block(then, "series")
    _both_gains(f, t, "series")
    # a matrix gain keeps its free side: its inputs first, its outputs after
    if f.is_gain:
        f = _sized(f, t.nu if np.ndim(f.gain) == 0 else f.nu, t.nu,
                   t.inputs, t.inputs, _MUL, t)
    if t.is_gain:
        t = _sized(t, f.ny, f.ny if np.ndim(t.gain) == 0 else t.ny,
                   f.outputs, f.outputs, _MUL, f)
    if t.nu != f.ny:
        raise ValueError(f"{_MUL}: {t.label()} after {f.label()}")
    nu, ny = f.nu + t.nu, f.ny + t.ny
    connect = np.zeros((nu, ny))
    connect[f.nu:, :f.ny] = np.eye(t.nu)
    inmap = np.zeros((nu, f.nu))
    inmap[:f.nu] = np.eye(f.nu)
    outmap = np.zeros((t.ny, ny + nu))
    outmap[:, f.ny:ny] = np.eye(t.ny)
    return join([f.sys, t.sys], connect, inmap, outmap, inputs=f.inputs,
                outputs=t.outputs)


def parallel(sys1, sys2, sign=1.0):
    """``(core, delays)`` of ``sys1 + sign * sys2`` (both fed the same
    inputs, outputs added)."""
    a, b = _block(sys1, "parallel"), _block(sys2, "parallel")
    _both_gains(a, b, "parallel")
    msg = _ADD if sign > 0 else _SUB
    first_is_gain = a.is_gain
    if a.is_gain:
        a = _sized(a, b.nu, b.ny, b.inputs, b.outputs, msg, b, fill=True)
    if b.is_gain:
        b = _sized(b, a.nu, a.ny, a.inputs, a.outputs, msg, a, fill=True)
    if (a.nu, a.ny) != (b.nu, b.ny):
        raise ValueError(f"{msg}: {a.label()} and {b.label()}")
    names = b if first_is_gain else a
    nu, ny = a.nu + b.nu, a.ny + b.ny
    inmap = np.vstack([np.eye(a.nu), np.eye(a.nu)])
    outmap = np.zeros((a.ny, ny + nu))
    outmap[:, :a.ny] = np.eye(a.ny)
    outmap[:, a.ny:ny] = sign * np.eye(a.ny)
    return join([a.sys, b.sys], np.zeros((nu, ny)), inmap, outmap,
                inputs=names.inputs, outputs=names.outputs)


def negate(sys):
    """``(core, delays)`` of ``-sys`` (names kept)."""
    a = _block(sys, "negate")
    if a.is_gain:
        raise TypeError("negate: the operand must be a system")
    outmap = np.zeros((a.ny, a.ny + a.nu))
    outmap[:, :a.ny] = -np.eye(a.ny)
    return join([a.sys], np.zeros((a.nu, a.ny)), np.eye(a.nu), outmap,
                inputs=a.inputs, outputs=a.outputs)


def feedback(sys1, sys2=1, sign=-1):
    """``(core, delays)`` of the loop ``y = sys1(u + sign * sys2(y))``.

    A loop of direct feedthroughs is closed exactly when all cores are
    linear (refused when ill-posed, ``I - sign D2 D1`` singular); with a
    nonlinear core python-control solves it when the result is evaluated.
    """
    if not _is_scalar(sign) or np.iscomplexobj(sign) or \
            not np.isfinite(sign):
        raise TypeError(f"feedback: sign must be a finite real number; got "
                        f"{sign!r}")
    a, b = _block(sys1, "feedback"), _block(sys2, "feedback")
    _both_gains(a, b, "feedback")
    if a.is_gain:
        a = _sized(a, b.ny, b.nu, [f"u[{i}]" for i in range(b.ny)],
                   [f"y[{i}]" for i in range(b.nu)], _FBK, b)
    if b.is_gain:
        b = _sized(b, a.ny, a.nu, a.outputs, a.inputs, _FBK, a)
    if a.nu != b.ny or a.ny != b.nu:
        raise ValueError(f"{_FBK}: {a.label()} in the forward path, "
                         f"{b.label()} in the feedback path")
    nu, ny = a.nu + b.nu, a.ny + b.ny
    connect = np.zeros((nu, ny))
    connect[:a.nu, a.ny:] = float(sign) * np.eye(a.nu)
    connect[a.nu:, :a.ny] = np.eye(b.nu)
    inmap = np.zeros((nu, a.nu))
    inmap[:a.nu] = np.eye(a.nu)
    outmap = np.zeros((a.ny, ny + nu))
    outmap[:, :a.ny] = np.eye(a.ny)
    return join([a.sys, b.sys], connect, inmap, outmap, inputs=a.inputs,
                outputs=a.outputs)


def close_channels(sys, channels) -> Any:
    """The core of `sys` with the delay channels `channels` closed by
    direct connections (w_k = z_k: a zero delay); its other channels stay,
    in their order, after the external signals.  A linear core is closed
    exactly (an ill-posed loop through the closed channels is refused);
    a nonlinear one is left to python-control's interconnection, which
    solves the loop when evaluated."""
    core, tau = lft_parts(sys)
    m = tau.size
    nu, ny = core.ninputs - m, core.noutputs - m
    closed = np.zeros(m, dtype=bool)
    closed[np.asarray(channels, dtype=int)] = True
    connect = np.zeros((core.ninputs, core.noutputs))
    for k in np.flatnonzero(closed):
        connect[nu + k, ny + k] = 1.0
    inmap = np.zeros((core.ninputs, nu))
    inmap[:nu] = np.eye(nu)
    outmap = np.zeros((ny, core.noutputs + core.ninputs))
    outmap[:, :ny] = np.eye(ny)
    keep = [(0, nu + k, ny + k) for k in np.flatnonzero(~closed)]
    return close([core], keep, connect, inmap, outmap,
                 inputs=list(core.input_labels[:nu]),
                 outputs=list(core.output_labels[:ny]),
                 states=list(core.state_labels), dt=core.dt,
                 name=core.name, exact=True)


def refuse_operand(op: str, sys, other) -> None:
    """A TypeError for an operand of a kind the algebra never takes
    (strings, lists, booleans, None, ...), naming its type and what is
    accepted; returns quietly for other kinds (the operator then returns
    NotImplemented, so that the other operand may handle it)."""
    if isinstance(other, (str, bytes, list, tuple, dict, set, bool,
                          np.bool_, type(None))):
        hint = (" (for a matrix gain pass a 2-D numpy array, e.g. "
                "np.array([[1, 2]]))" if isinstance(other, (list, tuple))
                else "")
        raise TypeError(
            f"unsupported operand for {op} with '{sys.name}': "
            f"{type(other).__name__} {other!r:.60}; the block-diagram "
            "algebra takes delayed systems, python-control systems "
            "(control.tf, control.ss, control.nlsys), real numbers and "
            f"numpy arrays{hint}")


def inverse(sys):
    """``(core, delays)`` of ``sys^-1``, exact: the LFT whose external
    inputs are `sys`'s outputs and whose outputs are its inputs.

    With the core ``y = C1 x + D11 u + D12 w`` and D11 invertible,
    ``u = D11^-1 (y - C1 x - D12 w)``; substituted in the state and
    channel equations it gives the inverse's core, with the same delay
    channels.  The feedthrough D11 is the system's instantaneous gain (the
    delayed channels carry only past values), so the inverse is proper
    exactly when D11 is invertible.
    """
    a = _block(sys, "inverse")
    if a.is_gain:
        raise TypeError("inverse: the operand must be a system")
    parts = lft_parts(a.sys)
    core, tau = parts if parts is not None else (a.sys, np.zeros(0))
    name = a.sys.name
    if not isinstance(core, ct.StateSpace):
        raise TypeError(
            f"the inverse of '{name}' needs a linear core (a state space); "
            "linearise it first (wavecontrol.linearize), or write the loop "
            "with wavecontrol.feedback")
    if a.nu != a.ny:
        raise ValueError(f"only a square system has an inverse; '{name}' "
                         f"has {a.nu} inputs and {a.ny} outputs")
    nu, ny = a.nu, a.ny
    A, B, C, D = (np.asarray(core.A, float), np.asarray(core.B, float),
                  np.asarray(core.C, float), np.asarray(core.D, float))
    D11 = D[:ny, :nu]
    if not np.all(np.isfinite(D)) or (nu and np.linalg.cond(D11) > 1e12) \
            or nu == 0:
        raise ValueError(
            f"'{name}' has no invertible feedthrough (its direct gain from "
            f"input to output is {np.array2string(D11, precision=4)}), so "
            "its inverse is improper, not a system; a closed loop "
            "L/(1 + L) is wavecontrol.feedback(L, 1)")
    K = np.linalg.inv(D11)
    B1, B2, C1, C2 = B[:, :nu], B[:, nu:], C[:ny], C[ny:]
    D12, D21, D22 = D[:ny, nu:], D[ny:, :nu], D[ny:, nu:]
    # inputs [y; w] -> outputs [u; z]
    Ai = A - B1 @ K @ C1
    Bi = np.hstack([B1 @ K, B2 - B1 @ K @ D12])
    Ci = np.vstack([-K @ C1, C2 - D21 @ K @ C1])
    Di = np.block([[K, -K @ D12], [D21 @ K, D22 - D21 @ K @ D12]])
    new = ct.ss(Ai, Bi, Ci, Di, core.dt,
                inputs=list(a.outputs) + list(core.input_labels[nu:]),
                outputs=list(a.inputs) + list(core.output_labels[ny:]),
                states=list(core.state_labels))
    return new, tau


def power(sys, k):
    """``sys ** k`` for an integer k: repeated series (k > 0), the unit
    gain of `sys`'s size with its signal names (k = 0), the inverse's
    power (k < 0)."""
    if not isinstance(k, numbers.Integral) or isinstance(k, (bool,
                                                             np.bool_)):
        raise TypeError(f"'{sys.name}' ** {k!r}: the exponent must be an "
                        "integer (a power is a series of copies)")
    if sys.ninputs != sys.noutputs:
        raise ValueError(f"'{sys.name}' ** {k}: only a square system has "
                         f"powers; it has {sys.ninputs} inputs and "
                         f"{sys.noutputs} outputs")
    k = int(k)
    if k == 0:
        n = sys.ninputs
        one = ct.ss(np.zeros((0, 0)), np.zeros((0, n)), np.zeros((n, 0)),
                    np.eye(n), sys.dt, inputs=sys.input_labels,
                    outputs=sys.output_labels)
        return type(sys)._from_parts(one, np.zeros(0))
    base = sys if k > 0 else type(sys)._from_parts(*inverse(sys))
    out = base
    for _ in range(abs(k) - 1):
        out = type(sys)._from_parts(*series(base, out))
    return out
