"""The small pieces every contraction function shares: defaults, argument
checks (real arrays and scalars, the finite-difference step, a metric
matrix), number formatting, and the signed extreme eigenpair of a symmetric
part."""

from __future__ import annotations

import math
from typing import Any, Sequence, Union

import numpy as np
import control as ct

ArrayLike = Union[np.ndarray, Sequence[float], Sequence[Sequence[float]]]
Points = Union[ArrayLike, "tuple[ArrayLike, ArrayLike]", ct.TimeResponseData]

_DEFAULT_SAMPLES = 200
_DEFAULT_FD_STEP = float(np.finfo(float).eps ** (1.0 / 3.0))  # ~6.1e-6
_MAX_COND = 1.0 / (100.0 * np.finfo(float).eps)                # ~4.5e13


# ---------------------------------------------------------------------------
# Formatting
# ---------------------------------------------------------------------------

def _fmt_array(v: np.ndarray) -> str:
    return np.array2string(np.asarray(v, dtype=float), precision=4,
                           suppress_small=True, separator=", ")


def _fmt_mat(m: np.ndarray, indent: str = "    ") -> str:
    return "\n".join(indent + line for line in _fmt_array(m).splitlines())


# ---------------------------------------------------------------------------
# Validation helpers
# ---------------------------------------------------------------------------

def _real_array(value: Any, name: str) -> np.ndarray:
    try:
        is_complex = np.iscomplexobj(value)
    except (TypeError, ValueError):
        is_complex = False        # ragged or odd input: reported below
    if is_complex:
        raise TypeError(f"{name} must be real, got a complex array")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a real numeric array "
                        f"(got {type(value).__name__}: {exc})") from None
    return arr


def _finite(arr: np.ndarray, name: str) -> None:
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite entries: "
                         f"{_fmt_array(arr.ravel()[:12])}")


def _real_scalar(value: Any, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not np.isscalar(value) and \
            np.ndim(value) != 0:
        raise TypeError(f"{name} must be a real number, got {value!r}")
    if np.iscomplexobj(value):
        raise TypeError(f"{name} must be real, got {value!r}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number, got {value!r}") \
            from None
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


def _check_fd_step(fd_step: Any) -> float:
    if fd_step is None:
        return _DEFAULT_FD_STEP
    h = _real_scalar(fd_step, "fd_step")
    if h <= 0:
        raise ValueError(f"fd_step must be > 0 (a relative step, default "
                         f"{_DEFAULT_FD_STEP:.3g}), got {h}")
    return h


def _check_metric_matrix(theta: Any, n: int, name: str, where: str) -> \
        np.ndarray:
    T = _real_array(theta, name)
    if T.ndim != 2 or T.shape[0] != T.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape "
                         f"{T.shape}{where}")
    if T.shape != (n, n):
        raise ValueError(f"{name} must be ({n}, {n}) to match the {n} "
                         f"states, got {T.shape}{where}")
    if not np.all(np.isfinite(T)):
        raise ValueError(f"{name} has NaN or infinite entries{where}")
    cond = np.linalg.cond(T)
    if not np.isfinite(cond) or cond > _MAX_COND:
        raise ValueError(f"{name} is singular (condition number {cond:.3g})"
                         f"{where}; the coordinate change delta z = Theta "
                         "delta x must be invertible")
    return T


def _sym_eigpair(M: np.ndarray, k: int) -> tuple[float, np.ndarray]:
    """Eigenvalue `k` (ascending order: 0 the smallest, -1 the largest) of
    the symmetric part ``(M + M^T)/2`` and its unit eigenvector, signed so
    that its largest-magnitude entry is positive."""
    w, V = np.linalg.eigh(0.5 * (M + M.T))
    v = V[:, k]
    return w[k], (v if v[np.argmax(np.abs(v))] >= 0 else -v)
