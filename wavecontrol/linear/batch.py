"""Frequency responses and loop margins of many variants of one diagram.

`batch_frequency_response`, `batch_allmargin` and `batch_stability_margins`
take a sequence of delayed (or plain) linear systems -- the members of an
ensemble: sweeps of gains, plant uncertainty, Monte Carlo -- and return,
member by member, what `frequency_response`, `allmargin` and
`stability_margins` return for each, with the work done in stacked arrays
over the members (`stacked._transfer_stack`) instead of one call per
member.  The margins' vectorised crossover search is in `batch_margins`.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np
import control as ct
from numpy.typing import ArrayLike

from .batch_members import BatchList, _Budget, _groups, _mark, _members
from .batch_margins import _batch_margins
from .frequency import (_Responses, _check_omega, _feature_range,
                        _limits_from, _point)
from .loop_margin import _TIMEOUT
from .stacked import _transfer_stack

#: member-frequency points per block (the budget is checked between blocks)
_BLOCK_POINTS = 200_000

__all__ = ["batch_frequency_response", "batch_allmargin",
           "batch_stability_margins", "BatchList"]


def _shared_grid(groups, dt, num):
    """The default grid of `frequency_response` widened to every member's
    band: one decade beyond all core eigenvalue moduli and inverse delays
    of all members (the band of the smallest and of the largest of them
    all: the bands grow with them)."""
    lo, hi = np.inf, 0.0
    for g in groups:
        A = np.stack([l.A for l in g.lfts])
        ev = np.linalg.eigvals(A) if A.shape[1] else \
            np.zeros((A.shape[0], 0), complex)
        fmin, fmax = _feature_range(ev, np.stack([l.tau for l in g.lfts]),
                                    dt)
        has = ~np.isnan(fmin)
        bands = [_limits_from(np.zeros(0), dt)] if not has.all() else []
        if has.any():
            bands.append(_limits_from(np.array(
                [fmin[has].min(), fmax[has].max()]), dt))
        for lim in bands:
            lo, hi = min(lo, lim[0]), max(hi, lim[1])
    return np.logspace(np.log10(lo), np.log10(hi), num)


def batch_frequency_response(
        systems: Sequence[Any], omega: Optional[ArrayLike] = None, *,
        omega_num: Optional[int] = None,
        timeout: Optional[float] = None) -> ct.FrequencyResponseList:
    """Exact frequency responses of many systems on one frequency grid.

    Parameters
    ----------
    systems : sequence of LinearDelaySystem, DelaySystem or LTI, or Ensemble
        The members (linear, or a `DelaySystem` with a linear or declared
        linear core; non-linear members need their own operating point:
        linearise them first with `wavecontrol.linearize`).  Members may
        differ in structure; they must share one timebase.
    omega : array_like, optional
        Frequencies (rad/s), shared by all members (sorted).  Default:
        `omega_num` log-spaced points over the union of the members'
        default bands (each the band `frequency_response` would choose
        for it: a decade beyond its core eigenvalue moduli and inverse
        delays; up to pi/dt in discrete time).
    omega_num : int, optional
        Number of default points (default 1000, as `frequency_response`).
    timeout : float or None, optional
        Time budget of the whole call in seconds (default None: no limit,
        as `frequency_response`).  Past it, the members not computed are
        None in the result and a RuntimeWarning names them.

    Returns
    -------
    control.FrequencyResponseList
        One `FrequencyResponseData` per member, in order, each equal to
        ``wavecontrol.frequency_response(member, omega)``; the list has
        the attributes ``complete``, ``not_done`` and ``fallback`` of
        `BatchList` (``fallback`` is always empty here).

    Raises
    ------
    TypeError
        `systems` not a sequence of systems, a member that is not a
        system, `timeout` not a number.
    ValueError
        An empty `systems`, a member that needs an operating point,
        members on different timebases, a bad `omega` (empty, negative,
        non-finite, above the Nyquist frequency) or `omega_num` < 2, or
        both `omega` and `omega_num`.

    Notes
    -----
    Members with the same structure (state, channel, input and output
    counts) are evaluated together: at every frequency of every member one
    solve of the characteristic matrix of its closed channels, all of them
    in stacked arrays (Gaussian elimination with partial pivoting, entry
    by entry over all points, for matrices up to 8 x 8; `numpy.linalg.
    solve` beyond), the kernel `frequency_response` uses for one system,
    so the results are equal to rounding (bit for bit where the same
    operations run).  Members of different
    structure form separate groups (no error); the cost is per group plus
    per member (building the result objects).  No sparsity is used: a
    member with a large core costs a dense solve of its size per
    frequency.  The budget is checked between blocks of members, so a
    block in progress finishes past it.
    """
    func = "batch_frequency_response"
    budget = _Budget(timeout, func)
    systems, lfts = _members(systems, func)
    dt = lfts[0].dt
    groups = _groups(lfts)
    w: np.ndarray
    if omega is None:
        num = 1000 if omega_num is None else int(omega_num)
        if num < 2:
            raise ValueError(f"{func}: omega_num must be >= 2")
        w = _shared_grid(groups, dt, num)
        if dt:
            w = np.minimum(w, np.pi / dt)
    else:
        if omega_num is not None:
            raise ValueError(f"{func}: give either omega or omega_num, "
                             "not both")
        w = np.sort(_check_omega(omega, dt, func))
    s = _point(lfts[0], w)
    out: list = [None] * len(lfts)
    not_done: list = []
    response = _Responses()
    for g in groups:
        block = max(1, _BLOCK_POINTS // w.size)
        for b0 in range(0, len(g.index), block):
            idx = list(range(b0, min(b0 + block, len(g.index))))
            if budget.out():
                not_done += [g.index[k] for k in idx]
                continue
            mats, tau = g.stack(idx)
            G = _transfer_stack(mats, tau, dt, np.broadcast_to(
                s, (len(idx), s.size)))
            for k, Gk in zip(idx, G):
                i = g.index[k]
                out[i] = response(g.lfts[k], w, Gk, systems[i])
    res = ct.FrequencyResponseList(out)
    return _mark(res, not_done, [], func, timeout)


def batch_allmargin(systems: Sequence[Any], *,
                    timeout: Optional[float] = _TIMEOUT) -> BatchList:
    """All loop margins of many SISO loops (`allmargin`, member by member).

    Parameters
    ----------
    systems : sequence of LinearDelaySystem, DelaySystem or LTI, or Ensemble
        The loop transfer functions (negative unity feedback assumed),
        linear; one timebase.
    timeout : float or None, optional
        Time budget of the whole call in seconds (default 10, the budget
        of one `allmargin` verdict; None: no limit).  Members that fall
        back to `allmargin` get what is left of it as their verdict's
        budget.  Past it, the members not computed are None and a
        RuntimeWarning names them.

    Returns
    -------
    BatchList
        One `AllMargins` per member, equal to ``wavecontrol.allmargin(
        member)``; attributes ``complete``, ``not_done``, ``fallback``.

    Raises
    ------
    TypeError, ValueError
        As `batch_frequency_response` (no `omega`), a member that is not
        SISO, or an ill-posed feedback loop.

    Notes
    -----
    The vectorised path takes the continuous loops ``L = R(s) e^{-sT}``
    (every path from input to output carries the same total delay T > 0,
    read from the channel graph of all members at once) whose default
    band holds at most 10 -180 deg crossovers (all of them listed, as by
    `allmargin`): the band, the log grid of R (padded to one length), the
    gain and -180 deg crossovers (sign changes on each member's grid,
    refined on all brackets of all members at once: Illinois steps and
    bisections to a few ulps), the margins, and the verdict of the delay
    argument from the same functions `allmargin` calls (`loop_verdict`:
    the delay-free closed loops' roots and the crossing counts), with R
    evaluated for all members at once through their complex Schur forms
    (`delay_free`, as `allmargin` evaluates it).  The per-member results
    then equal `allmargin`'s to rounding.  Every
    other member -- delay-free or discrete loops, delays inside the
    loop's own loops or several path delays (neutral loops among them),
    more than 10 -180 deg crossovers, a verdict the delay argument cannot
    give -- is computed by `allmargin` itself, or by its root verdict,
    and listed in ``fallback``: it costs what `allmargin` costs.  Only
    the default band is searched (no `omega_limits`), and non-linear
    members are not linearised here.
    """
    return _batch_margins(systems, "batch_allmargin", timeout, "all")


def batch_stability_margins(systems: Sequence[Any], *,
                            timeout: Optional[float] = None) -> BatchList:
    """Stability margins of many SISO loops (`stability_margins`, member
    by member).

    Parameters
    ----------
    systems : sequence of LinearDelaySystem, DelaySystem or LTI, or Ensemble
        The loop transfer functions, linear; one timebase.
    timeout : float or None, optional
        Time budget of the whole call in seconds (default None: no limit,
        as `stability_margins`).  Past it, the members not computed are
        None and a RuntimeWarning names them.

    Returns
    -------
    BatchList
        Per member the tuple ``(gm, pm, sm, wpc, wgc, wms)`` of
        ``wavecontrol.stability_margins(member)`` (the python-control
        choice: gain margin closest to 1, phase margin smallest in
        modulus, minimum of ``|1 + L|``), or None when not computed.  A
        list of tuples rather than an (N, 6) array, so that a member not
        computed is None, not a NaN row that could be read as a margin;
        ``np.array(result, dtype=float)`` gives the array when complete.

    Raises
    ------
    TypeError, ValueError
        As `batch_allmargin`.

    Notes
    -----
    The crossovers come from the vectorised search of `batch_allmargin`
    (same members fall back, to `stability_margins`), the stability
    margin from the candidates `stability_margins` refines (the grid's
    local minima of ``|1 + L|`` where the phase is resolved, its smallest
    point, the minima next to the listed -180 deg crossovers, omega = 0),
    refined for all members at once by the golden sections
    `stability_margins` uses.  The minimum agrees with
    `stability_margins` to rounding (its frequency `wms` is itself known
    only to the flatness of the minimum, about 1e-8 relative).  Only the python-
    control choice is returned (no `returnall`).
    """
    return _batch_margins(systems, "batch_stability_margins", timeout,
                          "stability")
