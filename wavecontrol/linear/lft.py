"""The LFT form shared by every linear analysis, and the way into it.

The private `_LFT` holds the matrices of DESIGN.md section 1 with a linear
core::

    x' = A x + B1 u + B2 w          (x[n+1] = ... in discrete time)
    y  = C1 x + D11 u + D12 w
    z  = C2 x + D21 u + D22 w
    w_k(t) = z_k(t - tau_k)

with what the analyses ask of it (core response, exact transfer, zero-delay
folding, steady-state matrix, DDE form).  `_lft_data` is the common entry
point of the analyses (`frequency`, `spectrum`, `margin`, `chart`, `pade`):
it takes a `LinearDelaySystem` (any `_LFTSystem`), a `DelaySystem` (linear
core, or non-linear core plus an operating point, linearised here by
`_linearize_core`, the work behind `wavecontrol.linearize`) or a plain
python-control system without delays.  Also here: the argument checks the
linear modules share.
"""

from __future__ import annotations

import copy
import warnings
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import control as ct
from control.nlsys import OperatingPoint
from scipy.optimize import root

from ..core import pcontrol
from ..core.arrays import real_array
from ..core.delaysys import check_delays, DelaySystem
from ..core.join import singular_loop
from .stacked import _transfer_stack

__all__: list = []

# ---------------------------------------------------------------------------
# argument checking helpers
# ---------------------------------------------------------------------------

def _check_delays(delays, dt, who="delays", allow_zero=True):
    """Return `delays` as a 1-D float array after validating it (the
    package's one delay check, `delaysys.check_delays`)."""
    return check_delays(delays, dt=dt, what=who, allow_zero=allow_zero)


def _as_matrix(M, shape, name, fix=""):
    """Return M as a float 2-D array of the given shape (None -> zeros)."""
    if M is None:
        return np.zeros(shape)
    try:
        arr = np.array(M, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real matrix, got {M!r}") from None
    if arr.ndim == 0 and shape == (1, 1):
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1 and arr.size == shape[0] * shape[1] and \
            1 in shape:
        arr = arr.reshape(shape)
    elif arr.size == 0 and shape[0] * shape[1] == 0:
        arr = arr.reshape(shape)
    if arr.shape != shape:
        raise ValueError(f"{name} has shape {arr.shape}, expected {shape}"
                         + (f" ({fix})" if fix else ""))
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or inf entries")
    return arr


def _check_kwargs(kwargs, func):
    if kwargs:
        raise TypeError(f"{func}() got unexpected keyword argument(s) "
                        f"{sorted(kwargs)}; see help({func}) for the "
                        "accepted arguments")


def _signal_names(names, n, prefix, what):
    """Expand python-control style signal names (None, int, str, list)."""
    if names is None:
        return [f"{prefix}[{i}]" for i in range(n)]
    if isinstance(names, str):
        names = [names] if n == 1 else \
            [f"{names}[{i}]" for i in range(n)]
    names = list(names)
    if len(names) != n:
        raise ValueError(f"{what}: {len(names)} names given for {n} signals")
    return [str(s) for s in names]


def _is_delay_system(sys):
    """True for DelaySystem-like objects (core + delays)."""
    return isinstance(sys, DelaySystem)


def _timebase(dt):
    """Analysis timebase: None (unspecified) and False are continuous."""
    if dt is None or dt is False or dt == 0:
        return 0
    return True if dt is True else float(dt)


# ---------------------------------------------------------------------------
# The internal matrix form shared by all linear analyses
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class _LFT:
    """Matrices of a linear LFT (private; used by the analysis modules)."""
    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray
    tau: np.ndarray
    dt: Any = 0
    name: str = "sys"
    inputs: tuple = ()
    outputs: tuple = ()
    states: tuple = ()

    @property
    def n(self):
        return self.A.shape[0]

    @property
    def m(self):
        return self.tau.size

    @property
    def nu(self):
        return self.B1.shape[1]

    @property
    def ny(self):
        return self.C1.shape[0]

    @property
    def neutral(self):
        """True if some channel depends on delayed channels (D22 != 0)."""
        return bool(np.any(self.D22 != 0))

    def with_delays(self, tau):
        return replace(self, tau=np.asarray(tau, dtype=float))

    def fold_zero_delays(self):
        """Eliminate channels with zero delay (algebraic loops)."""
        Z = np.flatnonzero(self.tau == 0)
        if Z.size == 0:
            return self
        R = np.flatnonzero(self.tau != 0)
        M = np.eye(Z.size) - self.D22[np.ix_(Z, Z)]
        if singular_loop(M, self.D22[np.ix_(Z, Z)]) is not None:
            raise ValueError(
                f"{self.name}: the channels {Z.tolist()} have zero delay and "
                "form an algebraic loop z = D22 z that cannot be solved "
                "(I - D22 singular on these channels); give them a positive "
                "delay")
        K = np.linalg.inv(M)
        B2Z, D12Z = self.B2[:, Z], self.D12[:, Z]
        C2Z, D21Z = K @ self.C2[Z], K @ self.D21[Z]
        D22ZR = K @ self.D22[np.ix_(Z, R)]
        D22RZ = self.D22[np.ix_(R, Z)]
        return replace(
            self,
            A=self.A + B2Z @ C2Z, B1=self.B1 + B2Z @ D21Z,
            B2=self.B2[:, R] + B2Z @ D22ZR,
            C1=self.C1 + D12Z @ C2Z, D11=self.D11 + D12Z @ D21Z,
            D12=self.D12[:, R] + D12Z @ D22ZR,
            C2=self.C2[R] + D22RZ @ C2Z, D21=self.D21[R] + D22RZ @ D21Z,
            D22=self.D22[np.ix_(R, R)] + D22RZ @ D22ZR, tau=self.tau[R])

    def steady_state_matrix(self):
        """A + B2 (I - D22)^-1 C2: the autonomous system with all delays
        replaced by the identity (the delays' value at steady state)."""
        if self.m == 0:
            return self.A.copy()
        M = np.eye(self.m) - self.D22
        return self.A + self.B2 @ np.linalg.solve(M, self.C2)

    def core_response(self, s):
        """Blocks P11, P12, P21, P22 of the core at the points ``s``.

        Returns arrays of shape (len(s), rows, cols); ``s`` is the Laplace
        variable (continuous) or ``z`` (discrete)."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        n = self.n
        Bfull = np.hstack([self.B1, self.B2])
        Cfull = np.vstack([self.C1, self.C2])
        Dfull = np.block([[self.D11, self.D12], [self.D21, self.D22]])
        nout, nin = Dfull.shape
        P = np.empty((s.size, nout, nin), dtype=complex)
        if n == 0:
            P[:] = Dfull
        else:
            # Hessenberg form keeps the per-frequency solve well conditioned
            # and lets us use a batched dense solve in chunks.
            eye = np.eye(n)
            chunk = max(1, int(4e6 // max(1, n * n)))
            for i0 in range(0, s.size, chunk):
                ss_ = s[i0:i0 + chunk]
                M = ss_[:, None, None] * eye - self.A
                with np.errstate(all="ignore"):
                    try:
                        X = np.linalg.solve(M, np.broadcast_to(
                            Bfull, (ss_.size,) + Bfull.shape))
                    except np.linalg.LinAlgError:
                        X = np.stack([_safe_solve(Mi, Bfull) for Mi in M])
                P[i0:i0 + chunk] = Cfull @ X + Dfull
        ny, nu = self.ny, self.nu
        return (P[:, :ny, :nu], P[:, :ny, nu:], P[:, ny:, :nu],
                P[:, ny:, nu:])

    def delay_operator(self, s):
        """diag(e^{s tau}) (continuous) or diag(z^tau) (discrete) at s."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        if self.dt:
            with np.errstate(all="ignore"):
                return s[:, None] ** self.tau[None, :]
        with np.errstate(over="ignore"):
            return np.exp(s[:, None] * self.tau[None, :])

    def transfer(self, s):
        """Exact G(s) = P11 + P12 (diag(e^{s tau}) - P22)^{-1} P21.

        Evaluated without inverting ``sI - A`` of the core alone (which is
        singular at a core pole even where G is finite): per point one
        solve of the whole LFT, the characteristic matrix of the closed
        channels::

            [ sI - A      -B2          ] [x]   [B1 ]
            [ -c C2   diag(e) - c D22  ] [w] = [c D21] u,
            y = C1 x + D11 u + D12 w

        with, per channel, ``e = 1, c = e^{-s tau}`` where ``|e^{s tau}|
        >= 1`` and ``e = e^{s tau}, c = 1`` otherwise (``z^tau`` in
        discrete time), so that no entry overflows.  Where this matrix is
        singular (a characteristic root at ``s``) the result is inf."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        if self.m == 0:
            return self.core_response(s)[0]
        return _transfer_stack(self.stack_mats(), self.tau[None], self.dt,
                               s[None])[0]

    def stack_mats(self):
        """The nine matrices, each with a leading axis of one member (the
        form of `stacked._transfer_stack`)."""
        return tuple(M[None] for M in (
            self.A, self.B1, self.B2, self.C1, self.C2, self.D11, self.D12,
            self.D21, self.D22))

    def dde_form(self):
        """Retarded DDE form x' = A0 x + sum_k A_k x(t - h_k) (D22 = 0).

        Returns ``A0, h, groups`` with h the distinct positive delays and
        groups[k] the channel indices carrying delay h[k]."""
        lft = self.fold_zero_delays()
        if lft.neutral:
            raise ValueError("dde_form needs D22 = 0")
        h, inv = np.unique(lft.tau, return_inverse=True)
        groups = [np.flatnonzero(inv == k) for k in range(h.size)]
        return lft, h, groups


def _safe_solve(M, B):
    try:
        return np.linalg.solve(M, B)
    except np.linalg.LinAlgError:
        return np.full(np.broadcast_shapes(M.shape[:-1] + (1,), B.shape)
                       if B.ndim > 1 else M.shape[:1], np.inf + 0j)


def _lft_from_ss(core, tau, name, nu=None, ny=None):
    """Split a StateSpace core into LFT matrices with len(tau) channels."""
    m = tau.size
    A, B, C, D = (np.asarray(core.A, float), np.asarray(core.B, float),
                  np.asarray(core.C, float), np.asarray(core.D, float))
    nu = core.ninputs - m if nu is None else nu
    ny = core.noutputs - m if ny is None else ny
    return _LFT(A=A, B1=B[:, :nu], B2=B[:, nu:], C1=C[:ny], C2=C[ny:],
                D11=D[:ny, :nu], D12=D[:ny, nu:], D21=D[ny:, :nu],
                D22=D[ny:, nu:], tau=tau, dt=_timebase(core.dt), name=name,
                inputs=tuple(core.input_labels[:nu]),
                outputs=tuple(core.output_labels[:ny]),
                states=tuple(core.state_labels))


# ---------------------------------------------------------------------------
# Systems that are their own LFT
# ---------------------------------------------------------------------------

class _LFTSystem(DelaySystem):
    """A DelaySystem whose StateSpace core and delays are its exact linear
    LFT, with nothing to linearise (base of
    `wavecontrol.linear.system.LinearDelaySystem`): `_lft_data` reads it
    as it is, ignoring operating points and parameters."""

    def _blocks(self):
        return _lft_from_ss(self.core, self.delays, self.name,
                            self.ninputs, self.noutputs)


# ---------------------------------------------------------------------------
# Linearisation at an operating point
# ---------------------------------------------------------------------------

def _vector(v, n, what, func):
    if v is None:
        return np.zeros(n)
    arr = real_array(v, f"{func}: {what}")
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    arr = arr.reshape(-1)
    if arr.size != n:
        raise ValueError(f"{func}: {what} has {arr.size} entries, the system "
                         f"has {n}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{func}: {what} must be finite; got {arr}")
    return arr


def _call(fun, core, t, x, u, params):
    """core.dynamics / core.output, without params for linear cores
    (python-control warns that StateSpace ignores them)."""
    if isinstance(core, ct.StateSpace) or not params:
        return fun(t, x, u)
    return fun(t, x, u, params)


class _SingularChannels(ValueError):
    """The steady-state channel equations w = g(x, u, w) are singular at the
    given state (I - dg/dw singular: e.g. a lossless reflecting wave
    channel, whose circulating wave is not fixed by x and u)."""


def _channel_jacobian(g, w, nch):
    """dg/dw by central differences (exact for a channel map linear in w)."""
    J = np.empty((nch, nch))
    for k in range(nch):
        h = 1e-6 * max(1.0, abs(w[k]))
        e = np.zeros(nch)
        e[k] = h
        J[:, k] = (g(w + e) - g(w - e)) / (2 * h)
    return J


def _solve_channels(core, nch, t, x, u, params, func="linearize"):
    """Channel values at steady state: w = z = g(t, x, [u; w]).

    Raises `_SingularChannels` (a ValueError) when ``I - dg/dw`` is
    singular there, a plain ValueError when the solve fails otherwise."""
    if nch == 0:
        return np.zeros(0)

    def g(w):
        return np.asarray(_call(core.output, core, t, x,
                                np.concatenate([u, w]), params),
                          dtype=float).reshape(-1)[-nch:]
    w = g(np.zeros(nch))
    for _ in range(3):
        w1 = g(w)
        if np.allclose(w1, w, rtol=1e-13, atol=1e-13):
            return w1
        w = w1
    res = root(lambda v: g(v) - v, w, tol=1e-13)
    if not res.success or not np.allclose(g(res.x), res.x, atol=1e-9,
                                          rtol=1e-9):
        J = _channel_jacobian(g, np.asarray(res.x, float), nch)
        sv = np.linalg.svd(np.eye(nch) - J, compute_uv=False)
        small = sv <= 1e-8 * max(1.0, sv[0])
        if small.any():
            raise _SingularChannels(
                f"{func}: the steady-state channel equations w = g(x, u, w) "
                "(a delay is the identity at steady state) are singular: "
                f"I - dg/dw has {int(small.sum())} zero singular value(s), "
                "as for a lossless reflecting wave channel, whose "
                "circulating wave (the channel force) is not determined by "
                "the state and input alone: at most states the equations "
                "have no solution, at the others infinitely many.  Give the "
                "channel values: weq= to linearize (e.g. the channel "
                "outputs z at the end of a simulation that has settled), or "
                "an operating point from wavecontrol.find_operating_point, "
                "which then solves states and channel values together "
                "(channel_values= is its initial guess)")
        raise ValueError(
            f"{func}: could not solve the steady-state channel equations "
            "z = g(x, u, w), w = z (a delay is the identity at steady state)"
            f" at this operating point: {res.message}")
    return res.x


def _linearize_core(sys, xeq, ueq=None, params=None, *, t=0, name=None,
                    eps=1e-6, weq=None):
    """The work of `wavecontrol.linearize` short of wrapping the result.

    Returns a `control.StateSpace`: for a system without delays, what
    `control.linearize` returns (named `name`); for a DelaySystem, the
    linearisation of its core (inputs ``[u; w]``, outputs ``[y; z]``) at
    ``(xeq, [ueq; weq])`` with ``weq`` solved from ``w = z`` unless given
    (as `weq`, or as the ``channel_values`` attribute of an operating point
    from `wavecontrol.find_operating_point`), the delays left to the
    caller."""
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError("linearize: sys must be a DelaySystem or a "
                        f"python-control system, got {type(sys).__name__}")
    if isinstance(xeq, OperatingPoint):
        ueq = xeq.inputs if ueq is None else ueq
        if weq is None:
            weq = getattr(xeq, "channel_values", None)
        xeq = xeq.states
        if xeq is None:
            raise ValueError("linearize: the operating point has no states "
                             "(the search failed); check its .result")
    if xeq is None:
        raise ValueError("linearize: xeq (state or OperatingPoint) is "
                         "required")
    if not _is_delay_system(sys):
        if weq is not None:
            raise ValueError("linearize: weq (channel values) given for a "
                             "system without delay channels")
        x = _vector(xeq, sys.nstates, "xeq", "linearize")
        u = _vector(ueq, sys.ninputs, "ueq", "linearize")
        lin_kw = {"name": name} if name is not None else {}
        return ct.linearize(sys, x, u, t=t, params=params, eps=eps,
                            copy_names=True, **lin_kw)
    core = sys.core
    m = int(len(sys.delays))
    nu = core.ninputs - m
    x = _vector(xeq, core.nstates, "xeq", "linearize")
    u = _vector(ueq, nu, "ueq", "linearize")
    if weq is None:
        w = _solve_channels(core, m, t, x, u, params)
    else:
        w = _vector(weq, m, "weq (channel values)", "linearize")
    if isinstance(core, ct.StateSpace):     # incl. LinearICSystem: exact
        return core
    return ct.linearize(core, x, np.concatenate([u, w]), t=t,
                        params=params, eps=eps, copy_names=True)


def _linearized_name(sys):
    """Default name of a linearisation: ``'<name>$linearized'``."""
    return f"{getattr(sys, 'name', 'sys')}$linearized"


# ---------------------------------------------------------------------------
# The entry point of the analyses
# ---------------------------------------------------------------------------

def _ignored(who, sys, xeq, ueq, params):
    """Warn that an operating point or parameters given for a linear
    system (its own linearisation) are not used."""
    given = [n for n, v in (("xeq", xeq), ("ueq", ueq), ("params", params))
             if (v is not None and n != "params") or (n == "params" and v)]
    if given:
        warnings.warn(f"{who}: {', '.join(given)} ignored: "
                      f"'{getattr(sys, 'name', 'sys')}' is linear (a "
                      "StateSpace core), its own linearisation",
                      UserWarning, stacklevel=4)


def _check_affine(sys, params, t):
    """Check a `linear_core` declaration: the core's derivative and outputs
    at a random affine combination of two random points are that
    combination of their values (ValueError naming the declaration)."""
    core = sys.core
    if params:
        core = copy.deepcopy(core)
        pcontrol.update_params(core, params)
    nx, nin = core.nstates, core.ninputs
    rng = np.random.default_rng(7)
    p1, p2 = rng.standard_normal((2, nx + nin))
    a = 0.3183098861837907
    vals = []
    for p in (p1, p2, a * p1 + (1 - a) * p2):
        x, uw = p[:nx], p[nx:]
        vals.append(np.concatenate([pcontrol.rhs(core, t, x, uw),
                                    pcontrol.out(core, t, x, uw)]))
    want = a * vals[0] + (1 - a) * vals[1]
    scale = 1.0 + np.abs(vals[0]) + np.abs(vals[1])
    if np.any(np.abs(vals[2] - want) > 1e-9 * scale):
        raise ValueError(f"'{sys.name}' declares linear_core=True, but its "
                         "core is not affine in its states and inputs: "
                         "drop the declaration and give an operating point "
                         "xeq=")


def _lft_data(sys, *, who="sys", xeq=None, ueq=None, params=None, t=0):
    """Return the `_LFT` of any supported system.

    A non-linear system (DelaySystem with non-linear core or a plain
    NonlinearIOSystem) needs an operating point `xeq` (and `ueq`).  An
    object with ``__delay_system__()`` (a network) is analysed as the
    system it returns."""
    if not _is_delay_system(sys) and hasattr(sys, "__delay_system__"):
        sys = sys.__delay_system__()[0]
    if isinstance(sys, _LFTSystem):
        _ignored(who, sys, xeq, ueq, params)
        return sys._blocks()    # a linear system is its own linearisation
    if _is_delay_system(sys):
        if getattr(sys, "timing", None) is not None:
            sys._refuse_timing(f"a linear analysis of {who}")
        core = sys.core
        if isinstance(core, ct.StateSpace):
            _ignored(who, sys, xeq, ueq, params)
            tau = _check_delays(sys.delays, _timebase(core.dt), f"{who}.delays")
            return _lft_from_ss(core, tau, getattr(sys, "name", "sys"))
        if xeq is None and getattr(sys, "linear_core", False):
            # declared affine: its linearisation anywhere is exact
            _check_affine(sys, params, t)
            xeq, ueq = np.zeros(sys.nstates), np.zeros(sys.ninputs)
        if xeq is None:
            raise ValueError(
                f"{who} ({getattr(sys, 'name', type(sys).__name__)}) has a "
                "non-linear core; pass an operating point xeq= (and ueq=), "
                "e.g. from wavecontrol.find_operating_point, so that it can "
                "be linearised")
        lin = _linearize_core(sys, xeq, ueq, params=params, t=t)
        m = int(len(sys.delays))
        # as the LinearDelaySystem that linearize() returns would give it
        return _lft_from_ss(lin, np.asarray(sys.delays, float),
                            _linearized_name(sys), lin.ninputs - m,
                            lin.noutputs - m)
    if isinstance(sys, (ct.TransferFunction, ct.StateSpace)):
        _ignored(who, sys, xeq, ueq, params)
        try:
            ss = sys if isinstance(sys, ct.StateSpace) else ct.ss(sys)
        except ValueError as exc:
            raise ValueError(f"{who} ({sys.name}) has no state-space form: "
                             f"{exc}; give a proper transfer function "
                             "(degree of the numerator <= that of the "
                             "denominator)") from None
        return _lft_from_ss(ss, np.zeros(0), sys.name)
    if isinstance(sys, ct.NonlinearIOSystem):
        if xeq is None:
            raise ValueError(
                f"{who} ({sys.name}) is a non-linear python-control system; "
                "pass an operating point xeq= (and ueq=), e.g. from "
                "control.find_operating_point, so that it can be linearised")
        lin = _linearize_core(sys, xeq, ueq, params=params, t=t)
        return _lft_from_ss(lin, np.zeros(0), sys.name)
    if isinstance(sys, ct.FrequencyResponseData):
        raise TypeError(f"{who} is frequency response data; a state-space "
                        "model (or a DelaySystem) is needed here")
    raise TypeError(f"{who} must be a LinearDelaySystem, a DelaySystem or a "
                    f"python-control LTI/I/O system, got {type(sys).__name__}")
