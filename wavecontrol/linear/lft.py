"""Linear delayed systems in LFT form, linearisation and operating points.

A `LinearDelaySystem` is the LFT of DESIGN.md section 1 with a
`control.StateSpace` core::

    x' = A x + B1 u + B2 w          (x[n+1] = ... in discrete time)
    y  = C1 x + D11 u + D12 w
    z  = C2 x + D21 u + D22 w
    w_k(t) = z_k(t - tau_k)

It is built directly from matrices (`LinearDelaySystem.from_matrices`),
from a core and a delay list (the constructor), from the delay-differential
form of MATLAB's ``delayss`` (`delayss`), from an LTI system with input and
output delays (`LinearDelaySystem.from_lti`) or by linearising any delayed
system at an operating point (`linearize`).  `find_operating_point` wraps
`control.find_operating_point` for delayed systems.

The private `_LFT` container and `_lft_data` are the common entry point of
the linear analyses in `wavecontrol.frequency`, `wavecontrol.roots` and
`wavecontrol.pade`: every one of them accepts a `LinearDelaySystem`, a
`DelaySystem` (linear core, or non-linear core plus an operating point) and a
plain python-control system without delays.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, replace
from typing import Any, Optional

import numpy as np
import control as ct
from control.nlsys import OperatingPoint

from ..core.delaysys import check_delays, DelaySystem

__all__ = ["LinearDelaySystem", "delayss", "linearize",
           "find_operating_point"]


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
        if np.linalg.cond(M) > 1e12:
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
        """Exact G(s) = P11 + P12 (diag(e^{s tau}) - P22)^{-1} P21."""
        P11, P12, P21, P22 = self.core_response(s)
        if self.m == 0:
            return P11
        E = self.delay_operator(s)
        M = -P22.copy()
        idx = np.arange(self.m)
        M[:, idx, idx] += E
        out = np.empty_like(P11)
        for i in range(M.shape[0]):
            out[i] = P11[i] + P12[i] @ _safe_solve(M[i], P21[i])
        return out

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


def _lft_data(sys, *, who="sys", xeq=None, ueq=None, params=None, t=0):
    """Return the `_LFT` of any supported system.

    A non-linear system (DelaySystem with non-linear core or a plain
    NonlinearIOSystem) needs an operating point `xeq` (and `ueq`)."""
    if isinstance(sys, LinearDelaySystem):
        if xeq is not None or ueq is not None:
            pass  # a linear system is its own linearisation
        return _lft_from_ss(sys.core, np.asarray(sys.delays, float),
                            sys.name, sys.ninputs, sys.noutputs)
    if _is_delay_system(sys):
        core = sys.core
        if isinstance(core, ct.StateSpace):
            if params:
                import warnings
                warnings.warn(f"{who}: params ignored for a linear "
                              "(StateSpace) core", UserWarning, stacklevel=3)
            tau = _check_delays(sys.delays, _timebase(core.dt), f"{who}.delays")
            return _lft_from_ss(core, tau, getattr(sys, "name", "sys"))
        if xeq is None:
            raise ValueError(
                f"{who} ({getattr(sys, 'name', type(sys).__name__)}) has a "
                "non-linear core; pass an operating point xeq= (and ueq=), "
                "e.g. from wavecontrol.find_operating_point, so that it can "
                "be linearised")
        lin = linearize(sys, xeq, ueq, params=params, t=t)
        return _lft_data(lin, who=who)
    if isinstance(sys, (ct.TransferFunction, ct.StateSpace)):
        ss = sys if isinstance(sys, ct.StateSpace) else ct.ss(sys)
        return _lft_from_ss(ss, np.zeros(0), sys.name)
    if isinstance(sys, ct.NonlinearIOSystem):
        if xeq is None:
            raise ValueError(
                f"{who} ({sys.name}) is a non-linear python-control system; "
                "pass an operating point xeq= (and ueq=), e.g. from "
                "control.find_operating_point, so that it can be linearised")
        lin = linearize(sys, xeq, ueq, params=params, t=t)
        return _lft_from_ss(lin, np.zeros(0), sys.name)
    if isinstance(sys, ct.FrequencyResponseData):
        raise TypeError(f"{who} is frequency response data; a state-space "
                        "model (or a DelaySystem) is needed here")
    raise TypeError(f"{who} must be a LinearDelaySystem, a DelaySystem or a "
                    f"python-control LTI/I/O system, got {type(sys).__name__}")


# ---------------------------------------------------------------------------
# LinearDelaySystem
# ---------------------------------------------------------------------------

class LinearDelaySystem(DelaySystem):
    """Linear system with internal delays (LFT with a StateSpace core).

    ``LinearDelaySystem(core, delays, name=None)`` closes the last
    ``len(delays)`` inputs ``w`` of the state-space system `core` through
    pure delays of its last ``len(delays)`` outputs ``z``::

        x' = A x + B1 u + B2 w,   y = C1 x + D11 u + D12 w,
        z  = C2 x + D21 u + D22 w,   w_k(t) = z_k(t - tau_k).

    Parameters
    ----------
    core : control.StateSpace or control.TransferFunction
        Delay-free core with inputs ``[u; w]`` and outputs ``[y; z]``, the
        channel signals last.  A `control.LinearICSystem` is accepted.
    delays : array_like
        One delay per channel: seconds (> 0) in continuous time, whole
        numbers of samples (>= 1) when ``core.dt > 0``; zero, negative,
        NaN and infinite values are rejected (as by `DelaySystem`).
    name : str, optional
        System name (default: the core's name).

    Attributes
    ----------
    core : control.StateSpace
    delays : ndarray
    nchannels, ninputs, noutputs, nstates : int
    A, B1, B2, C1, C2, D11, D12, D21, D22 : ndarray
        Blocks of the core (read-only views of ``core``).

    See Also
    --------
    delayss, linearize, LinearDelaySystem.from_matrices,
    LinearDelaySystem.from_lti

    Notes
    -----
    ``D22 != 0`` (a channel fed by delayed channels, e.g. wave reflections)
    makes the system of neutral / delay-algebraic type; the analyses in
    `wavecontrol.roots` treat it specially.  The system is never modified
    in place; the core is copied.
    """

    def __init__(self, core, delays, name: Optional[str] = None, **kwargs):
        if isinstance(core, ct.TransferFunction):
            core = ct.ss(core)
        if not isinstance(core, ct.StateSpace):
            raise TypeError(
                "LinearDelaySystem: core must be a control.StateSpace (or "
                f"TransferFunction), got {type(core).__name__}; use "
                "wavecontrol.linearize(sys, xeq, ueq) for a non-linear core")
        _check_kwargs(kwargs, "LinearDelaySystem")
        # a plain StateSpace copy (also of a LinearICSystem): exact matrices,
        # and the user's object is never shared or modified
        core = ct.StateSpace(core.A, core.B, core.C, core.D, core.dt,
                             inputs=core.input_labels,
                             outputs=core.output_labels,
                             states=core.state_labels, name=core.name,
                             remove_useless_states=False)
        DelaySystem.__init__(self, core, delays,
                             name=core.name if name is None else name)

    # ------------------------------------------------------------ builders
    @classmethod
    def from_matrices(cls, A, B1=None, B2=None, C1=None, C2=None, D11=None,
                      D12=None, D21=None, D22=None, *, delays, dt=0,
                      name=None, inputs=None, outputs=None, states=None):
        """Build the LFT from its blocks.

        Parameters
        ----------
        A : array_like, (n, n)
        B1 : array_like (n, nu) or None (no external input)
        B2 : array_like (n, m)
        C1 : array_like (ny, n) or None (no external output)
        C2 : array_like (m, n)
        D11, D12, D21, D22 : array_like or None
            Feedthrough blocks; None means zero.
        delays : array_like, (m,)
            Channel delays (seconds; samples if ``dt > 0``).
        dt : float, optional
            Timebase (0: continuous, default).
        name, inputs, outputs, states : optional
            Names of the system and of its external signals and states.

        Returns
        -------
        LinearDelaySystem
        """
        A = np.array(A, dtype=float, ndmin=2) if A is not None else None
        if A is None or A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise ValueError("from_matrices: A must be a square matrix, got "
                             f"shape {None if A is None else A.shape}")
        if not np.isfinite(A).all():
            raise ValueError("from_matrices: A contains NaN or inf entries")
        n = A.shape[0]
        tau = _check_delays(delays, _timebase(dt), "from_matrices: delays",
                        allow_zero=False)
        m = tau.size
        B1 = np.zeros((n, 0)) if B1 is None else \
            np.atleast_2d(np.asarray(B1, dtype=float))
        if B1.shape[0] != n and B1.size == n:
            B1 = B1.reshape(n, 1)
        C1 = np.zeros((0, n)) if C1 is None else \
            np.atleast_2d(np.asarray(C1, dtype=float))
        nu, ny = B1.shape[1], C1.shape[0]
        B1 = _as_matrix(B1, (n, nu), "B1")
        B2 = _as_matrix(B2, (n, m), "B2", "one column per delay")
        C1 = _as_matrix(C1, (ny, n), "C1")
        C2 = _as_matrix(C2, (m, n), "C2", "one row per delay")
        D11 = _as_matrix(D11, (ny, nu), "D11")
        D12 = _as_matrix(D12, (ny, m), "D12")
        D21 = _as_matrix(D21, (m, nu), "D21")
        D22 = _as_matrix(D22, (m, m), "D22")
        ulab = _signal_names(inputs, nu, "u", "inputs")
        ylab = _signal_names(outputs, ny, "y", "outputs")
        xlab = _signal_names(states, n, "x", "states")
        core = ct.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]),
                     np.block([[D11, D12], [D21, D22]]), dt,
                     inputs=ulab + [f"w$[{k}]" for k in range(m)],
                     outputs=ylab + [f"z$[{k}]" for k in range(m)],
                     states=xlab, name=name)
        return cls(core, tau, name=name)

    @classmethod
    def from_lti(cls, sys, input_delay=None, output_delay=None, *,
                 name=None):
        """An LTI system with delays on its inputs and/or outputs.

        ``y_i(t) = [G (u(. - input_delay))]_i (t - output_delay_i)``, as
        MATLAB's ``InputDelay`` / ``OutputDelay`` properties.

        Parameters
        ----------
        sys : control.StateSpace or control.TransferFunction
        input_delay, output_delay : float or array_like, optional
            One delay per input / output (a scalar applies to all).  Zero
            entries add no channel.

        Returns
        -------
        LinearDelaySystem
        """
        if isinstance(sys, ct.TransferFunction):
            sys = ct.ss(sys)
        if not isinstance(sys, ct.StateSpace):
            raise TypeError("from_lti: sys must be a StateSpace or "
                            f"TransferFunction, got {type(sys).__name__}")
        dt = _timebase(sys.dt)
        nu, ny, n = sys.ninputs, sys.noutputs, sys.nstates

        def _io(d, k, what):
            if d is None:
                return np.zeros(k)
            d = _check_delays(np.broadcast_to(np.asarray(d, float),
                                              (k,)) if np.ndim(d) == 0
                              else d, dt, f"from_lti: {what}")
            if d.size != k:
                raise ValueError(f"from_lti: {what} has {d.size} entries, "
                                 f"the system has {k}")
            return d
        di, do = _io(input_delay, nu, "input_delay"), \
            _io(output_delay, ny, "output_delay")
        I_in, I_out = np.flatnonzero(di > 0), np.flatnonzero(do > 0)
        A, B, C, D = (np.asarray(sys.A, float), np.asarray(sys.B, float),
                      np.asarray(sys.C, float), np.asarray(sys.D, float))
        mi, mo = I_in.size, I_out.size
        m = mi + mo
        # channels: first the delayed inputs (z = u_i), then the outputs
        # (z = G's output i computed from the possibly delayed inputs).
        Su = np.eye(nu)               # u seen by G = Su u + Tw w
        Tw = np.zeros((nu, m))
        Su[I_in, I_in] = 0
        Tw[I_in, np.arange(mi)] = 1
        B1, B2 = B @ Su, B @ Tw
        Cg, Dgu, Dgw = C, D @ Su, D @ Tw        # G's output
        Sy = np.eye(ny)
        Sy[I_out, I_out] = 0
        C1, D11, D12 = Sy @ Cg, Sy @ Dgu, Sy @ Dgw
        D12[I_out, mi + np.arange(mo)] = 1
        C2 = np.zeros((m, n))
        D21 = np.zeros((m, nu))
        D22 = np.zeros((m, m))
        D21[np.arange(mi), I_in] = 1
        C2[mi:] = Cg[I_out]
        D21[mi:] = Dgu[I_out]
        D22[mi:] = Dgw[I_out]
        tau = np.concatenate([di[I_in], do[I_out]])
        return cls.from_matrices(
            A, B1, B2, C1, C2, D11, D12, D21, D22, delays=tau, dt=sys.dt,
            name=sys.name if name is None else name,
            inputs=sys.input_labels, outputs=sys.output_labels,
            states=sys.state_labels)

    # ------------------------------------------------------------- blocks
    def _blocks(self):
        return _lft_from_ss(self.core, self.delays, self.name,
                            self.ninputs, self.noutputs)

    A = property(lambda self: self._blocks().A)
    B1 = property(lambda self: self._blocks().B1)
    B2 = property(lambda self: self._blocks().B2)
    C1 = property(lambda self: self._blocks().C1)
    C2 = property(lambda self: self._blocks().C2)
    D11 = property(lambda self: self._blocks().D11)
    D12 = property(lambda self: self._blocks().D12)
    D21 = property(lambda self: self._blocks().D21)
    D22 = property(lambda self: self._blocks().D22)

    @property
    def is_neutral(self) -> bool:
        """True if D22 != 0 (neutral / delay-algebraic system)."""
        return self._blocks().neutral

    def to_dde(self):
        """Delay-differential form of the autonomous system (D22 = 0).

        Returns
        -------
        A0 : ndarray (n, n)
        delays : ndarray
            Distinct positive delays h_k.
        Ak : list of ndarray (n, n)
            ``x' = A0 x + sum_k Ak[k] x(t - delays[k])`` for u = 0.
        """
        if self.is_neutral:
            raise ValueError(f"{self.name} is neutral (D22 != 0); it has no "
                             "retarded DDE form")
        lft, h, groups = self._blocks().dde_form()
        Ak = [lft.B2[:, g] @ lft.C2[g] for g in groups]
        return lft.A, h, Ak

    def __call__(self, s, squeeze=None):
        """Exact transfer matrix at complex point(s) `s` (z if discrete)."""
        s_arr = np.asarray(s, dtype=complex)
        G = self._blocks().transfer(s_arr.reshape(-1))
        G = np.moveaxis(G, 0, -1).reshape(
            (self.noutputs, self.ninputs) + s_arr.shape)
        if squeeze is None:
            squeeze = self.ninputs == 1 and self.noutputs == 1
        if squeeze and self.ninputs == 1 and self.noutputs == 1:
            G = G[0, 0]
            return G.item() if G.ndim == 0 else G
        return G

    def frequency_response(self, omega=None, **kwargs):
        """Exact frequency response; see `wavecontrol.frequency_response`."""
        from .frequency import frequency_response
        return frequency_response(self, omega, **kwargs)

    def __repr__(self):
        return (f"<LinearDelaySystem {self.name}: {self.nstates} states, "
                f"{self.ninputs} inputs, {self.noutputs} outputs, "
                f"{self.nchannels} delayed channels, "
                f"delays={np.array2string(self.delays, precision=4)}"
                + (f", dt={self.dt}" if _timebase(self.dt) else "")
                + (", neutral" if self.is_neutral else "") + ">")

    def __str__(self):
        return repr(self) + "\n" + str(self.core)


# ---------------------------------------------------------------------------
# delayss: the delay-differential form (MATLAB delayss)
# ---------------------------------------------------------------------------

def delayss(A, B=None, C=None, D=None, delayterms=(), *, dt=0, name=None,
            inputs=None, outputs=None, states=None) -> LinearDelaySystem:
    """State-space model with state and input delays (MATLAB ``delayss``).

    Builds the LFT of::

        x'(t) = A x(t) + B u(t) + sum_j (a_j x(t - tau_j) + b_j u(t - tau_j))
        y(t)  = C x(t) + D u(t) + sum_j (c_j x(t - tau_j) + d_j u(t - tau_j))

    Parameters
    ----------
    A : array_like (n, n)
    B : array_like (n, nu), optional
        Default: no input.
    C : array_like (ny, n), optional
        Default: the identity (the outputs are the states).
    D : array_like (ny, nu), optional
        Default: zero.
    delayterms : sequence
        Each term is either a pair ``(tau, a)`` (the common DDE term
        ``a x(t - tau)``) or a mapping with key ``'delay'`` and any of
        ``'a', 'b', 'c', 'd'`` (MATLAB's ``DelayT`` struct fields).
    dt : float, optional
        Timebase (integer delays in samples when ``dt > 0``).
    name, inputs, outputs, states : optional
        Names.

    Returns
    -------
    LinearDelaySystem
        One delayed channel per state or input that a term actually uses
        (non-zero column), so the LFT is exact and sparse.

    Examples
    --------
    >>> sys = delayss([[-1.]], delayterms=[(0.5, [[-2.]])])  # x' = -x - 2x(t-.5)
    """
    A = np.array(A, dtype=float, ndmin=2)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"delayss: A must be square, got shape {A.shape}")
    n = A.shape[0]
    B = np.zeros((n, 0)) if B is None else \
        np.array(B, dtype=float, ndmin=2).reshape(n, -1) if n else \
        np.array(B, dtype=float, ndmin=2)
    nu = B.shape[1]
    C = np.eye(n) if C is None else np.array(C, dtype=float, ndmin=2)
    if C.ndim != 2 or C.shape[1] != n:
        raise ValueError(f"delayss: C must have {n} columns, got shape "
                         f"{C.shape}")
    ny = C.shape[0]
    D = _as_matrix(D, (ny, nu), "delayss: D")
    if isinstance(delayterms, dict) or (
            isinstance(delayterms, tuple) and len(delayterms) == 2
            and isinstance(delayterms[0], numbers.Real)):
        delayterms = [delayterms]
    taus, B2c, D12c, C2r, D21r = [], [], [], [], []
    for j, term in enumerate(delayterms):
        if isinstance(term, dict):
            unknown = set(term) - {"delay", "a", "b", "c", "d"}
            if unknown or "delay" not in term:
                raise ValueError(
                    f"delayss: delayterms[{j}] must have key 'delay' and "
                    f"optional keys 'a', 'b', 'c', 'd'; got {sorted(term)}")
            tau = term["delay"]
            a, b, c, d = (term.get(k) for k in "abcd")
        else:
            try:
                tau, a = term
            except (TypeError, ValueError):
                raise TypeError(f"delayss: delayterms[{j}] must be (tau, a) "
                                "or a dict with 'delay'") from None
            b = c = d = None
        tau = _check_delays([tau], _timebase(dt),
                            f"delayss: delayterms[{j}] delay")[0]
        a = _as_matrix(a, (n, n), f"delayss: delayterms[{j}] a")
        b = _as_matrix(b, (n, nu), f"delayss: delayterms[{j}] b")
        c = _as_matrix(c, (ny, n), f"delayss: delayterms[{j}] c")
        d = _as_matrix(d, (ny, nu), f"delayss: delayterms[{j}] d")
        if tau == 0:                # an undelayed term: no channel
            A, B, C, D = A + a, B + b, C + c, D + d
            continue
        for i in range(n):          # channel z = x_i
            if np.any(a[:, i]) or np.any(c[:, i]):
                taus.append(tau)
                B2c.append(a[:, i])
                D12c.append(c[:, i])
                C2r.append(np.eye(n)[i])
                D21r.append(np.zeros(nu))
        for i in range(nu):         # channel z = u_i
            if np.any(b[:, i]) or np.any(d[:, i]):
                taus.append(tau)
                B2c.append(b[:, i])
                D12c.append(d[:, i])
                C2r.append(np.zeros(n))
                D21r.append(np.eye(nu)[i])
    m = len(taus)
    B2 = np.array(B2c).T.reshape(n, m)
    D12 = np.array(D12c).T.reshape(ny, m)
    C2 = np.array(C2r).reshape(m, n)
    D21 = np.array(D21r).reshape(m, nu)
    return LinearDelaySystem.from_matrices(
        A, B, B2, C, C2, D, D12, D21, None, delays=np.array(taus), dt=dt,
        name=name, inputs=inputs, outputs=outputs, states=states)


# ---------------------------------------------------------------------------
# Operating points and linearisation
# ---------------------------------------------------------------------------

def _vector(v, n, what, func):
    if v is None:
        return np.zeros(n)
    try:
        arr = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{func}: {what} must be a real vector, "
                        f"got {v!r}") from None
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    arr = arr.reshape(-1)
    if arr.size != n:
        raise ValueError(f"{func}: {what} has {arr.size} entries, the system "
                         f"has {n}")
    return arr


def _call(fun, core, t, x, u, params):
    """core.dynamics / core.output, without params for linear cores
    (python-control warns that StateSpace ignores them)."""
    if isinstance(core, ct.StateSpace) or not params:
        return fun(t, x, u)
    return fun(t, x, u, params)


def _solve_channels(core, nch, t, x, u, params, func="linearize"):
    """Channel values at steady state: w = z = g(t, x, [u; w])."""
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
    from scipy.optimize import root
    res = root(lambda v: g(v) - v, w, tol=1e-13)
    if not res.success or not np.allclose(g(res.x), res.x, atol=1e-9,
                                          rtol=1e-9):
        raise ValueError(
            f"{func}: could not solve the steady-state channel equations "
            "z = g(x, u, w), w = z (a delay is the identity at steady state)"
            f" at this operating point: {res.message}")
    return res.x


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


def find_operating_point(sys, initial_state=0., inputs=None, outputs=None,
                         t=0, params=None, **kwargs):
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
    **kwargs
        Any other keyword of `control.find_operating_point` (``iu, iy, ix,
        idx, dx0, root_method, root_kwargs, return_outputs,
        return_result``); unknown keywords raise TypeError.

    Returns
    -------
    control.OperatingPoint
        ``states``, ``inputs`` (external u) and ``outputs`` (external y);
        unpacks as ``xeq, ueq`` like python-control's.  It can be passed
        to `linearize`.

    Notes
    -----
    The equilibrium does not depend on the delay values.  Its stability
    does: use `wavecontrol.roots.characteristic_roots` on the
    linearisation.
    """
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError("find_operating_point: sys must be a DelaySystem or "
                        f"a python-control system, got {type(sys).__name__}")
    if _is_delay_system(sys):
        target = _closed_core(sys)
    else:
        target = sys
    return ct.find_operating_point(target, initial_state, inputs, outputs,
                                   t=t, params=params, **kwargs)


def linearize(sys, xeq, ueq=None, params=None, *, t=0, name=None,
              eps=1e-6, **kwargs):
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
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError("linearize: sys must be a DelaySystem or a "
                        f"python-control system, got {type(sys).__name__}")
    if isinstance(xeq, OperatingPoint):
        ueq = xeq.inputs if ueq is None else ueq
        xeq = xeq.states
        if xeq is None:
            raise ValueError("linearize: the operating point has no states "
                             "(the search failed); check its .result")
    if xeq is None:
        raise ValueError("linearize: xeq (state or OperatingPoint) is "
                         "required")
    if not _is_delay_system(sys):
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
    w = _solve_channels(core, m, t, x, u, params)
    if isinstance(core, ct.StateSpace):     # incl. LinearICSystem: exact
        lin = core
    else:
        lin = ct.linearize(core, x, np.concatenate([u, w]), t=t,
                           params=params, eps=eps, copy_names=True)
    if name is None:
        name = f"{getattr(sys, 'name', 'sys')}$linearized"
    return LinearDelaySystem(lin, np.asarray(sys.delays, float), name=name)
