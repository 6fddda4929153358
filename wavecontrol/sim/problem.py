"""The arguments of a simulation as arrays and callables: time points,
inputs, state vectors, histories and their piecewise fits."""

from __future__ import annotations

from math import isfinite as _isfinite
from typing import Callable

import numpy as np

from ..core.arrays import real_array
from .delayed import NODES as _NODES, NODE_TO_COEF as _NODE_TO_COEF

_FLOAT = np.dtype(float)
_ISFINITE = np.isfinite
#: (the ufunc's reduce: np.all's value without its wrapper)
_ALL = np.logical_and.reduce


# --------------------------------------------------------------------------
# argument processing
# --------------------------------------------------------------------------
#: python-control's keyword aliases of the time responses (0.10.2,
#: `control.timeresp`): the argument, its aliases and its legacy names
#: (these warn, as python-control does)
ALIASES: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "timepts": (("T",), ()),
    "inputs": (("U",), ("u",)),
    "initial_state": (("X0",), ("x0",)),
    "return_x": (("return_states",), ()),
}


def resolve_aliases(func: str, named: dict, defaults: dict,
                    kwargs: dict) -> dict:
    """The arguments `named` (name -> value) with python-control's aliases
    in `kwargs` taken in (`defaults`: every argument of `func` and its
    default, which an alias may replace); an argument given twice (by name and alias, or
    by two aliases), or an unknown keyword, is a TypeError naming them."""
    import warnings
    out = dict(named)
    kwargs = dict(kwargs)
    for name, (aliases, legacy) in ALIASES.items():
        if name not in out:
            continue
        given = [] if out[name] is defaults[name] else [name]
        for kw in legacy + aliases:
            if kw not in kwargs:
                continue
            if kw in legacy:
                warnings.warn(f"{func}: {kw!r} is a legacy name; use "
                              f"{name!r} instead", PendingDeprecationWarning,
                              stacklevel=3)
            given.append(kw)
            out[name] = kwargs.pop(kw)
        if len(given) > 1:
            raise TypeError(f"{func}: {name} given twice, as "
                            + " and ".join(repr(g) for g in given)
                            + f"; give it once (python-control's aliases of "
                            f"{name!r}: "
                            + ", ".join(repr(a) for a in aliases + legacy)
                            + ")")
    if kwargs:
        import difflib
        bad = sorted(kwargs)[0]
        known = [n for n in defaults if n != "kwargs"] + [
            a for n, (al, lg) in ALIASES.items()
                               if n in named for a in al + lg]
        near = difflib.get_close_matches(bad, known, n=1)
        raise TypeError(f"{func}() got an unexpected keyword argument "
                        f"{bad!r}" + (f"; did you mean {near[0]!r}?"
                                      if near else ""))
    return out


def _process_timepts(timepts, sys):
    if timepts is None:
        raise TypeError("simulate: timepts is missing: give the times of the "
                        "response, e.g. np.linspace(0, 10, 501) (or T=..., "
                        "python-control's alias)")
    T = real_array(timepts, "timepts")
    if T.ndim != 1 or T.size < 2:
        raise ValueError("timepts must be a 1-D array of at least two "
                         f"increasing times; got shape {T.shape}")
    if not np.all(np.isfinite(T)):
        raise ValueError("timepts must be finite")
    if np.any(np.diff(T) <= 0):
        raise ValueError("timepts must be strictly increasing")
    if sys.isdtime(strict=True):
        dt = 1.0 if sys.dt is True else float(sys.dt)
        steps = np.diff(T) / dt
        if np.any(np.abs(steps - 1) > 1e-9):
            raise ValueError(f"discrete-time system '{sys.name}' (dt = "
                             f"{dt:g}): timepts must be spaced by dt")
    return T


def _checked(fn, n, what, needed):
    """fn(t) as an array of n values, or an error naming `what` and what
    was `needed` (e.g. "'sys' has 2 inputs")."""
    def call(t):
        raw = fn(t)
        # (a float or a float array taken as real_array takes it, without
        # its checks; the message formatted only for an error)
        if type(raw) is float:
            if n == 1 and _isfinite(raw):
                return np.array([raw])
            v = np.array([raw])
        elif type(raw) is np.ndarray and raw.dtype is _FLOAT:
            v = raw.reshape(-1)
        else:
            v = real_array(raw, f"{what}(t) at t = {t:.6g}").reshape(-1)
        if v.size != n:
            raise ValueError(f"{what}(t) returned {v.size} values; "
                             f"{needed}")
        if not _ALL(_ISFINITE(v)):
            raise ValueError(f"{what}(t) returned a non-finite value at "
                             f"t = {t:.6g}: {v}")
        return v
    return call


def _constant(u_const):
    """The inputs as a function of t when they are constant (the same
    array at every call, also with no inputs: an empty one); its
    ``constant`` attribute holds the value, so that the simulator can use
    it for many times at once."""
    def u_of_t(t):
        return u_const
    u_of_t.constant = u_const
    return u_of_t


def _process_inputs(inputs, T, nu, name) -> tuple[Callable, np.ndarray]:
    """Return u(t) and the inputs on the time grid, shape (nu, len(T))."""
    if callable(inputs):
        u_call = _checked(inputs, nu, "inputs", f"'{name}' has {nu} inputs")
        u_call(T[0])
        U = np.column_stack([u_call(t) for t in T]) if nu else \
            np.zeros((0, T.size))
        return u_call, U
    if isinstance(inputs, (list, tuple)) and nu > 1 and len(inputs) == nu:
        rows = []
        for i, v in enumerate(inputs):
            v = real_array(v, f"inputs[{i}]")
            if v.ndim == 0:
                rows.append(np.full(T.size, float(v)))
            elif v.shape == (T.size,):
                rows.append(v)
            else:
                raise ValueError(f"inputs[{i}] must be a scalar or have one "
                                 f"value per time point ({T.size}); got "
                                 f"shape {v.shape}")
        U = np.array(rows)
    else:
        U = real_array(inputs, "inputs")
        if U.ndim == 0:
            U = np.full((nu, T.size), float(U))
        elif U.ndim == 1 and nu == 1 and U.size == T.size:
            U = U.reshape(1, -1)
        elif U.ndim == 1 and U.size == nu:
            U = np.repeat(U[:, None], T.size, axis=1)
        elif U.ndim == 2 and U.shape == (nu, T.size):
            pass
        else:
            raise ValueError(
                f"inputs of shape {U.shape} do not fit '{name}': it has {nu} "
                f"inputs and there are {T.size} time points; give a scalar, "
                f"one value per input, an array of shape ({nu}, {T.size}) or "
                "a callable u(t)")
    if not np.all(np.isfinite(U)):
        raise ValueError("inputs must be finite")
    if nu == 0:
        return _constant(np.empty(0)), U
    if np.all(U == U[:, :1]):
        return _constant(U[:, 0].copy()), U
    slopes = np.diff(U, axis=1) / np.diff(T)

    def u_interp(t):
        # linear interpolation between time points, as python-control does
        j = min(max(int(np.searchsorted(T, t, side="right")) - 1, 0),
                T.size - 2)
        return U[:, j] + slopes[:, j] * (t - T[j])
    return u_interp, U


def _state_vector(v, n, what, unit="states"):
    """`v` as n values: a scalar (broadcast), n values, or a list of
    per-block vectors (concatenated, as python-control takes them)."""
    if isinstance(v, (list, tuple)) and any(np.ndim(e) for e in v
                                             if not isinstance(e, str)):
        v = np.concatenate([real_array(e, what).reshape(-1) for e in v])
    v = real_array(v, what)
    if v.ndim == 0:
        v = np.full(n, float(v))
    v = v.reshape(-1)
    if v.size != n:
        raise ValueError(f"{what} has {v.size} values; the system has {n} "
                         f"{unit} (give a scalar, one value each or a "
                         "list of per-block vectors)")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{what} must be finite")
    return v


def _process_history(history, initial_state, t0, n):
    """Return (phi callable or None-for-constant, constant value, x0)."""
    if history is None:
        x0 = _state_vector(0.0 if initial_state is None else initial_state,
                           n, "initial_state")
        return None, x0, x0
    if callable(history):
        phi = _checked(history, n, "history", f"the system has {n} states")
        h0 = phi(t0)
        if not np.all(np.isfinite(h0)):
            raise ValueError("history(t0) is not finite")
        x0 = h0 if initial_state is None else _state_vector(
            initial_state, n, "initial_state")
        return phi, None, x0
    hc = _state_vector(history, n, "history")
    x0 = hc if initial_state is None else _state_vector(
        initial_state, n, "initial_state")
    return None, hc, x0


def _fit_pieces(fun, a, b, nd, tol, max_pieces=4096):
    """Piecewise quartic fit of fun(s) -> (nd,) on [a, b]: eight equal
    pieces, each halved until its error at two extra points is below tol
    (relative to 1 + |fun|), as long as there are at most `max_pieces`;
    so pieces are short only where fun bends (a history like log t near
    0).  Returns the edges and the coefficients of each piece."""
    def fit(t0, t1):
        vals = np.array([fun(t0 + c * (t1 - t0)) for c in _NODES])
        cf = vals.T @ _NODE_TO_COEF
        err = 0.0
        for c in (0.125, 0.625):
            exact = fun(t0 + c * (t1 - t0))
            approx = cf @ (c ** np.arange(5))
            with np.errstate(invalid="ignore"):
                err = max(err, float(np.max(np.abs(exact - approx)
                                            / (1 + np.abs(exact)))))
        return cf, err

    grid = np.linspace(a, b, 9)
    todo = [(grid[j], grid[j + 1]) for j in range(7, -1, -1)]
    done: list[tuple[float, np.ndarray]] = []
    while todo:
        t0, t1 = todo.pop()
        cf, err = fit(t0, t1)
        mid = 0.5 * (t0 + t1)
        if err <= tol or len(done) + len(todo) + 2 > max_pieces or \
                not t0 < mid < t1:
            done.append((t1, cf))
        else:                       # left half first: edges stay sorted
            todo.extend([(mid, t1), (t0, mid)])
    edges = np.array([a] + [e for e, _ in done])
    return edges, [cf for _, cf in done]
