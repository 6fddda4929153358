"""The stage arithmetic of the Dormand-Prince steps, compiled or in numpy.

A step of `dopri.DormandPrince54` forms its stage arguments, end state,
dense output and scaled error estimate as small products of the stages K
(7 rows of nx states) with rows of the tableau.  In numpy these are BLAS
products (gemv, gemm) plus a few elementwise passes; for large systems
OpenBLAS runs them on several threads, whose spinning takes the cores from
the compiled history reads' own threads (`kernels`), and the dense output
needs a transposed copy.  The C extension `wavecontrol.sim._stages` does
each in one pass over the states, without temporaries, BLAS or the GIL.

`arithmetic(nx)` gives the method its arithmetic once, at its start:
`CompiledStages` when the extension was built, is not switched off by the
environment variable ``WAVECONTROL_NO_COMPILED`` and the system has at
least `MIN_STATES` states, else `NumpyStages` (the numpy expressions the
method always used, bit for bit).  Both have the same four methods
(`combine`, `dense`, `error`: new arrays; `distance2`, the stiffness
test's squared distances: a float).  The sums are the same in exact
arithmetic; their roundings differ in the last bits (a BLAS kernel may sum
in another order or fuse a multiply-add; the compiled loops add the
products in stage order, contraction off, see `_stages.c`).  The squared
distances are BLAS dot products in numpy: for 10^5 states a threaded dot
took 12 ms where one thread takes under 1 ms.

These wrappers live apart from `kernels` (the history reads): another
extension, another caller, and no threads of their own.
"""

from __future__ import annotations

import numpy as np

from .kernels import load_extension

__all__ = ["MIN_STATES", "CompiledStages", "NumpyStages", "arithmetic",
           "available"]

#: states from which a Dormand-Prince step uses the compiled arithmetic:
#: every system.  Per call, CPU time on one BLAS thread: for up to 100
#: states 0.6-0.8 us compiled against 1.4-3.9 us for the numpy expression
#: it replaces (2-4 times less), for 10^3-10^4 states at most as much, at
#: 10^5 as much for the stage sums and the error estimate and 8 times less
#: for the dense output (numpy's transposed copy); with OpenBLAS's threads
#: numpy only costs more CPU.  (The tests raise it to reach numpy.)
MIN_STATES = 1

_state = {"loaded": False, "module": None, "why": None}


def _load():
    if _state["loaded"]:
        return
    _state["loaded"] = True
    _state["module"], _state["why"] = load_extension("_stages")


def available() -> bool:
    """Whether the compiled stage arithmetic can be used (the extension was
    built and is not switched off by ``WAVECONTROL_NO_COMPILED``)."""
    _load()
    return _state["module"] is not None


def arithmetic(nx: int) -> CompiledStages | NumpyStages:
    """The stage arithmetic for a system of `nx` states: compiled where it
    is `available` and ``nx >= MIN_STATES``, else numpy."""
    if available() and nx >= MIN_STATES:
        return CompiledStages()
    return NumpyStages()


class NumpyStages:
    """The stage arithmetic as numpy expressions (BLAS products).

    All arrays float64: x, x_new (nx,), K (stages, nx), a row of
    coefficients (at most K's rows), P (7, 4); atol and rtol broadcast
    against x.
    """

    compiled = False

    @staticmethod
    def combine(x, h, coeffs, K):
        """``x + h * coeffs @ K[:len(coeffs)]`` (no x term if x is None)."""
        if K.shape[0] != coeffs.shape[0]:
            K = K[:coeffs.shape[0]]
        s = h * coeffs.dot(K)
        return s if x is None else x + s

    @staticmethod
    def dense(h, P, K):
        """The dense output's (nx, 4) coefficients ``((h P)^T K)^T``,
        C-contiguous: x(t + th h) = x + Qh @ [th, th^2, th^3, th^4]."""
        # (as (4, 7) @ (7, nx), copied to (nx, 4): the same sums, without
        # the multi-threaded BLAS path of an (nx, 7) @ (7, 4) product,
        # which stalls on a loaded machine)
        return np.ascontiguousarray((h * P).T.dot(K).T)

    @staticmethod
    def error(h, E, K, x, x_new, atol, rtol):
        """The scaled error estimate ``h E @ K / (atol + rtol max(|x|,
        |x_new|))``."""
        scale = atol + rtol * np.maximum(np.abs(x), np.abs(x_new))
        return h * E.dot(K) / scale

    @staticmethod
    def distance2(a, b):
        """``|a - b|^2`` (a float)."""
        d = a - b
        return float(np.dot(d, d))


class CompiledStages:
    """The same arithmetic in the C extension `_stages`: each product one
    pass over the states, into a new array.  The arrays must be
    C-contiguous float64 (rows of a C-contiguous tableau are); atol and
    rtol 1-d, of one value or one per state.  Wrong types raise TypeError,
    wrong shapes ValueError (from the extension)."""

    compiled = True

    def __init__(self):
        _load()
        mod = _state["module"]
        if mod is None:
            raise RuntimeError(
                "the compiled stage arithmetic is not available ("
                + (_state["why"] or "switched off by WAVECONTROL_NO_COMPILED")
                + ")")
        self._combine, self._dense, self._error = (mod.combine, mod.dense,
                                                   mod.error)
        #: ``|a - b|^2`` (a float; the squares added in order)
        self.distance2 = mod.distance2

    def combine(self, x, h, coeffs, K):
        """``x + h * coeffs @ K[:len(coeffs)]`` (no x term if x is None):
        per state, the products added in row order, times h, plus x."""
        out = np.empty(K.shape[1])
        self._combine(out, x, h, coeffs, K)
        return out

    def dense(self, h, P, K):
        """The dense output's (nx, 4) coefficients: per state and column c,
        the products (h P[s, c]) K[s] added in row order."""
        out = np.empty((K.shape[1], 4))
        self._dense(out, h, P, K)
        return out

    def error(self, h, E, K, x, x_new, atol, rtol):
        """The scaled error estimate: per state, (h times the products
        E[s] K[s] added in row order) / (atol + rtol max(|x|, |x_new|));
        a nan of x or x_new gives nan, as numpy's maximum does."""
        out = np.empty(K.shape[1])
        self._error(out, h, E, K, x, x_new, atol, rtol)
        return out
