"""Operating points and linearisation of delayed systems:
`find_operating_point` and `linearize`.

At steady state every delay is the identity (``w = z``): an operating point
of a delayed system is one of its core with every channel closed by the
identity, and the linearisation keeps the delays around the linearised
core.  `linearize` returns a `LinearDelaySystem`; the linearisation itself
(`lft._linearize_core`) is shared with the analyses, which linearise a
non-linear system given an operating point.
"""

from __future__ import annotations

from typing import Any
from numpy.typing import ArrayLike

import numpy as np
import control as ct
from control.nlsys import OperatingPoint

from ..core.delaysys import DelaySystem
from .lft import (_call, _check_kwargs, _is_delay_system, _linearize_core,
                  _linearized_name, _solve_channels, _SingularChannels,
                  _vector)
from .system import LinearDelaySystem

__all__ = ["linearize", "find_operating_point"]


def _closed_core(sys):
    """Delay-free equivalent of a DelaySystem: every channel closed by the
    identity (w = z), the algebraic loop solved at each evaluation."""
    core, m = sys.core, int(sys.nchannels if hasattr(sys, "nchannels")
                            else len(sys.delays))
    nu, ny = core.ninputs - m, core.noutputs - m
    cache = {}

    def _w(t, x, u, params):
        key = (t, x.tobytes(), u.tobytes(), id(params))
        if key not in cache:
            cache.clear()
            cache[key] = _solve_channels(core, m, t, x, u, params,
                                         "find_operating_point")
        return cache[key]

    def _u(u):
        return np.zeros(0) if nu == 0 else np.asarray(u, float).reshape(-1)

    def upd(t, x, u, params):
        x, u = np.asarray(x, float).reshape(-1), _u(u)
        return _call(core.dynamics, core, t, x,
                     np.concatenate([u, _w(t, x, u, params)]), params)

    def out(t, x, u, params):
        x, u = np.asarray(x, float).reshape(-1), _u(u)
        y = _call(core.output, core, t, x,
                  np.concatenate([u, _w(t, x, u, params)]), params)
        return np.asarray(y).reshape(-1)[:ny]

    return ct.nlsys(upd, out, inputs=core.input_labels[:nu],
                    outputs=core.output_labels[:ny],
                    states=core.state_labels, dt=core.dt,
                    name=f"{getattr(sys, 'name', 'sys')}$steady")


def _joint_core(sys):
    """The core with the channel values as extra unknowns: states
    ``[x; w]``, dynamics ``[f(x, [u; w]); g(x, [u; w]) - w]``, outputs y.
    Its equilibria are the steady states of `sys` with their channel
    values (for singular channel equations, where `_closed_core` fails)."""
    core, m = sys.core, int(len(sys.delays))
    n, nu, ny = core.nstates, core.ninputs - m, core.noutputs - m

    def _split(xa, u):
        xa = np.asarray(xa, float).reshape(-1)
        u = np.zeros(0) if nu == 0 else np.asarray(u, float).reshape(-1)
        return xa[:n], np.concatenate([u, xa[n:]]), xa[n:]

    def upd(t, xa, u, params):
        x, uw, w = _split(xa, u)
        dx = np.asarray(_call(core.dynamics, core, t, x, uw, params),
                        float).reshape(-1)
        z = np.asarray(_call(core.output, core, t, x, uw, params),
                       float).reshape(-1)[ny:]
        return np.concatenate([dx, z - w])

    def out(t, xa, u, params):
        x, uw, _ = _split(xa, u)
        return np.asarray(_call(core.output, core, t, x, uw, params),
                          float).reshape(-1)[:ny]

    return ct.nlsys(upd, out, inputs=core.input_labels[:nu],
                    outputs=core.output_labels[:ny],
                    states=list(core.state_labels)
                    + [f"w$[{k}]" for k in range(m)], dt=core.dt,
                    name=f"{getattr(sys, 'name', 'sys')}$steady_joint")


def _find_joint(sys, initial_state, inputs, outputs, t, params,
                channel_values, kwargs):
    """find_operating_point of `_joint_core`; returns an OperatingPoint
    over the states of `sys` with the attribute ``channel_values``."""
    core, m = sys.core, int(len(sys.delays))
    n = core.nstates
    kw = dict(kwargs)
    if "x0" in kw:
        initial_state = kw.pop("x0")
    x0 = _vector(initial_state, n, "initial_state", "find_operating_point")
    w0 = _vector(channel_values, m, "channel_values", "find_operating_point")
    if kw.get("dx0") is not None:
        kw["dx0"] = np.concatenate([
            _vector(kw["dx0"], n, "dx0", "find_operating_point"),
            np.zeros(m)])
    op = ct.find_operating_point(_joint_core(sys), np.concatenate([x0, w0]),
                                 inputs, outputs, t=t, params=params, **kw)
    states = None if op.states is None else np.asarray(op.states)[:n]
    chan = None if op.states is None else np.asarray(op.states)[n:]
    res = OperatingPoint(states, op.inputs, op.outputs, op.result,
                         return_outputs=op.return_outputs,
                         return_result=op.return_result)
    res.channel_values = chan
    return res


def find_operating_point(sys: Any, initial_state: ArrayLike = 0.,
                         inputs: Any = None, outputs: Any = None, t: float = 0,
                         params: dict[str, Any] | None = None, *,
                         channel_values: ArrayLike | None = None,
                         **kwargs: Any) -> ct.OperatingPoint:
    """Find an operating point (equilibrium) of a delayed system.

    At steady state every delay is the identity, ``w = z``, so this is
    `control.find_operating_point` applied to the delay-free equivalent of
    the core with each channel closed by the identity (the algebraic channel
    equation ``w = g(x, u, w)`` is solved at each evaluation).  A plain
    python-control system is passed straight to
    `control.find_operating_point`.

    Parameters
    ----------
    sys : DelaySystem, LinearDelaySystem or control.InputOutputSystem
    initial_state (or x0) : array_like
        Initial guess for the state.
    inputs (or u0), outputs (or y0) : array_like, optional
        Fixed input, or desired output (see `control.find_operating_point`).
    t : float, optional
    params : dict, optional
        Parameters passed to the core's update and output functions.
    channel_values : array_like, optional
        Initial guess of the channel values w (one per delay channel).
        Given, states and channel values are solved together (see Notes);
        default: only when the channel equations are singular, from 0.
    **kwargs
        Any other keyword of `control.find_operating_point` (``iu, iy, ix,
        idx, dx0, root_method, root_kwargs, return_outputs,
        return_result``); unknown keywords raise TypeError.

    Returns
    -------
    control.OperatingPoint
        ``states``, ``inputs`` (external u) and ``outputs`` (external y);
        unpacks as ``xeq, ueq`` like python-control's.  It can be passed
        to `linearize`.  When states and channel values were solved
        together it also has ``channel_values`` (the w at steady state),
        which `linearize` then uses.

    Notes
    -----
    The equilibrium does not depend on the delay values.  Its stability
    does: use `wavecontrol.characteristic_roots` on the
    linearisation.

    For a lossless reflecting channel (the 'tau', 'original', 'negative'
    and 'scattering' wave forms) the channel equations ``w = g(x, u, w)``
    alone are singular: the wave that circulates in the channel (the
    channel force) is not fixed by the state, so they cannot be solved at
    each evaluation.  Then (or when `channel_values` is given) the search
    is over states and channel values together, ``f(x, [u; w]) = 0``,
    ``g(x, [u; w]) = w``, with `control.find_operating_point` on that
    larger system (its state indices ``ix``, ``idx`` and ``dx0`` refer to
    the states of `sys`; the channel equations are always imposed).  A
    wave component that no node feeds or reads stays undetermined even so
    (its value stays at the guess if the solver accepts it).
    """
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError("find_operating_point: sys must be a DelaySystem or "
                        f"a python-control system, got {type(sys).__name__}")
    if not _is_delay_system(sys):
        if channel_values is not None:
            raise ValueError("find_operating_point: channel_values given "
                             "for a system without delay channels")
        return ct.find_operating_point(sys, initial_state, inputs, outputs,
                                       t=t, params=params, **kwargs)
    if channel_values is None:
        try:
            return ct.find_operating_point(
                _closed_core(sys), initial_state, inputs, outputs, t=t,
                params=params, **kwargs)
        except _SingularChannels:
            pass                  # lossless reflections: solve w with x
    return _find_joint(sys, initial_state, inputs, outputs, t, params,
                       channel_values, kwargs)


def linearize(sys: Any, xeq: ArrayLike, ueq: ArrayLike | None = None,
              params: dict[str, Any] | None = None, *, t: float = 0,
              name: str | None = None, eps: float = 1e-6,
              weq: ArrayLike | None = None,
              **kwargs: Any) -> LinearDelaySystem:
    """Linearise a delayed system at an operating point.

    A delay is the identity at steady state, so the core is linearised with
    `control.linearize` at ``(xeq, [ueq; weq])`` where ``weq = zeq`` solves
    ``z = g(t, xeq, [ueq; w])`` with ``w = z``; the delays are kept.

    Parameters
    ----------
    sys : DelaySystem, LinearDelaySystem or control.InputOutputSystem
    xeq : array_like or control.OperatingPoint
        State (or operating point) of the linearisation.
    ueq : array_like, optional
        External input (default: from the operating point, else 0).
    params : dict, optional
        Parameters of the core.
    t : float, optional
        Time of the linearisation.
    name : str, optional
        Name of the result (default: ``'<name>$linearized'``).
    eps : float, optional
        Finite-difference step of `control.linearize` for non-linear cores.
    weq : array_like, optional
        Channel values w to linearise at (one per delay channel), instead
        of solving ``w = z``; default: those of an operating point from
        `find_operating_point` that has them, else solved.  Needed when
        the channel equations are singular (lossless reflecting wave
        channels), e.g. the channel outputs z at the end of a settled
        simulation.

    Returns
    -------
    LinearDelaySystem
        For a DelaySystem; a plain `control.StateSpace` for a system
        without delays (what `control.linearize` returns).

    Notes
    -----
    The operating point need not be an equilibrium (as in
    `control.linearize`), but the channel values are always solved from the
    steady-state relation ``w = z``; away from an equilibrium the delayed
    values differ from ``z(t)``, so only equilibria give the exact local
    model of the delayed system.
    """
    _check_kwargs(kwargs, "linearize")
    lin = _linearize_core(sys, xeq, ueq, params, t=t, name=name, eps=eps,
                          weq=weq)
    if not _is_delay_system(sys):
        return lin
    if name is None:
        name = _linearized_name(sys)
    if getattr(sys, "timing", None) is not None:
        # the channels keep their timing laws: a linear core whose
        # frequency-domain analyses are refused (they need constant delays)
        return DelaySystem(lin, sys.channel_delays, name=name)
    return LinearDelaySystem(lin, np.asarray(sys.delays, float), name=name)
