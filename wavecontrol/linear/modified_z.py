"""Discretisation of the LFT of a delayed system (the work behind
`wavecontrol.c2d` and `LinearDelaySystem.sample`).

The continuous LFT (DESIGN.md section 1) with channel delays tau_c is
turned into a discrete LFT with whole-sample delays.  Each delay is split
as ``tau = k Ts + rho`` (``0 <= rho < Ts``).  With a zero-order hold
(`_zoh_exact`) the channels are classified first:

- *input channels* (``z_c = D21 u``: a held input, delayed) carry a signal
  that is piecewise constant on the grid shifted by rho: the modified
  z-transform gives it exactly, one extra state (the previous sample) per
  fractional channel, ``x[k+1] = Phi x[k] + G1 v[k] + G2 v[k-1]``;
- *output channels* (``w_c`` read only by the outputs ``y``): ``w_c(k Ts)
  = z_c((k - k_c - 1) Ts + (Ts - rho))`` is the core's channel output
  sampled between the samples, exactly, then delayed by whole samples;
- *internal channels* (in a loop): their signal ``z_c`` is taken as
  constant between samples (its sample at ``k Ts``), then delayed by
  ``tau_c`` -- the integer part exactly, the fraction as for an input
  channel.  This is the approximation MATLAB's ``c2d`` makes for internal
  delays; it is exact only when ``z_c`` is itself constant between samples.

Chains of pure delays (a delay feeding a delay) are first merged into
single channels (`_merge_chains`), so that they are classified by where
their ends are.  The first-order hold (`_foh_exact`) does the same with
the linear interpolation of the samples (fractional output delays
refused).  Other methods discretise the core as python-control does and
keep the whole-sample delays exact; a fractional part then needs a Thiran
section (`fractional='thiran'`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla
import control as ct

from ..core.arrays import positive_float
from .lft import _LFT
from .pade import _blockdiag, _close, _shift_register, thiran

__all__: list = []

#: a delay within this relative distance of a whole number of samples is
#: that number (as `core.join` rounds delays into a discrete time base)
_WHOLE_TOL = 1e-9
_MERGE_CAP = 64            # channels added by chain merging, at most


@dataclass(frozen=True)
class _Split:
    """Channel delays in samples: ``tau = (k + frac) Ts``."""
    k: np.ndarray          # whole samples (int)
    rho: np.ndarray        # fractional part in seconds, 0 <= rho < Ts


def _split(tau, Ts) -> _Split:
    q = np.asarray(tau, float) / Ts
    r = np.round(q)
    whole = np.abs(q - r) <= _WHOLE_TOL * np.maximum(1.0, np.abs(q))
    k = np.where(whole, r, np.floor(q)).astype(int)
    rho = np.where(whole, 0.0, np.asarray(tau, float) - k * Ts)
    rho = np.clip(rho, 0.0, Ts)
    return _Split(k, rho)


# ---------------------------------------------------------------------------
# chains of pure delays
# ---------------------------------------------------------------------------

def _pure_delay_channel(lft, tol=0.0):
    """A channel d whose z is a combination of other channels' w only
    (C2[d] = 0, D21[d] = 0), not on a cycle through itself; else None."""
    for d in range(lft.m):
        row = lft.D22[d]
        if np.any(lft.C2[d]) or np.any(lft.D21[d]) or not np.any(row) \
                or row[d] != 0:
            continue
        src = np.flatnonzero(row)
        if np.any(lft.D22[src, d]):
            continue                       # d -> c -> d: a cycle
        return d
    return None


def _merge_one(lft, d):
    """Replace the pure-delay channel d, w_d(t) = sum_c g_c z_c(t - tau_c -
    tau_d), by one channel per source c (delay tau_c + tau_d, z = g_c z_c),
    each read where w_d was read."""
    src = np.flatnonzero(lft.D22[d])
    g = lft.D22[d, src]
    keep = np.array([c for c in range(lft.m) if c != d], dtype=int)
    C2 = np.vstack([lft.C2[keep], g[:, None] * lft.C2[src]])
    D21 = np.vstack([lft.D21[keep], g[:, None] * lft.D21[src]])
    rows = np.vstack([lft.D22[keep], g[:, None] * lft.D22[src]])
    # columns: the kept channels, then the new ones (each = old column d)
    new_col = rows[:, [d]]
    D22 = np.hstack([rows[:, keep], np.repeat(new_col, src.size, axis=1)])
    B2 = np.hstack([lft.B2[:, keep], np.repeat(lft.B2[:, [d]], src.size, 1)])
    D12 = np.hstack([lft.D12[:, keep],
                     np.repeat(lft.D12[:, [d]], src.size, 1)])
    tau = np.concatenate([lft.tau[keep], lft.tau[src] + lft.tau[d]])
    return replace(lft, B2=B2, C2=C2, D12=D12, D21=D21, D22=D22, tau=tau)


def _drop_unread(lft):
    """Drop the channels whose w nothing reads."""
    used = np.any(lft.B2, axis=0) | np.any(lft.D12, axis=0) | \
        np.any(lft.D22, axis=0)
    if used.all():
        return lft
    k = np.flatnonzero(used)
    return replace(lft, B2=lft.B2[:, k], C2=lft.C2[k], D12=lft.D12[:, k],
                   D21=lft.D21[k], D22=lft.D22[np.ix_(k, k)], tau=lft.tau[k])


def _merge_chains(lft):
    """Merge chains of pure delays (bounded: at most `_MERGE_CAP` channels
    added; beyond, the rest stay as they are, which is still exact in the
    representation, only classified as internal)."""
    m0 = lft.m
    for _ in range(4 * m0 + 8):
        d = _pure_delay_channel(lft)
        if d is None:
            break
        merged = _drop_unread(_merge_one(lft, d))
        if merged.m > m0 + _MERGE_CAP:
            break
        lft = merged
    return _drop_unread(lft)


def channel_kinds(lft):
    """'input', 'output' or 'internal' for each channel (see the module
    docstring)."""
    kinds = []
    for c in range(lft.m):
        if not np.any(lft.C2[c]) and not np.any(lft.D22[c]):
            kinds.append("input")
        elif not np.any(lft.B2[:, c]) and not np.any(lft.D22[:, c]):
            kinds.append("output")
        else:
            kinds.append("internal")
    return kinds


# ---------------------------------------------------------------------------
# zero-order hold, exact in the delays
# ---------------------------------------------------------------------------

class _Hold:
    """Integrals of e^{A r} over the pieces of a sampling interval."""

    def __init__(self, A):
        self.A = A
        self.n = A.shape[0]
        self._cache = {}

    def phi_f(self, h):
        """(e^{A h}, int_0^h e^{A r} dr)."""
        h = float(h)
        if h not in self._cache:
            n = self.n
            if n == 0:
                self._cache[h] = (np.zeros((0, 0)), np.zeros((0, 0)))
            else:
                M = np.zeros((2 * n, 2 * n))
                M[:n, :n] = self.A * h
                M[:n, n:] = np.eye(n) * h
                E = sla.expm(M)
                self._cache[h] = (E[:n, :n], E[:n, n:])
        return self._cache[h]

    def pieces(self, b, rho, sigma):
        """Coefficients (P1, P2) of v[k] and v[k-1] in x(k Ts + sigma) for
        the input b v(t), v held on the grid shifted by rho."""
        if sigma <= rho:
            return np.zeros_like(b), self.phi_f(sigma)[1] @ b
        P1 = self.phi_f(sigma - rho)[1] @ b
        if rho == 0:
            return P1, np.zeros_like(b)
        return P1, self.phi_f(sigma - rho)[0] @ (self.phi_f(rho)[1] @ b)


def _zoh_exact(lft, Ts):
    """The discrete LFT (channel delays in samples, zeros not yet folded)
    and the channel kinds, by the zero-order hold with exact fractional
    delays (module docstring)."""
    lft = _merge_chains(lft)
    kinds = channel_kinds(lft)
    sp = _split(lft.tau, Ts)
    n, nu, ny, m = lft.n, lft.nu, lft.ny, lft.m
    held = [c for c in range(m) if kinds[c] != "output"]
    outs = [c for c in range(m) if kinds[c] == "output"]
    frac = [c for c in held if sp.rho[c] > 0]
    fpos = {c: i for i, c in enumerate(frac)}
    nf = len(frac)
    hold = _Hold(lft.A)
    Phi, F = hold.phi_f(Ts)

    N = n + nf
    A = np.zeros((N, N))
    B = np.zeros((N, nu + m))
    C = np.zeros((ny + m, N))
    D = np.zeros((ny + m, nu + m))
    A[:n, :n] = Phi
    B[:n, :nu] = F @ lft.B1
    for c in held:
        P1, P2 = hold.pieces(lft.B2[:, c], sp.rho[c], Ts)
        B[:n, nu + c] = P1
        if c in fpos:
            A[:n, n + fpos[c]] = P2
            B[n + fpos[c], nu + c] = 1.0        # s_c[k+1] = v_c[k]

    def read_at_sample(rowC, rowD, Wrow):
        """x, u and the held channels at t = k Ts into (C, D) rows."""
        rowC[:n] += Wrow[0]
        rowD[:nu] += Wrow[1]
        for c in held:
            coef = Wrow[2][c]
            if coef == 0:
                continue
            if c in fpos:
                rowC[n + fpos[c]] += coef        # v_c(k Ts) = v_c[k-1]
            else:
                rowD[nu + c] += coef
    for i in range(ny):
        read_at_sample(C[i], D[i], (lft.C1[i], lft.D11[i], lft.D12[i]))
        for c in outs:
            D[i, nu + c] += lft.D12[i, c]
    for c in held:
        read_at_sample(C[ny + c], D[ny + c],
                       (lft.C2[c], lft.D21[c], lft.D22[c]))
    delays = sp.k.astype(float).copy()
    for c in outs:
        sigma = Ts - sp.rho[c] if sp.rho[c] > 0 else 0.0
        if sp.rho[c] > 0:
            delays[c] += 1
        _between_samples(hold, lft, c, sigma, sp, held, fpos,
                         C[ny + c], D[ny + c])
    out = _LFT(A=A, B1=B[:, :nu], B2=B[:, nu:], C1=C[:ny], C2=C[ny:],
               D11=D[:ny, :nu], D12=D[:ny, nu:], D21=D[ny:, :nu],
               D22=D[ny:, nu:], tau=delays, dt=Ts, name=lft.name,
               inputs=lft.inputs, outputs=lft.outputs,
               states=tuple(lft.states) + tuple(
                   f"frac${c}" for c in frac))
    return out, kinds


def _between_samples(hold, lft, c, sigma, sp, held, fpos, rowC, rowD):
    """Row of z_c(k Ts + sigma) in the discrete state and inputs."""
    n, nu = lft.n, lft.nu
    Phs, Fs = hold.phi_f(sigma)
    rowC[:n] += lft.C2[c] @ Phs
    rowD[:nu] += lft.C2[c] @ (Fs @ lft.B1) + lft.D21[c]
    for j in held:
        P1, P2 = hold.pieces(lft.B2[:, j], sp.rho[j], sigma)
        rowD[nu + j] += lft.C2[c] @ P1
        if j in fpos:
            rowC[n + fpos[j]] += lft.C2[c] @ P2
        g = lft.D22[c, j]
        if g:
            if sigma >= sp.rho[j]:
                rowD[nu + j] += g                  # v_j[k]
            else:
                rowC[n + fpos[j]] += g             # v_j[k-1]


# ---------------------------------------------------------------------------
# first-order hold, fractional input delays exact
# ---------------------------------------------------------------------------

class _Ramp:
    """Integrals of e^{A (Ts - s)} and of e^{A (Ts - s)} (s - a) / Ts over
    pieces [a, b] of a sampling interval."""

    def __init__(self, A, Ts):
        self.A, self.Ts, self.n = A, Ts, A.shape[0]

    def _f(self, L):
        n = self.n
        M = np.zeros((3 * n, 3 * n))
        M[:n, :n] = self.A * L
        M[:n, n:2 * n] = np.eye(n) * L
        M[n:2 * n, 2 * n:] = np.eye(n) * L
        E = sla.expm(M)
        return E[:n, n:2 * n], E[:n, 2 * n:]     # int e^{Ar}, int e^{Ar}(L-r)

    def piece(self, b, a, bnd):
        """(I0, I1) of the column b over [a, bnd]."""
        if self.n == 0 or bnd <= a:
            return np.zeros_like(b), np.zeros_like(b)
        E = sla.expm(self.A * (self.Ts - bnd))
        F1, F2 = self._f(bnd - a)
        return E @ (F1 @ b), E @ (F2 @ b) / self.Ts

    def coefficients(self, b, rho):
        """(N_prev, N_now, N_next): x[k+1] gets N_prev v[k-1] + N_now v[k]
        + N_next v[k+1] from the input b v(t), v the linear interpolation
        of its samples on the grid shifted by rho."""
        Ts = self.Ts
        I0, I1 = self.piece(b, rho, Ts)          # v[k] -> v[k+1]
        Np, Nn, Nx = np.zeros_like(b), I0 - I1, I1
        if rho > 0:                               # v[k-1] -> v[k] before rho
            J0, J1 = self.piece(b, 0.0, rho)
            c = (Ts - rho) / Ts
            Np = J0 - J1 - c * J0
            Nn = Nn + J1 + c * J0
        return Np, Nn, Nx


def _foh_exact(lft, Ts):
    """The first-order hold with fractional delays at the inputs exact (the
    interpolated input shifted by rho is the interpolation on the shifted
    grid); internal channels interpolated between their samples (as the
    hold does), whole-sample output delays read at the samples.  The
    non-causal term of the hold is removed by the state xi = x - N1 V[k]."""
    lft = _merge_chains(lft)
    kinds = channel_kinds(lft)
    sp = _split(lft.tau, Ts)
    n, nu, ny, m = lft.n, lft.nu, lft.ny, lft.m
    for c in range(m):
        if kinds[c] == "output" and sp.rho[c] > 0:
            raise ValueError(
                f"c2d: method='foh' samples fractional input delays exactly, "
                f"not the fractional output delay {lft.tau[c]:g} s of a "
                "MIMO system (or of one without the form e^(-sT) G(s)): "
                "use method='zoh' (exact), or fractional='thiran'")
    held = [c for c in range(m) if kinds[c] != "output"]
    frac = [c for c in held if sp.rho[c] > 0]
    fpos = {c: i for i, c in enumerate(frac)}
    ramp = _Ramp(lft.A, Ts)
    Bv = np.hstack([lft.B1, lft.B2])            # V = [u; w], w of `held`
    rho = np.concatenate([np.zeros(nu), sp.rho])
    cols = list(range(nu)) + [nu + c for c in held]
    N0, N1 = np.zeros((n, nu + m)), np.zeros((n, nu + m))
    Nm = np.zeros((n, nu + m))
    for j in cols:
        Nm[:, j], N0[:, j], N1[:, j] = ramp.coefficients(Bv[:, j], rho[j])
    Phi = _Hold(lft.A).phi_f(Ts)[0]
    N, nf = n + len(frac), len(frac)
    A = np.zeros((N, N))
    B = np.zeros((N, nu + m))
    A[:n, :n] = Phi
    B[:n] = Phi @ N1 + N0
    for c in frac:
        A[:n, n + fpos[c]] = Nm[:, nu + c]
        B[n + fpos[c], nu + c] = 1.0
    # v(k Ts): v[k] (whole delays, u) or (1 - c) v[k-1] + c v[k]
    Rx = np.zeros((nu + m, N))                  # V(k Ts) = Rx X + Rv V[k]
    Rv = np.eye(nu + m)
    for c in frac:
        w = (Ts - sp.rho[c]) / Ts
        Rv[nu + c, nu + c] = w
        Rx[nu + c, n + fpos[c]] = 1.0 - w
    Cx = np.hstack([np.eye(n), np.zeros((n, nf))])      # x = xi + N1 V[k]
    Cfull = np.vstack([lft.C1, lft.C2])
    Dfull = np.block([[lft.D11, lft.D12], [lft.D21, lft.D22]])
    C = Cfull @ Cx + Dfull @ Rx
    D = Cfull @ N1 + Dfull @ Rv
    out = _LFT(A=A, B1=B[:, :nu], B2=B[:, nu:], C1=C[:ny], C2=C[ny:],
               D11=D[:ny, :nu], D12=D[:ny, nu:], D21=D[ny:, :nu],
               D22=D[ny:, nu:], tau=sp.k.astype(float), dt=Ts,
               name=lft.name, inputs=lft.inputs, outputs=lft.outputs,
               states=tuple(lft.states) + tuple(f"frac${c}" for c in frac))
    return out, kinds


# ---------------------------------------------------------------------------
# the core by python-control's methods, channels by Thiran sections
# ---------------------------------------------------------------------------

def _core_sampled(lft, Ts, method, alpha, prewarp_frequency):
    """The core (inputs [u; w], outputs [y; z]) discretised as
    `control.sample_system` does, delays left as they are."""
    B = np.hstack([lft.B1, lft.B2])
    C = np.vstack([lft.C1, lft.C2])
    D = np.block([[lft.D11, lft.D12], [lft.D21, lft.D22]])
    if lft.n == 0:
        Ad, Bd, Cd, Dd = lft.A, B, C, D
    else:
        core = ct.ss(lft.A, B, C, D)
        kw = {} if method not in ("gbt", "bilinear", "tustin") else \
            {"prewarp_frequency": prewarp_frequency}
        sd = core.sample(Ts, method=method, alpha=alpha, **kw)
        Ad, Bd, Cd, Dd = (np.asarray(sd.A, float), np.asarray(sd.B, float),
                          np.asarray(sd.C, float), np.asarray(sd.D, float))
    nu, ny = lft.nu, lft.ny
    return replace(lft, A=Ad, B1=Bd[:, :nu], B2=Bd[:, nu:], C1=Cd[:ny],
                   C2=Cd[ny:], D11=Dd[:ny, :nu], D12=Dd[:ny, nu:],
                   D21=Dd[ny:, :nu], D22=Dd[ny:, nu:], dt=Ts)


def _thiran_split(tau, Ts, order):
    """(M, section): ``thiran(tau, Ts, order) = z^-M section(z)``, the
    all-pass section as a discrete state space (None for a whole number)."""
    sp = _split([tau], Ts)
    if sp.rho[0] == 0:
        return int(sp.k[0]), None
    D = tau / Ts
    N = int(np.ceil(D)) if order is None else int(order)
    M = max(0, int(np.ceil(D)) - N)
    sec = thiran((D - M) * Ts, Ts, N)
    return M, ct.ss(sec)


def _with_sections(lft, Ts, order):
    """Discrete core `lft` (delays still in seconds) with each fractional
    delay as a Thiran section after the channel's output: delays in
    samples (zeros not yet folded)."""
    m = lft.m
    delays = np.zeros(m)
    secs = []
    for c in range(m):
        M, sec = _thiran_split(lft.tau[c], Ts, order)
        delays[c] = M
        secs.append(sec)
    ns = [0 if s is None else s.nstates for s in secs]
    n, q = lft.n, int(sum(ns))
    As, Bs, Cs = np.zeros((q, q)), np.zeros((q, m)), np.zeros((m, q))
    Ds = np.eye(m)
    o = 0
    for c, s in enumerate(secs):
        if s is None:
            continue
        k = ns[c]
        As[o:o + k, o:o + k] = s.A
        Bs[o:o + k, c] = np.asarray(s.B).ravel()
        Cs[c, o:o + k] = np.asarray(s.C).ravel()
        Ds[c, c] = float(np.asarray(s.D).item())
        o += k
    A = np.block([[lft.A, np.zeros((n, q))], [Bs @ lft.C2, As]])
    B2 = np.vstack([lft.B2, Bs @ lft.D22])
    B1 = np.vstack([lft.B1, Bs @ lft.D21])
    C1 = np.hstack([lft.C1, np.zeros((lft.ny, q))])
    C2 = np.hstack([Ds @ lft.C2, Cs])
    states = tuple(lft.states) + tuple(
        f"thiran${c}[{i}]" for c in range(m) for i in range(ns[c]))
    return replace(lft, A=A, B1=B1, B2=B2, C1=C1, C2=C2,
                   D21=Ds @ lft.D21, D22=Ds @ lft.D22, tau=delays,
                   states=states)


def sample_lft(lft, Ts, method="zoh", fractional="exact", order=None,
               alpha=None, prewarp_frequency=None):
    """The discrete `_LFT` of the continuous `lft` (arguments checked by
    the caller), zero-sample channels folded into the core; and the
    channel kinds (ZOH with exact fractions) or None."""
    kinds = None
    sp = _split(lft.tau, Ts)
    if method == "zoh" and fractional == "exact":
        out, kinds = _zoh_exact(lft, Ts)
    elif method == "foh" and fractional == "exact" and np.any(sp.rho > 0):
        out, kinds = _foh_exact(lft, Ts)
    else:
        if fractional == "exact" and np.any(sp.rho > 0):
            c = int(np.argmax(sp.rho > 0))
            raise ValueError(
                f"c2d: the delay {lft.tau[c]:g} s is {lft.tau[c] / Ts:.6g} "
                f"samples of {Ts:g} s; method='{method}' has no exact form "
                "of a fractional delay: use method='zoh' (exact), or "
                "fractional='thiran' (an all-pass approximation)")
        core = _core_sampled(lft, Ts, method, alpha, prewarp_frequency)
        out = _with_sections(core, Ts, order)
    if not all(np.all(np.isfinite(M)) for M in (out.A, out.B1, out.B2,
                                                 out.C1, out.C2)):
        raise ValueError(f"c2d: sampling with Ts = {Ts:g} s overflows (the "
                         "sampled matrices are not finite: Ts times the "
                         "core's rates is too large); give a shorter Ts")
    return out.fold_zero_delays(), kinds


# ---------------------------------------------------------------------------
# arguments and the whole system
# ---------------------------------------------------------------------------

#: methods taken (python-control's names, MATLAB's 'tustin' and 'matched')
METHODS = ("zoh", "foh", "tustin", "bilinear", "gbt", "euler",
           "backward_diff", "matched")


def check_sample_args(Ts, method, alpha, prewarp_frequency, fractional,
                      thiran_order, who="c2d"):
    """Validate the arguments of a discretisation; returns (Ts, method)
    with 'tustin' spelled 'bilinear'."""
    if isinstance(Ts, bool) or not isinstance(Ts, (int, float, np.integer,
                                                   np.floating)):
        raise TypeError(f"{who}: Ts must be a sampling time in seconds (a "
                        f"real number > 0), got {Ts!r}")
    Ts = float(Ts)
    if not np.isfinite(Ts) or Ts <= 0:
        raise ValueError(f"{who}: Ts must be a sampling time > 0 and "
                         f"finite, got {Ts}")
    if method not in METHODS:
        raise ValueError(f"{who}: unknown method {method!r}; use one of "
                         f"{', '.join(repr(m) for m in METHODS)}")
    if alpha is not None and method != "gbt":
        raise ValueError(f"{who}: alpha weights the generalised bilinear "
                         "transformation only; give method='gbt' or drop "
                         "alpha")
    if prewarp_frequency is not None and method not in (
            "tustin", "bilinear", "gbt"):
        raise ValueError(f"{who}: prewarp_frequency is for method='tustin' "
                         f"(or 'bilinear', 'gbt'), not {method!r}")
    if prewarp_frequency is not None:
        positive_float(prewarp_frequency, f"{who}: prewarp_frequency "
                       "(rad/s, below the Nyquist frequency pi/Ts)")
    if fractional not in ("exact", "thiran"):
        raise ValueError(f"{who}: fractional must be 'exact' (modified "
                         "z-transform, method='zoh') or 'thiran' (all-pass "
                         f"approximation), got {fractional!r}")
    if thiran_order is not None:
        if fractional != "thiran":
            raise ValueError(f"{who}: thiran_order is the order of the "
                             "Thiran sections of fractional='thiran'; give "
                             "that, or drop thiran_order")
        if isinstance(thiran_order, bool) or not isinstance(
                thiran_order, (int, np.integer)) or thiran_order < 1:
            raise ValueError(f"{who}: thiran_order must be a positive "
                             f"integer, got {thiran_order!r}")
    return Ts, ("bilinear" if method == "tustin" else method)


def _matched(sys, Ts, fractional, order):
    """Matched pole-zero mapping of a SISO e^{-sT} G(s): G mapped by
    python-control, T in samples (a Thiran section for a fraction)."""
    ff = sys.factored_form() if sys.ninputs == 1 and sys.noutputs == 1 \
        else None
    if ff is None:
        raise ValueError(
            f"c2d: method='matched' maps the poles and zeros of a SISO "
            f"transfer function; '{sys.name}' is not e^(-sT) G(s) with G "
            "rational (internal delays, or several inputs or outputs): use "
            "method='zoh' or 'tustin'")
    T = float(ff.input_delay[0] + ff.output_delay[0])
    Gd = ct.sample_system(ct.tf(ff.rational), Ts, method="matched")
    k, sec = _thiran_split(T, Ts, order)
    if sec is not None:
        if fractional != "thiran":
            raise ValueError(
                f"c2d: the delay {T:g} s is {T / Ts:.6g} samples of {Ts:g} "
                "s; method='matched' has no exact form of a fractional "
                "delay: use method='zoh' (exact), or fractional='thiran'")
        Gd = Gd * ct.tf(sec)
    return _siso_input_delay(ct.ss(Gd), float(k), Ts, sys)


def _siso_input_delay(G, delay, dt, sys):
    """The `_LFT` of the SISO state space G with one input delay (none if
    zero), named after `sys`."""
    A, B, C, D = (np.asarray(M, float) for M in (G.A, G.B, G.C, G.D))
    n = A.shape[0]
    names = dict(name=sys.name, inputs=tuple(sys.input_labels),
                 outputs=tuple(sys.output_labels),
                 states=tuple(f"x[{i}]" for i in range(n)))
    if delay == 0:
        return _LFT(A=A, B1=B, B2=np.zeros((n, 0)), C1=C,
                    C2=np.zeros((0, n)), D11=D, D12=np.zeros((1, 0)),
                    D21=np.zeros((0, 1)), D22=np.zeros((0, 0)),
                    tau=np.zeros(0), dt=dt, **names)
    return _LFT(A=A, B1=np.zeros((n, 1)), B2=B, C1=C, C2=np.zeros((1, n)),
                D11=np.zeros((1, 1)), D12=D, D21=np.ones((1, 1)),
                D22=np.zeros((1, 1)), tau=np.array([delay]), dt=dt, **names)


def _output_delay_to_input(sys, Ts):
    """A SISO ``e^{-s To} G(s) e^{-s Ti}`` whose output delay has a
    fraction, as ``G(s) e^{-s (Ti + To)}`` (the same system: the delays
    commute with G), so that the first-order hold samples it exactly;
    None when `sys` has no such form."""
    if sys.ninputs != 1 or sys.noutputs != 1:
        return None
    ff = sys.factored_form()
    if ff is None or _split(ff.output_delay, Ts).rho[0] == 0:
        return None
    T = float(ff.input_delay[0] + ff.output_delay[0])
    return _siso_input_delay(ct.ss(ff.rational), T, 0, sys)


def sample_delayed(sys, Ts, method="zoh", alpha=None, prewarp_frequency=None,
                   fractional="exact", thiran_order=None):
    """The discrete `_LFT` of the continuous linear delayed system `sys`
    (a `LinearDelaySystem`), arguments validated here."""
    Ts, method = check_sample_args(Ts, method, alpha, prewarp_frequency,
                                   fractional, thiran_order)
    if not sys.isctime():
        raise ValueError(f"c2d: '{sys.name}' is already discrete-time "
                         f"(dt={sys.dt}); c2d samples a continuous-time "
                         "system")
    if method == "matched":
        return _matched(sys, Ts, fractional, thiran_order)
    lft = None
    if method == "foh" and fractional == "exact":
        lft = _output_delay_to_input(sys, Ts)
    lft = sys._blocks() if lft is None else lft
    return sample_lft(lft, Ts, method, fractional, thiran_order, alpha,
                      prewarp_frequency)[0]


def absorbed(lft):
    """(A, B, C, D) of the discrete `lft` with each delay of d samples as
    a shift register (z^-d, d states): the exact delay-free realisation."""
    if lft.m == 0:
        return lft.A, lft.B1, lft.C1, lft.D11
    secs = [_shift_register(d) for d in lft.tau]
    Ap, Bp, Cp, Dp, _ = _blockdiag(secs, lft.m)
    return _close(lft, Ap, Bp, Cp, Dp, "absorb_delay")
