"""Whether the negative unity-feedback loop of a SISO ``L`` is stable.

* ``L = R(s) e^{-sT}`` (continuous, the delay-factor form of `crossover`):
  the classical delay argument counts the closed-loop roots in the right
  half-plane exactly, without a root search.  At T = 0 they are the
  eigenvalues of the delay-free closed loop.  As T grows, roots cross the
  imaginary axis only at the gain crossovers w_c (``|R(j w_c)| = 1``), at
  the delays ``(theta_c + 2 pi k) / w_c``, k >= 0, with theta_c the phase
  margin of R at w_c in [0, 2 pi); a pair crosses to the right where
  ``|R|`` decreases through w_c and to the left where it increases
  (``Re ds/dT`` has the sign of ``-d|R|/dw``).  Hence

      Z(T) = Z(0) + 2 sum_c sign_c #{k >= 0: (theta_c + 2 pi k) / w_c < T}.

  This is the argument behind the delay margin ``PM / w_c`` of a loop
  stable at zero delay, summed over every gain crossover.
* Otherwise: the characteristic roots of the closed loop, within the time
  budget; a search that cannot decide gives None ('unknown'), never a
  verdict from an abscissa that was not computed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .count import count_roots
from .delay_free import _fold_stack
from .frequency import _feedback_lft
from .spectrum import characteristic_roots
from .system import LinearDelaySystem

__all__: list[str] = []

#: closed loops up to this many states are decided by a root count first
#: (dense determinants along the axis; larger ones by the root search)
_COUNT_MAX_STATES = 200


@dataclass
class _Verdict:
    stable: Optional[bool]
    n_unstable: Optional[int]
    abscissa: float
    method: str
    reason: str = ""


def _zero_delay_roots(lft):
    """Eigenvalues of the delay-free closed loop, or None if ill-posed."""
    ev, ok = _zero_delay_roots_stack(lft.stack_mats())
    return ev[0] if ok[0] else None


def _zero_delay_roots_stack(mats):
    """`_zero_delay_roots` of a stack of same-sized SISO LFTs (the nine
    stacked matrices): the negative unity feedback u = -y, then every
    channel at zero delay folded in (as `_feedback_lft` and
    `fold_zero_delays` do: ill-posed when ``cond(I + D11) > 1e12`` or the
    folded channels form a singular algebraic loop): the eigenvalues
    ``(P, n)`` and the mask of the well-posed members (the eigenvalues of
    the others are meaningless)."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = mats
    P, n, m, ny = A.shape[0], A.shape[1], B2.shape[2], D11.shape[1]
    Mf = np.eye(ny) + D11
    ok = np.linalg.cond(Mf) <= 1e12
    K = -np.linalg.inv(np.where(ok[:, None, None], Mf, np.eye(ny)))
    none = np.zeros((P, 0, 0))
    Acl, _, _, _, folded = _fold_stack((
        A + B1 @ K @ C1, np.zeros((P, n, 0)), B2 + B1 @ K @ D12,
        np.zeros((P, 0, n)), C2 + D21 @ K @ C1, none, np.zeros((P, 0, m)),
        np.zeros((P, m, 0)), D22 + D21 @ K @ D12))
    ok &= folded
    ev = np.linalg.eigvals(Acl) if n else np.zeros((P, 0), complex)
    return ev, ok


def _feedthrough(lft):
    """R(j inf) of the delay-free loop: D11 + D12 (I - D22)^-1 D21."""
    return _feedthrough_stack(lft.stack_mats())[0]


def _feedthrough_stack(mats):
    """`_feedthrough` of a stack of same-sized SISO LFTs (inf where
    ``I - D22`` is singular)."""
    D11, D12, D21, D22 = mats[5:]
    M = np.eye(D22.shape[1]) - D22
    try:
        X = np.linalg.solve(M, D21)
    except np.linalg.LinAlgError:
        return np.array([_feedthrough_one(*x) for x in zip(D11, D12, D21,
                                                             M)])
    return (D11 + D12 @ X)[:, 0, 0].astype(complex)


def _feedthrough_one(D11, D12, D21, M):
    try:
        return complex((D11 + D12 @ np.linalg.solve(M, D21))[0, 0])
    except np.linalg.LinAlgError:
        return complex(np.inf)


def _crossing_counts(r, Rc, T, wc):
    """2 sign_c N_c(T) of gain crossovers (arrays, one entry each) from
    ``r (N, 2)``, ``|R|`` at ``wc (1 -+ 1e-7)``, ``Rc = R(j wc)`` and the
    loop delays ``T``; with a status each: 0 counted, 1 tangent (``|L|``
    tangent to 1: the crossing direction is undetermined), 2 a critical
    delay (a root on the imaginary axis)."""
    sign = np.where(r[:, 1] < r[:, 0], 1, -1)
    theta = np.remainder(np.angle(Rc) + np.pi, 2 * np.pi)
    x = (T * wc - theta) / (2 * np.pi)
    # (a non-finite R at the crossover leaves the direction undetermined)
    tangent = ~np.all(np.isfinite(r), axis=1) | (r[:, 0] == r[:, 1]) | \
        ~np.isfinite(x)
    # x is known to ~ eps |x| (the rounding of w_c T)
    with np.errstate(invalid="ignore"):
        critical = (x >= 0) & (np.abs(x - np.round(x)) <=
                               1e-9 + 4e-16 * np.abs(x))
        n = np.where(x < 0, 0.0, np.floor(x) + 1)
    k = 2 * sign * np.where(tangent, 0, n).astype(np.int64)
    status = np.where(tangent, 1, np.where(critical, 2, 0))
    return k, status


def _crossing_values(R_of_w, wcs):
    """What `_crossing_count` needs at the gain crossovers `wcs`: ``|R|``
    just below and above each (rows), and R at each."""
    if not wcs.size:
        return np.zeros((0, 2)), np.zeros(0, complex)
    r = np.abs(R_of_w(np.concatenate([wcs * (1 - 1e-7), wcs * (1 + 1e-7)])))
    return r.reshape(2, -1).T, R_of_w(wcs)


def _delay_count(lft, cr) -> Optional[_Verdict]:
    """The classical count for L = R e^{-sT}; None when it does not apply
    (then the reason is in the returned None's place: see `_verdict`)."""
    wcs = cr.wgc_all[cr.wgc_all > 0]
    r, Rc = _crossing_values(cr.R_of_w, wcs)
    return _delay_count_at(T=cr.T, wcs=wcs, r=r, Rc=Rc,
                           d=_feedthrough(lft), ev=_zero_delay_roots(lft))


def _delay_count_at(*, T, wcs, r, Rc, d, ev) -> Optional[_Verdict]:
    """`_delay_count` from the positive gain crossovers `wcs` of every
    band, `_crossing_values` there, the feedthrough `d` of R and the
    roots `ev` of the delay-free closed loop (None: ill-posed), all
    evaluated by the caller."""
    ok = np.array([ev is not None])
    ev = np.zeros((1, 0), complex) if ev is None else np.asarray(ev)[None]
    return _delay_counts(np.array([float(T)]), np.zeros(wcs.size, int),
                         wcs, r, Rc, np.array([d]), ev, ok)[0]


def _delay_counts(T, rows, wcs, r, Rc, d, ev, ok) -> list:
    """`_delay_count_at` of P loops at once: their delays ``T (P,)``, the
    positive gain crossovers `wcs` of all of them (member `rows`, in
    order of frequency within a member) with `_crossing_values` there
    (``r``, ``Rc``), the feedthroughs ``d (P,)``, and the delay-free
    closed loops' roots ``ev (P, n)``, where ``ok`` (the others are
    ill-posed).  A list of P verdicts, None where the count does not
    apply."""
    method = "delay argument at the gain crossovers (count, no root search)"
    P = T.size
    k, status = _crossing_counts(r, Rc, T[rows], wcs)
    # the first crossover per member that stops the count (in order)
    first = np.full(P, -1)
    stop = np.flatnonzero(status != 0)
    members, at = np.unique(rows[stop], return_index=True)
    first[members] = stop[at]
    with np.errstate(invalid="ignore"):
        tol = 1e-9 * np.maximum(1.0, np.abs(ev))
        on_axis = np.any(np.abs(ev.real) <= tol, axis=1)
    Z = np.sum(ev.real > 0, axis=1) + np.bincount(
        rows, weights=k, minlength=P).astype(np.int64)
    applies = (np.abs(d) < 1 - 1e-9) & ok
    out: list = []
    for p in range(P):
        v = None
        if not applies[p]:
            pass
        elif on_axis[p]:
            v = _Verdict(False, None, np.nan, method, "the delay-free closed "
                         "loop has a root on the imaginary axis")
        elif first[p] >= 0:
            if status[first[p]] == 2:
                v = _Verdict(False, None, np.nan, method, (
                    f"T = {float(T[p]):.10g} is a critical delay of the gain "
                    f"crossover {wcs[first[p]]:.6g} rad/s: a root on the "
                    "imaginary axis (marginal)"))
        elif Z[p] >= 0:     # Z < 0: a crossover was missed: do not guess
            v = _Verdict(bool(Z[p] == 0), int(Z[p]), np.nan, method, "")
        out.append(v)
    return out


def _count_verdict(sys, timeout) -> Optional[_Verdict]:
    """From the number of closed-loop roots in the closed right half-plane
    (the argument principle, `count_roots`); None when the count is
    incomplete or does not apply (discrete time, large cores)."""
    rc = count_roots(sys, 0.0, timeout=timeout, progress=False)
    if not rc.complete or rc.count is None or not np.isfinite(rc.count):
        return None
    method = "root count of the closed loop (argument principle)"
    if rc.on_line or rc.structural:
        return _Verdict(False, None, np.nan, method, "a root on the "
                        "stability boundary (marginal)")
    n = int(rc.count)
    return _Verdict(n == 0, n, np.nan, method)


def _root_verdict(lft, timeout) -> _Verdict:
    """From the number of closed-loop roots right of the axis when it can
    be counted, else from the characteristic roots (within the budget)."""
    cl = _feedback_lft(lft)
    sys = LinearDelaySystem.from_matrices(
        cl.A, None, cl.B2, None, cl.C2, None, None, None, cl.D22,
        delays=cl.tau, dt=cl.dt if cl.dt else 0)
    if not cl.dt and cl.n <= _COUNT_MAX_STATES:
        t0 = time.monotonic()
        counted = _count_verdict(sys, timeout)
        if counted is not None:
            return counted
        if timeout is not None:
            timeout = max(timeout - (time.monotonic() - t0), 0.1 * timeout)
    # only the roots near and right of the boundary are needed
    f = np.abs(np.linalg.eigvals(cl.A)) if cl.n else np.zeros(0)
    band = 1e-6 * max(1.0, float(f.max()) if f.size else 1.0)
    r = characteristic_roots(sys, real_min=(1.0 - band) if cl.dt else -band,
                             timeout=timeout)
    v = r.verdict
    method = "characteristic roots of the closed loop"
    a = r.spectral_abscissa - (1.0 if r.dt else 0.0)
    if v == "stable":
        return _Verdict(True, 0, a, method)
    if v == "unstable":
        n = int(np.sum(r.multiplicities[
            (np.abs(r.roots) > 1) if r.dt else (r.roots.real > 0)]))
        return _Verdict(False, n if r.complete else None,
                        a if r.complete else np.nan, method,
                        "" if r.complete else r.reason)
    if v == "marginal":
        return _Verdict(False, None, a, method, "a root on the stability "
                        "boundary (marginal)")
    return _Verdict(None, None, np.nan, method,
                    f"the root search could not decide ({r.reason}); pass a "
                    "larger timeout=")


def _rational_verdict(lft) -> _Verdict:
    """A loop without delays: the eigenvalues of the closed loop."""
    cl = _feedback_lft(lft)
    ev = np.linalg.eigvals(cl.A) if cl.n else np.zeros(0, complex)
    x = np.abs(ev) - 1.0 if lft.dt else ev.real
    a = float(x.max()) if x.size else -np.inf
    tol = 1e-9 * np.maximum(1.0, np.abs(ev))
    method = "eigenvalues of the closed loop (no delay)"
    if np.any(np.abs(x) <= tol):
        return _Verdict(False, None, a, method, "a root on the stability "
                        "boundary (marginal)")
    n = int(np.sum(x > 0))
    return _Verdict(n == 0, n, a, method)


def _verdict(lft, cr, timeout) -> _Verdict:
    """The stability verdict of the loop, the cheapest way that applies."""
    if lft.m == 0:
        return _rational_verdict(lft)
    if cr.R_of_w is not None:
        v = _delay_count(lft, cr)
        if v is not None:
            return v
    return _searched_verdict(lft, timeout)


def _searched_verdict(lft, timeout) -> _Verdict:
    """The verdict from the closed loop's root count or roots, within the
    budget (when the delay argument does not apply)."""
    t0 = time.monotonic()
    v = _root_verdict(lft, timeout)
    if timeout is not None and time.monotonic() - t0 > timeout and \
            v.stable is None:
        v.reason = v.reason or f"the timeout ({timeout:g} s) was reached"
    return v
