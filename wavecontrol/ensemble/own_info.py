"""Step figures and the automatic horizon of an ensemble on the members'
own steps.

A member's single `step_info` (and `step_response` without a time vector)
runs its step with a `HorizonMonitor`: the dense output of every step is
recorded (`DenseRecord`), and on the automatic horizon a `Settling` ends
the run once the response has settled (or grows, keeps oscillating, or
has spent the budget of steps).  Here every member gets that monitor and
its own end (the single run's cap, or the given final time), and the
own-steps run (`own_steps.OwnSteps`, which takes each member's single-run
steps) feeds each member's monitor its accepted steps' values at the five
nodes, ending a member where its monitor says.  The horizon, the grid and
the figures are then made from each member's record by the single run's
functions (`horizon_grid`, `horizon_notes`, `traces_info`).

Scope beyond `own_steps.eligible`: one input (a single run stacks several
inputs' traces into one run, which no own step follows), outputs that do
not read the delay lines (the recorded outputs are the states' pieces),
and on the automatic horizon members that are not stiff over their own
horizon (checked after the run).  The budget is the single run's steps;
its seconds are not counted (a member's run time is not its own here).
"""

from __future__ import annotations

import numpy as np

from ..sim.horizon import (HorizonMonitor, DenseRecord, REL_BAND, Run,
                           horizon_delays, horizon_grid, horizon_notes,
                           run_settling, zero_delay_gain)
from .own_steps import run_own, stiff

__all__: list[str] = []

#: the single run's tolerances of the automatic horizon (`auto_runs`)
_RTOL, _ATOL = 1e-6, 1e-9


def info_reason(systems, mats) -> str:
    """'' when the eligible members' step records can be made on their
    own steps, else why not (a phrase)."""
    s0 = systems[0]
    if s0.ninputs != 1:
        return "the members have several inputs (their single runs stack " \
            "the inputs' traces)"
    ny, nu = s0.noutputs, s0.ninputs
    if any(np.any(D[:ny, nu:] != 0) for _, _, _, D in mats):
        return "the members' outputs read the delay lines"
    return ""


class _Watch:
    """`OwnSteps.on_step` of all members: each member's `HorizonMonitor`
    fed with its accepted steps; the message of a monitor that ends its
    member's run is kept as the run's."""

    def __init__(self, monitors, nstates):
        self.monitors, self.n = monitors, nstates
        self.stops: dict[int, str] = {}

    def __call__(self, a, b):
        n, monitors, stops = self.n, self.monitors, self.stops

        def on_step(rows, ta, t_new, V):
            stop = []
            for k, r in enumerate(rows.tolist()):
                msg = monitors[a + r](float(ta[k]), float(t_new[k]),
                                      lambda tp, v=V[k]: (v[:n], v[n:]))
                if msg is not None:
                    stop.append(r)
                    stops[a + r] = msg
            return np.array(stop, dtype=np.int64)
        return on_step


def own_horizon(ens, final, num, func, rel=REL_BAND, tol=None):
    """Every member's step on its automatic horizon (`final` None) or to
    the final time `final`, on its own steps, on a grid of `num` points
    (None: as the single run chooses): per member (its `Horizon` (grid,
    outputs, states), its run, its warnings and notes), or None when a
    member is stiff over its own horizon.  `tol`: the options ``rtol``,
    ``atol`` (None: the single run's defaults)."""
    given = tol or {}
    tol = {k: given[k] if given.get(k) is not None else v
           for k, v in (("rtol", _RTOL), ("atol", _ATOL))}
    systems, mats = ens._systems, ens._data
    N = len(systems)
    runs, monitors, ends = [], [], np.empty(N)
    for i, s in enumerate(systems):
        G0, root0 = zero_delay_gain(s)
        r = Run(dict(), G0[:, 0].copy(), ramp=root0)
        tmax, _, dead = horizon_delays(np.asarray(s.delays, dtype=float))
        st = None if final is not None else run_settling(
            r, tmax, dead, tol["rtol"], tol["atol"], rel)
        ends[i] = final if final is not None else 1e9 * max(1.0, tmax)
        runs.append((r, st))
        monitors.append(HorizonMonitor(DenseRecord(s.nstates, s.noutputs),
                                       st, max_seconds=np.inf))
    T = np.array([0.0, ends.max()])
    x0, xh = ens._own_states(T, 0.0, None)
    watch = _Watch(monitors, systems[0].nstates)
    _, _, success, messages = run_own(systems, mats, np.ones(1), x0, xh, T,
                                      tol, t_end=ends, watch=watch)
    out = []
    for i, ((r, st), mon) in enumerate(zip(runs, monitors)):
        rec = mon.record
        r.record, r.success = rec, bool(success[i])
        r.message = watch.stops.get(i, messages[i]) if r.success else \
            messages[i]
        r.reason = mon.reason
        if st is not None:
            r.detail, r.kinds = st.detail, list(st.kinds)
            r.still = st.never_moved()
        if not len(rec):
            # nothing recorded (a failure in the first step): t = 0 only
            rec.add(0.0, 1e-300, np.zeros((rec.nx, 5)),
                    np.full((rec.ny, 5), np.nan))
        H = horizon_grid(systems[i], [r], final, num, tol)
        said, notes = horizon_notes(systems[i], [r], float(H.t[-1]),
                                    final is not None, func)
        if H.note:
            notes.append(H.note)
        out.append((H, r, said, notes))
    if final is None and np.any(stiff(mats, np.array(
            [H.t[-1] for H, _, _, _ in out]))):
        return None
    return out


def say(said, func):
    """The members' warnings (lists of (text, category)), one per
    category: how many members, which, and the first one's text
    (attributed to the caller of the `Ensemble` method: the method,
    `_horizons`'s caller and `_horizons` are between)."""
    import warnings
    by: dict = {}
    for i, items in enumerate(said):
        for text, category in items:
            by.setdefault(category, []).append((i, text))
    for category, hits in by.items():
        who = [i for i, _ in hits]
        few = ", ".join(map(str, who[:10])) + (", ..." if len(who) > 10
                                                else "")
        warnings.warn(f"Ensemble.{func}: {len(who)} members ({few}): "
                      f"member {who[0]}: {hits[0][1]}", category,
                      stacklevel=5)
