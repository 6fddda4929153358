"""`ensemble`: many variants of one delayed diagram run as one vectorised
core (see `wavecontrol.ensemble.stacked` for how the members are stacked)."""

from __future__ import annotations

import warnings
from typing import Any, Callable

import numpy as np
import control as ct

from ..core.arrays import positive_int, real_array
from ..core.progress import progress_bar
from ..sim.horizon import zero_delay_gain
from ..sim.problem import (ALIASES, _process_history, _process_timepts,
                           resolve_aliases)
from ..sim.responses import step_response as _step_response
from ..sim.simulate import simulate as _simulate
from ..sim.horizon import REL_BAND
from ..sim.responses import _timepts
from ..sim.step_info import DCGains, _info_options, traces_info
from ..sim.step_info import step_info as _step_info
from .members import (as_delay_system, build_members, check_points,
                      check_structure, choose_kind, normalise_systems)
from ..sweep_run import _Call, _run_dask, _run_local
from .own_info import info_reason, own_horizon, say
from .own_steps import _constant, eligible, run_own
from .results import EnsembleResponseList, info_table
from .stacked import stack

__all__ = ["Ensemble", "ensemble"]

#: members per stacked run by default: each run lands on the union of its
#: members' breakpoints, so a run of N members makes about 5 N steps at
#: least (5 levels of kinks each); 40 balances that against the per-step
#: overhead (benchmarks/bench_ensemble.py)
AUTO_CHUNK = 40


def ensemble(systems: Any, points: Any = None, *, linear: bool | None = None,
             vectorised: bool = False, chunk: int | None = None
             ) -> "Ensemble":
    """Many variants of one delayed block diagram, run as one core.

    Parameters
    ----------
    systems : list of systems, or callable
        The members (`DelaySystem`, `LinearDelaySystem`, python-control
        systems), or a builder ``build(**point)`` returning one.
    points : list of dict or dict, optional
        With a builder: the points, a list of dicts or a dict of axes
        (their grid, as `sweep` takes it).  With a list of systems: one
        dict per member (its parameters, kept for the tables) or None.
    linear : bool, optional
        None (default): members whose cores are all `control.StateSpace`
        are stacked as one sparse block-diagonal linear core, others are
        evaluated as they are.  True: every member's core is linearised at
        the origin and stacked (refused if a core is not affine: checked
        at random points); for diagrams of linear blocks written as
        `control.nlsys`.  False: never the sparse path.
    vectorised : bool, optional
        Declares that the members are one `control.nlsys` model (the same
        update and output functions, differing in numeric ``params``)
        whose functions broadcast: called with states of shape
        (nstates, N), inputs of shape (ninputs, N) and each parameter an
        array of N values, they return (nstates, N) and (noutputs, N).
        Checked against per-member calls at random points (refused if they
        differ).  Default False: a loop over the members per evaluation.
    chunk : int, optional
        Members per stacked run on the shared step (default 40, see
        Notes); the own steps run all members at once.

    Returns
    -------
    Ensemble

    Raises
    ------
    TypeError, ValueError
        For members that are not systems, members that differ from member
        0 in their inputs, outputs (by number and name) or time base (the
        message names the first one and what differs), bad points, and
        declarations that do not hold.

    Notes
    -----
    Error control: linear retarded members with constant inputs and
    histories each run on their own steps (`wavecontrol.ensemble.
    own_steps`: their own step lengths, error control and breakpoints,
    all advanced by one vectorised iteration; `Ensemble.simulate`'s
    ``steps``).  Otherwise the members of one stacked run share one step,
    whose error norm is the maximum over all their states and channels,
    so no member is integrated less accurately than in its own run.  The
    run
    lands on the union of the members' own breakpoint schedules (each
    member's derivative jumps at t0 + sums of its own delays, to level 5,
    as its own run); the sums of delays of different members are not
    kinks and are not landed on.  Landing costs a step per breakpoint, so
    the members are run in chunks of `chunk` (measured in
    benchmarks/bench_ensemble.py; a chunk of all members lands on 5 N
    times).  The networks' kink sub-steps are not used: they split the
    first two levels only and need cores without inputs.  External
    inputs are shared by all members (one input signal); per-member
    inputs are not supported.
    """
    pts: list[dict] | None
    if callable(systems) and not isinstance(systems, ct.InputOutputSystem):
        if points is None:
            raise TypeError("ensemble: a builder needs points: "
                            "ensemble(build, [dict(...), ...]) or a dict of "
                            "axes")
        members, pts = build_members(systems, points)
    else:
        members = normalise_systems(systems)
        pts = check_points(points, len(members))
    return Ensemble(members, pts, linear=linear, vectorised=vectorised,
                    chunk=chunk)


class Ensemble:
    """Variants of one delayed diagram, run as one vectorised core.

    Made by `ensemble`.  Attributes: `members` (the systems, as given or
    built), `points` (their parameters, or None), `kind` (how the cores
    are evaluated: 'linear', 'vectorised' or 'loop'), `chunk`.
    """

    def __init__(self, members: Any, points: list[dict] | None = None, *,
                 linear: bool | None = None, vectorised: bool = False,
                 chunk: int | None = None) -> None:
        self.members = tuple(members)
        self.points = points
        self._systems = [as_delay_system(m, i)
                         for i, m in enumerate(self.members)]
        check_structure(self._systems)
        self.kind, self._data = choose_kind(self._systems, linear,
                                            vectorised)
        self.chunk = AUTO_CHUNK if chunk is None else positive_int(
            chunk, "chunk")
        self._stacks: dict[Any, Any] = {}

    def __len__(self) -> int:
        return len(self.members)

    def __repr__(self) -> str:
        s0 = self._systems[0]
        return (f"<Ensemble: {len(self)} members of '{s0.name}' "
                f"({s0.ninputs} inputs, {s0.noutputs} outputs), {self.kind} "
                f"cores, chunks of {self.chunk}>")

    # -- stacking ------------------------------------------------------------
    def _chunks(self):
        n = len(self)
        return [(a, min(a + self.chunk, n)) for a in range(0, n, self.chunk)]

    def stacked(self, start: int = 0, stop: int | None = None):
        """The members start..stop-1 as one `DelaySystem` (cached): inputs
        the members' shared inputs, outputs each member's in turn (then
        the channels)."""
        stop = len(self) if stop is None else stop
        key = (start, stop)
        if key not in self._stacks:
            sl = slice(start, stop)
            data = self._data
            if self.kind == "linear":
                data = data[sl]
            elif self.kind == "vectorised":
                from .stacked import Broadcast
                data = Broadcast(self._systems[sl])
            self._stacks[key] = stack(
                self._systems[sl], self.kind,
                mats=data if self.kind == "linear" else None,
                broadcast=data if self.kind == "vectorised" else None,
                name=f"ensemble[{start}:{stop}]")
        return self._stacks[key]

    def _per_member(self, value, what, a, b):
        """A per-member state argument for members a..b-1 as one stacked
        vector: None, a scalar, one vector (every member) or a list of N
        per-member values."""
        if value is None or callable(value):
            if callable(value):
                raise TypeError(f"{what}: a callable is not supported for "
                                "an ensemble; give a constant, one vector "
                                "or a list with one per member")
            return None
        systems = self._systems[a:b]
        if isinstance(value, (list, tuple)) and len(value) == len(self) and \
                len(self) > 1:
            # (first: a list mixing vectors and scalars has no ndim)
            parts = [_member_state(v, f"{what}[{a + k}]", s.nstates)
                     for k, (v, s) in enumerate(zip(value[a:b], systems))]
            return np.concatenate(parts) if parts else np.empty(0)
        v = real_array(value, what)
        if v.ndim == 0:
            return np.full(sum(s.nstates for s in systems), float(v))
        v = v.reshape(-1)
        if any(s.nstates != v.size for s in systems):
            raise ValueError(f"{what} has {v.size} values; give a scalar, "
                             "one value per state of each member (all "
                             "members must then have that many), or a "
                             f"list of {len(self)} per-member values")
        return np.tile(v, b - a)

    def _split(self, r, a, b, traces=False):
        """The stacked response r of members a..b-1 as their own."""
        lay = self.stacked(a, b)[1]
        out: list = []
        made: dict = {}
        y, x, u = np.asarray(r.outputs), np.asarray(r.states), \
            np.asarray(r.inputs)
        if not traces:
            # (one trace: spelled out for an empty array, no states)
            y, x, u = (a.reshape(a.shape[0], -1 if a.size else 1, r.t.size)
                       for a in (y, x, u))
        for i in range(b - a):
            yi, xi = y[lay.outputs(i)], x[lay.states(i)]
            if not traces:
                yi, xi, ui = yi[:, 0], xi[:, 0], u[:, 0]
            else:
                ui = u
            out.append(self._member_response(
                a + i, r.t, yi, xi, ui, f"{r.title} (member {a + i})",
                r.trace_labels if traces else None, r.success, r.message,
                made))
        return out

    def _member_response(self, i, t, y, x, u, title, trace_labels, success,
                         message, made=None):
        """Member i's TimeResponseData (traces when `trace_labels`: step
        traces, one per input).  `made`: a dict of responses already made
        in this call, by the shapes of their data: a member with data of
        the same shapes gets a copy of that one with its own data, labels
        and messages (what the constructor would make, without its
        checks)."""
        s = self._systems[i]
        traces = trace_labels is not None
        key = (traces, s.issiso(), np.shape(t), np.shape(y), np.shape(x),
               np.shape(u))
        done = None if made is None else made.get(key)
        if done is not None and len(s.state_labels) == done.nstates:
            r = object.__new__(type(done))
            r.__dict__.update(done.__dict__)
            r.t = np.atleast_1d(t)
            r.y, r.u = np.array(y), np.array(u)
            r.x = None if x is None else np.array(x)
            r.y, r.u = r.y.reshape(done.y.shape), r.u.reshape(done.u.shape)
            r.state_labels = list(s.state_labels)
            for name in ("output_labels", "input_labels", "trace_labels",
                         "trace_types"):
                v = getattr(done, name)
                setattr(r, name, None if v is None else list(v))
            r.sysname, r.title = s.name, title
            r.success, r.message = success, message
            return r
        r = ct.TimeResponseData(
            t, y, x, u, issiso=s.issiso(), output_labels=s.output_labels,
            state_labels=s.state_labels, input_labels=s.input_labels,
            sysname=s.name, title=title, trace_labels=trace_labels,
            trace_types=["step"] * len(trace_labels) if traces else None,
            multi_trace=traces, plot_inputs=not traces and s.ninputs > 0,
            success=success, message=message)
        if made is not None:
            made[key] = r
        return r

    # -- own steps -----------------------------------------------------------
    def _own_reason(self, T, inputs, options) -> str:
        """'' when every member can run on its own steps, else why not."""
        return eligible(self._systems, self._data if self.kind == "linear"
                        else None, inputs, float(T[-1] - T[0]), options)

    def _own_states(self, T, initial_state, history):
        """(x0, xh) of every member, (N, nstates), as `simulate` takes
        them (the history held at the initial state by default)."""
        n, N = self._systems[0].nstates, len(self)
        _, xh, x0 = _process_history(
            self._per_member(history, "history", 0, N),
            self._per_member(initial_state, "initial_state", 0, N),
            float(T[0]), n * N)
        return x0.reshape(N, n), xh.reshape(N, n)

    def _simulate_own(self, T, inputs, initial_state, history, options):
        """simulate on the members' own steps (`own_steps`)."""
        s0 = self._systems[0]
        x0, xh = self._own_states(T, initial_state, history)
        X, Y, success, messages = run_own(self._systems, self._data,
                                          inputs, x0, xh, T, options)
        u = np.repeat(_constant(inputs, s0.ninputs)[:, None], T.size, 1)
        out: list = []
        made: dict = {}
        for i in range(len(self)):
            ok = bool(success[i])
            k = T.size if ok else _reached(X[i], Y[i])
            out.append(self._member_response(
                i, T[:k], Y[i, :, :k], X[i, :, :k], u[:, :k],
                f"Delayed response of {self._systems[i].name} (member {i})",
                None, ok, messages[i], made))
        return _stepped(EnsembleResponseList(out, self.points), "own", "")

    def _step_own(self, T, x0, options):
        """step_response on the members' own steps: one run per input."""
        s0 = self._systems[0]
        nu = s0.ninputs
        hist = options.pop("history", None)
        x0s, xh = self._own_states(T, x0, hist)
        # per input: (X, Y, success, messages) of all members
        runs = []
        for j in range(nu):
            e = np.zeros(nu)
            e[j] = 1.0
            runs.append(run_own(self._systems, self._data, e, x0s, xh, T,
                                options))
        # (members, states or outputs, inputs, times)
        X, Y = (np.stack([r[i] for r in runs], axis=2) if nu > 1 else
                runs[0][i][:, :, None] for i in (0, 1))
        success = np.all([r[2] for r in runs], axis=0)
        uout = np.zeros((nu, nu, T.size))
        for j in range(nu):
            uout[j, j] = 1.0
        labels = [f"From {lab}" for lab in s0.input_labels]
        out: list = []
        made: dict = {}
        for i in range(len(self)):
            out.append(self._member_response(
                i, T, Y[i], X[i], uout,
                f"Step response for {self._systems[i].name} (member {i})",
                labels, bool(success[i]), "; ".join(r[3][i] for r in runs),
                made))
        stopped = int(np.sum(~success))
        if stopped:
            warnings.warn(f"Ensemble.step_response: {stopped} members' "
                          "integrations stopped early (their `message`s say "
                          "why); the rest of their responses is NaN",
                          RuntimeWarning, stacklevel=3)
        return _stepped(EnsembleResponseList(out, self.points), "own", "")

    # -- time responses ------------------------------------------------------
    def simulate(self, timepts: Any = None, inputs: Any = 0,
                 initial_state: Any = None, history: Any = None, *,
                 steps: str = "auto", **kwargs: Any) -> EnsembleResponseList:
        """Every member's `simulate` response: each member on its own steps
        where it can be, else one stacked run per chunk on a shared step.

        Parameters
        ----------
        timepts : array_like
            The times of the responses (shared).
        inputs : scalar, array_like or callable, optional
            The external inputs, as `simulate` takes them for one member:
            every member gets the same.
        initial_state, history : scalar, array_like or list, optional
            A constant, one vector (members of equal size) or a list with
            one value or vector per member.  Callables are refused.
        steps : {'auto', 'own', 'shared'}, optional
            'auto' (default): each member on its own steps
            (`wavecontrol.ensemble.own_steps`) when all members allow it
            (linear retarded cores of equal sizes, constant delays and
            inputs, a constant history, only the options ``rtol``,
            ``atol``, ``max_step``, ``max_steps``, ``max_abs``,
            ``max_breakpoints``), else the shared step.  'own': the own
            steps or an error saying why not.  'shared': one step shared
            by the members of each chunk.
        **kwargs
            Other options of `simulate` (``rtol``, ``atol``, ``max_step``,
            ``method``, ...), applied to every member or chunk.

        Returns
        -------
        EnsembleResponseList
            One `TimeResponseData` per member, on `timepts` (a member whose
            own-steps run stopped early: up to where it stopped, as its
            `simulate`).  ``stepping`` says which path ran ('own' or
            'shared'), ``stepping_note`` why 'auto' took the shared one.

        Notes
        -----
        The figures agree with each member's own `simulate` run to the
        integration tolerance: on its own steps a member is integrated as
        its single run would be (within its smallest delay), and a shared
        step is never longer than a member's own needs.  ``params`` is
        refused (each member keeps its own).
        """
        self._refuse_params(kwargs, "simulate")
        timepts, inputs, initial_state = _simulate_aliases(
            timepts, inputs, initial_state, kwargs)
        for bad in ("squeeze", "transpose", "return_x"):
            if bad in kwargs:
                raise TypeError(f"Ensemble.simulate: {bad} is not supported "
                                "(each member's response has python-control's "
                                "default shapes)")
        note = ""
        if _check_steps(steps, "simulate") != "shared":
            T = _process_timepts(timepts, self._systems[0])
            note = self._own_reason(T, inputs, kwargs)
            if not note:
                return self._simulate_own(T, inputs, initial_state, history,
                                          kwargs)
            _refuse_own(steps, note, "simulate")
        return self._shared(lambda sys, a, b: _simulate(
            sys, timepts, inputs, self._per_member(
                initial_state, "initial_state", a, b), self._per_member(
                history, "history", a, b), squeeze=False, **kwargs), note)

    def step_response(self, timepts: Any = None, *, steps: str = "auto",
                      **kwargs: Any) -> EnsembleResponseList:
        """Every member's step response (`wavecontrol.step_response`'s
        conventions and options): each member on its own steps where it
        can be (`steps` as in `simulate`; with an array of `timepts`,
        options ``initial_state``, ``history``, ``rtol``, ``atol``), else
        one stacked run per chunk and input on a shared step.

        Notes
        -----
        Without `timepts` (the automatic horizon) or with a final time,
        members on their own steps (single-input, outputs not read from
        the delay lines, zero initial state, only the options
        ``timepts_num``, ``rtol``, ``atol``) each run to their own horizon and get their own
        grid, as their single `wavecontrol.step_response` calls
        (`wavecontrol.ensemble.own_info`; the grid's times agree to the
        steps' rounding drift, 1e-6 relative at most).  On the shared
        step each chunk runs until all its members have settled, and the
        members of a chunk share that horizon (and grid), which may be
        longer than their own.  ``input_indices``, ``output_indices`` and
        ``params`` are not supported (refused).  The result's
        ``stepping`` says which path ran, ``stepping_note`` why 'auto'
        took the shared step.
        """
        self._refuse_params(kwargs, "step_response")
        for bad in ("input_indices", "output_indices", "input", "output"):
            if bad in kwargs:
                raise TypeError(f"Ensemble.step_response: {bad} is not "
                                "supported; select the traces of the "
                                "members' responses instead")
        if "initial_state" in kwargs and "X0" in kwargs:
            raise TypeError("Ensemble.step_response: give initial_state or "
                            "X0 (python-control's alias), not both")
        x0 = kwargs.pop("initial_state", kwargs.pop("X0", 0.0))
        timepts = _aliases(timepts, kwargs, "step_response")
        note = ""
        if _check_steps(steps, "step_response") != "shared":
            if timepts is None or np.ndim(timepts) == 0:
                R, note = self._step_horizon(timepts, x0, kwargs)
                if R is not None:
                    return R
            else:
                T, opts, note = self._step_own_reason(timepts, kwargs)
                if not note:
                    return self._step_own(T, x0, opts)
            _refuse_own(steps, note, "step_response")
        return self._shared(lambda sys, a, b: _step_response(
            sys, timepts, initial_state=self._per_member(
                x0, "initial_state", a, b), squeeze=False, **kwargs), note,
            traces=True)

    def _shared(self, run, note, traces=False):
        """The members' responses from `run(stacked system, a, b)` of each
        chunk a..b-1 on its shared step (`note`: why not their own)."""
        out = []
        for a, b in self._chunks():
            out.extend(self._split(run(self.stacked(a, b)[0], a, b), a, b,
                                   traces=traces))
        return _stepped(EnsembleResponseList(out, self.points), "shared",
                        note)

    def _horizon_reason(self, options, x0=0.0):
        """'' when the members' steps on their own horizons (or a final
        time) can run on their own steps, else why not."""
        if self.kind != "linear":
            return "the members' cores are not linear"
        extra = sorted(set(options) - {"timepts_num", "rtol", "atol"})
        if extra:
            return f"the options {extra} are those of the shared step"
        if x0 is not None and np.any(np.asarray(x0, dtype=object) != 0):
            return "an initial state is given"
        u = np.zeros(self._systems[0].ninputs)
        return eligible(self._systems, self._data, u, 0.0, {}) or \
            info_reason(self._systems, self._data)

    def _horizons(self, timepts, options, func, rel=REL_BAND):
        """(the members' `own_horizon` or None, why not) for the
        automatic horizon (`timepts` None) or a final time."""
        spec = _timepts(self._systems[0], timepts, options.get(
            "timepts_num"), func, self._systems[0].ninputs)
        out = own_horizon(self, spec.final, spec.num, func, rel, tol={
            k: options[k] for k in ("rtol", "atol") if k in options})
        if out is None:
            return None, "members are stiff over their own horizons"
        say([h[2] for h in out], func)
        return (spec, out), ""

    def _step_horizon(self, timepts, x0, kwargs):
        """(step_response on the members' own horizons and steps, '')
        or (None, why not)."""
        note = self._horizon_reason(kwargs, x0)
        if note:
            return None, note
        got, note = self._horizons(timepts, kwargs, "step_response")
        if got is None:
            return None, note
        s0 = self._systems[0]
        labels = [f"From {lab}" for lab in s0.input_labels]
        out: list = []
        made: dict = {}
        for i, (H, r, _, notes) in enumerate(got[1]):
            N = H.t.size
            out.append(self._member_response(
                i, H.t, H.Y[0][:, None, :], H.X[0][:, None, :],
                np.ones((1, 1, N)),
                f"Step response for {self._systems[i].name} (member {i})",
                labels, r.success, "; ".join(notes) or None, made))
        return _stepped(EnsembleResponseList(out, self.points), "own",
                        ""), ""

    def _step_own_reason(self, timepts, kwargs):
        """(T, the own steps' options, '') for a step response on own
        steps, else (None, None, why not)."""
        if timepts is None or np.ndim(timepts) == 0:
            return None, None, "no array of timepts was given (the " \
                "automatic horizon runs on the shared step)"
        extra = sorted(set(kwargs) - {"rtol", "atol", "history"})
        if extra:
            return None, None, f"the options {extra} are those of the " \
                "shared step"
        T = _process_timepts(timepts, self._systems[0])
        opts = {k: v for k, v in kwargs.items() if v is not None}
        u = np.zeros(self._systems[0].ninputs)
        why = self._own_reason(T, u, {k: v for k, v in opts.items()
                                      if k != "history"})
        return T, opts, why

    def step_info(self, timepts: Any = None, *, table: bool = False,
                  steps: str = "auto", **kwargs: Any) -> Any:
        """Every member's `wavecontrol.step_info` figures.

        Parameters
        ----------
        timepts : array_like or float, optional
            As `wavecontrol.step_info` (default: the automatic horizon of
            each member on its own steps, of each chunk on the shared
            step).
        table : bool, optional
            Return a pandas DataFrame (one row per member, or per member,
            output and input for MIMO members; columns 'member', the
            points' parameters, the figures) instead of a list.
        steps : {'auto', 'own', 'shared'}, optional
            'auto' (default): each member on its own steps where all
            members allow it (as `step_response`), else the shared step;
            'own': the own steps or an error saying why not; 'shared':
            one step shared by the members of each chunk.
        **kwargs
            ``SettlingTimeThreshold``, ``RiseTimeLimits``, ``timepts_num``.

        Returns
        -------
        list or pandas.DataFrame
            Per member, what `wavecontrol.step_info` returns for it.  The
            list's ``stepping`` (a table: its ``attrs['stepping']``) says
            which path ran, ``stepping_note`` why 'auto' took the shared
            step.

        Notes
        -----
        On the own steps each member's figures are those of its single
        `wavecontrol.step_info` call: its own horizon (or the final time)
        and its own steps' dense output (`wavecontrol.ensemble.own_info`),
        or its samples of a time vector; they agree to about 1e-12
        (measured), figures at the end of a growing response to the
        steps' rounding drift.  On the shared step the final values are
        each member's DC gain (delays set to zero) for linear members,
        else the settled response, and the figures are those of the
        chunk's shared steps and horizon (within the integration
        tolerance of the single calls).
        """
        if not isinstance(table, (bool, np.bool_)):
            raise TypeError(f"table must be True or False; got {table!r}")
        self._refuse_params(kwargs, "step_info")
        if "final_output" in kwargs or "yfinal" in kwargs:
            raise TypeError("Ensemble.step_info: final_output is not "
                            "supported (each member has its own)")
        timepts = _aliases(timepts, kwargs, "step_info")
        note = ""
        if _check_steps(steps, "step_info") != "shared":
            infos, note = self._info_own(timepts, kwargs)
            if infos is not None:
                return self._infos(infos, table, "own", "")
            _refuse_own(steps, note, "step_info")
        infos = []
        for a, b in self._chunks():
            sys, _ = self.stacked(a, b)
            yf: DCGains | None = None
            if self.kind == "linear":
                G = np.vstack([zero_delay_gain(s)[0]
                               for s in self._systems[a:b]])
                # (zeros as step_info takes them from its own gains)
                yf = DCGains(G) if np.all(np.isfinite(G)) else None
            S = _step_info(sys, timepts, final_output=yf, **kwargs)
            S = [[S]] if isinstance(S, dict) else S
            ny = self._systems[0].noutputs
            for i in range(b - a):
                rows = S[i * ny:(i + 1) * ny]
                infos.append(rows[0][0] if self._systems[a + i].issiso()
                             else rows)
        return self._infos(infos, table, "shared", note)

    def _infos(self, infos, table, path, note):
        """The figures as a list or a table, with the path that ran
        (a table: in its ``attrs``)."""
        if not table:
            return _stepped(_InfoList(infos), path, note)
        df = info_table(infos, self.points)
        df.attrs.update(stepping=path, stepping_note=note)
        return df

    def _info_own(self, timepts, kwargs):
        """(every member's step_info on its own steps, '') or (None, why
        not): on a time vector its samples, else the records of its
        automatic horizon or of the final time."""
        extra = sorted(set(kwargs) - {"SettlingTimeThreshold",
                                      "RiseTimeLimits", "timepts_num"})
        if extra:
            return None, f"the options {extra} are those of the shared step"
        thr, limits = _info_options(kwargs.get("SettlingTimeThreshold",
                                               0.02),
                                    kwargs.get("RiseTimeLimits", (0.1, 0.9)))
        systems = self._systems
        if timepts is not None and np.ndim(timepts) > 0:
            if self.kind != "linear":
                return None, "the members' cores are not linear"
            T, opts, note = self._step_own_reason(timepts, {})
            if note:
                return None, note
            R = self._step_own(T, 0.0, opts)
            S = [traces_info(s, np.asarray(r.y).reshape(
                s.noutputs, s.ninputs, -1), None, None, None, thr, limits,
                r.t) for s, r in zip(systems, R)]
        else:
            note = self._horizon_reason({k: v for k, v in kwargs.items()
                                         if k == "timepts_num"})
            if note:
                return None, note
            got, note = self._horizons(timepts, kwargs, "step_info",
                                       rel=min(REL_BAND, thr / 10))
            if got is None:
                return None, note
            spec, out = got
            S = [traces_info(s, H.Y[0][:, None, :], [r], spec, None, thr,
                             limits, H.t) for s, (H, r, _, _) in
                 zip(systems, out)]
        return [rows[0][0] if s.issiso() else rows
                for s, rows in zip(systems, S)], ""

    @staticmethod
    def _refuse_params(kwargs, func):
        if "params" in kwargs:
            raise TypeError(f"Ensemble.{func}: params is not supported (each "
                            "member keeps its own parameters; build the "
                            "members with them)")

    # -- frequency domain ----------------------------------------------------
    def __batch_members__(self) -> list:
        """The members, for the `batch_*` functions given the ensemble."""
        return list(self.members)

    def frequency_response(self, omega: Any = None) -> Any:
        """The members' frequency responses, vectorised over members
        (`wavecontrol.linear.batch.batch_frequency_response`)."""
        from ..linear import batch
        return batch.batch_frequency_response(list(self.members), omega)

    def allmargin(self) -> Any:
        """The members' margins, vectorised over members
        (`wavecontrol.linear.batch.batch_allmargin`)."""
        from ..linear import batch
        return batch.batch_allmargin(list(self.members))

    def stability_margins(self) -> Any:
        """The members' stability margins, vectorised over members
        (`wavecontrol.linear.batch.batch_stability_margins`)."""
        from ..linear import batch
        return batch.batch_stability_margins(list(self.members))

    def characteristic_roots(self, *, backend: str | None = None,
                             **kwargs: Any) -> list:
        """`wavecontrol.characteristic_roots` of each member (keyword
        arguments passed on), in a loop (default) or on one of `sweep`'s
        backends ('serial', 'local' processes, 'dask'); a member that fails
        raises (loop) or gives its error message in place of its result
        (backends)."""
        from ..linear import characteristic_roots
        return self._per_member_analysis(characteristic_roots, backend,
                                         kwargs)

    def delay_margin(self, *, backend: str | None = None,
                     **kwargs: Any) -> list:
        """`wavecontrol.delay_margin` of each member, as
        `characteristic_roots`."""
        from ..linear import delay_margin
        return self._per_member_analysis(delay_margin, backend, kwargs)

    def _per_member_analysis(self, fn: Callable, backend, kwargs) -> list:
        unknown = sorted(set(kwargs) - set(keyword_names(fn)))
        if unknown:
            # (on a backend it would be every member's error message)
            raise TypeError(f"Ensemble.{fn.__name__}: unknown keyword "
                            f"argument(s) {unknown}; it takes "
                            f"{keyword_names(fn)}")
        if backend is None:
            return [fn(m, **kwargs) for m in self.members]
        if backend not in ("local", "serial", "dask"):
            raise ValueError(f"backend must be None (a loop), 'serial', "
                             f"'local' or 'dask'; got {backend!r}")
        call = _Call(_MemberCall(fn, self.members, kwargs))
        points = [dict(member=i) for i in range(len(self))]
        bar = progress_bar(0, enabled=False, desc="members", unit="member")
        if backend == "serial":
            results = [call(p) for p in points]
        elif backend == "local":
            results, _ = _run_local(call, points, None, bar, None)
        else:
            results, _ = _run_dask(call, points, None, None, bar, None)
        return [res for _, res in results]


def _member_state(value, what, n):
    """One member's state argument (a scalar or n values) as n values."""
    v = real_array(value, what)
    if v.size not in (1, n) or v.ndim > 1:
        raise ValueError(f"{what} has shape {v.shape}; give a scalar or "
                         f"one value per state of that member ({n})")
    return np.broadcast_to(v.reshape(-1), (n,))


def keyword_names(fn: Callable) -> list[str]:
    """The names fn takes as keywords after its first (the system)."""
    import inspect
    params = list(inspect.signature(fn).parameters.values())[1:]
    return [p.name for p in params
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]


class _InfoList(list):
    """The members' step_info figures (a list), with the path that ran
    (`stepping`, `stepping_note`)."""

    stepping: str
    stepping_note: str


def _refuse_own(steps, note, func):
    """steps='own' asked for, but `note` says why the own steps cannot
    run: the error."""
    if steps == "own":
        raise ValueError(f"Ensemble.{func}: steps='own', but {note}; give "
                         "steps='auto' or 'shared'")


def _aliases(timepts, kwargs, func):
    """timepts, with python-control's aliases ``T`` and ``T_num`` taken
    from kwargs (``T_num`` as ``timepts_num``)."""
    for alias, name in (("T", "timepts"), ("T_num", "timepts_num")):
        if alias in kwargs:
            if (timepts is not None) if name == "timepts" else \
                    name in kwargs:
                raise TypeError(f"Ensemble.{func}: give {name} or {alias}, "
                                "not both")
            value = kwargs.pop(alias)
            if name == "timepts":
                timepts = value
            else:
                kwargs[name] = value
    return timepts


def _simulate_aliases(timepts, inputs, initial_state, kwargs):
    """timepts, inputs, initial_state with python-control's aliases (T,
    U, X0, ...) taken from kwargs, so that the members get them as the
    ensemble's (an X0 per member, the own steps)."""
    named = dict(timepts=timepts, inputs=inputs, initial_state=initial_state)
    aliases = {a for n in named for a in sum(ALIASES[n], ())}
    mine = {k: kwargs.pop(k) for k in list(kwargs) if k in aliases}
    if not mine:
        return timepts, inputs, initial_state
    got = resolve_aliases("Ensemble.simulate", named, dict(
        timepts=None, inputs=0, initial_state=None), mine)
    return got["timepts"], got["inputs"], got["initial_state"]


def _check_steps(steps, func):
    if not isinstance(steps, str) or steps not in ("auto", "own", "shared"):
        raise ValueError(f"Ensemble.{func}: steps must be 'auto', 'own' or "
                         f"'shared'; got {steps!r}")
    return steps


def _stepped(R, path, note):
    """R with the path that ran (`stepping`) and why 'auto' took the
    shared one (`stepping_note`)."""
    R.stepping = path
    R.stepping_note = note
    return R


def _reached(X, Y):
    """The number of leading times where a member's run has values."""
    bad = ~(np.all(np.isfinite(X), axis=0) & np.all(np.isfinite(Y), axis=0))
    return int(np.argmax(bad)) if bad.any() else X.shape[-1]


class _MemberCall:
    """fn(members[member], **kwargs), picklable for the sweep backends."""

    def __init__(self, fn, members, kwargs):
        self.fn, self.members, self.kwargs = fn, members, kwargs

    def __call__(self, member):
        return self.fn(self.members[member], **self.kwargs)
