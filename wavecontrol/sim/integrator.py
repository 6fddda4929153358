"""The shared stepping loop for delay-differential(-algebraic) systems in LFT
form: x' = f(t, x, u, w), [y; z] = g(t, x, u, w), w_k(t) = z_k(t - tau_k).

A method (`method`: `dopri`'s Dormand-Prince 5(4), `radau`'s Radau IIA 5)
makes each step; the loop does the rest.  Delayed values are read at every
stage from the dense channel history (`ChannelHistory`, through
`delayed.StepReads`), so the step-size control sees their variation.
Steps may be longer than the smallest delay for retarded systems: the
values that fall inside the step then come from the step's own continuous
extension, iterated to convergence by the method, and a step whose
iteration does not converge is rejected and shortened.  Steps land on the
breakpoints propagated from the start (derivative jumps at t0 + sums of
delays) up to the order that matters, and on all of them for neutral
systems, whose jumps never smooth out; neutral systems, and blocks taking
kink sub-steps, keep steps within the smallest delay.

The loop is made of named parts, each a small object with its own tests:
a `stepper.LoopProblem` (what does not change), the `stepper.Stepper`
(t, x, the first stage, the method and its caches; ``step()``), the
`breakpoints.BreakpointSchedule` (static breakpoints, jumps pushed on the
way, landing), the `control.StepController` (the step length, its caps,
retries and growth) with `control.StiffnessSwitch` (``method='auto'``),
the `sampler.OutputSampler` (dense output at the requested times) and the
delay lines (`history.ChannelHistory` read through `delayed.StepReads`).
`integrate` sets them up and runs the loop.

The channel history over a step is the quartic through z at theta = 0, 1/4,
1/2, 3/4, 1, with the states at the interior nodes taken from the continuous
extension: its error is O(h^5) like that of the extension itself, so the
method keeps order 5 with delays in the loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.progress import progress_bar
from .breakpoints import BreakpointSchedule, propagate_breakpoints
from . import control as _control
from .control import (INSIDE_FROM, MANY_STEPS, StepController,
                      StiffnessSwitch, _rms, initial_step, warn_many_steps)
from .delayed import StepReads
from .dopri import DormandPrince54
from .history import ChannelHistory, first_mismatch
from .jumps import JumpFinder
from .jacobian import CoreJacobian
from .kinks import KinkSplitter, ReducedValues, check_blocks
from .method import METHOD_NAMES, StepProblem
from .radau import RadauIIA5
from .sampler import OutputSampler
from .stepper import KinkSteps, LoopProblem, Stepper

__all__ = ["DormandPrince54", "RadauIIA5", "IntegrationResult", "integrate",
           "propagate_breakpoints", "METHODS", "INSIDE_FROM", "MANY_STEPS"]

#: the methods by name (``method='auto'`` starts with dopri5 and goes on
#: with radau5 when the stiffness test fires)
METHODS = {"dopri5": DormandPrince54, "radau5": RadauIIA5}


@dataclass
class IntegrationResult:
    """Raw output of `integrate` (states and outputs on the requested
    times that were reached)."""
    time: np.ndarray
    states: np.ndarray          # (nstates, m)
    outputs: np.ndarray         # (noutputs, m)
    success: bool
    message: str
    nsteps: int
    nrejected: int
    nfev: int
    method: str = "dopri5"      # the method of the last step
    switched_at: float | None = None    # when 'auto' went on implicitly
    njev: int = 0               # Jacobian evaluations


_MAX = np.maximum.reduce


def _maxnorm(v):
    # (the ufunc's reduce itself: ndarray.max's wrapper costs as much on
    # a few values; over a flat array, not axis=None, which costs as much
    # again: the maximum of the same values)
    if not v.size:
        return 0.0
    a = np.abs(v)
    return float(_MAX(a if a.ndim == 1 else a.ravel()))


def integrate(rhs_out, out, nx, ny, delays, hist: ChannelHistory, u_of_t,
              x0, timepts, *, rtol, atol, max_step, fixed_step,
              breakpoints, max_steps, max_abs, first_step=None,
              neutral=True, track_jumps=False, error_norm="max",
              timing=None,
              entry_map=None, state_output_map=None, state_blocks=None,
              delayed_input_map=None, method="auto", jacobian=None,
              linear_jacobian=None,
              progress=False, monitor=None, input_jumps=(),
              find_jumps=False, jump_arrivals=None):
    """Integrate the LFT from timepts[0] to timepts[-1].

    Parameters
    ----------
    rhs_out : callable (t, x, u, w, want_out=True) -> (xdot, yz)
        Core dynamics and outputs (outputs: external y then channels z;
        None when `want_out` is False).
    out : callable (t, x, u, w) -> yz
        Core outputs only.
    nx, ny : int
        Number of states and of external outputs.
    delays : ndarray
        Channel delays.
    hist : ChannelHistory
        Holds the channel history up to timepts[0]; extended in place.
    u_of_t : callable t -> ndarray
    breakpoints : ndarray
        Times in (t0, t_end] that steps must land on.
    neutral : bool
        Whether the channel entries z depend directly on w.  False: w is
        not read for the channel piece (z is computed there with w = 0).
        Neutral systems keep their steps within the smallest delay.
    error_norm : {'max', 'rms'}
        Norm of the scaled error estimates (states and channel pieces).
    track_jumps : bool
        Find the jumps of z on the way (at t0 and at each breakpoint) and
        land on their arrival times t + tau_k (neutral systems, where jumps
        do not smooth out).
    timing : timed.SystemTiming, optional
        The channels' timing laws (w_k = g_k(t) z_k(s_k(t))); their events
        must be among `breakpoints`.  The kink sub-steps then take the
        kinks' arrivals through the laws, from t0 and from the switch
        times (none for sampled channels, whose events are too many); a
        step landing on a switch evaluates the core's left limit there.
    entry_map : scipy.sparse matrix (nd, nx), optional
        z = entry_map @ x (declared by the system, checked at t0): the
        channel pieces are then the states' dense output mapped, exactly,
        with no output evaluations and nothing to check.
    state_output_map : scipy.sparse matrix (ny, nx), optional
        y = state_output_map @ x (declared by the system, checked at t0):
        the outputs at the requested times come from the states alone.
    state_blocks : (state_block, channel_block[, time_blocks]), optional
        The core's states in blocks that interact only through the delay
        lines (declared by the system, checked at t0; used with
        `entry_map`): the time-invariant blocks that receive a kink
        t0 + tau_k inside a step take sub-steps there (`kinks`), with
        steps within the smallest delay until the last kink; the implicit
        method's Jacobian is block diagonal.
    delayed_input_map : (M, rhs), optional
        The derivative is ``rhs(t, x, u, M @ w)`` (declared by the system,
        checked at t0 at w and at a perturbed w): with the entries and
        outputs from the states and M holding each channel once, the
        explicit steps read the sums M @ w of their stages in one pass
        (`StepReads.set_reduced`).
    method : {'auto', 'dopri5', 'radau5'}
        The integration method (see `METHODS`); 'auto' starts explicit and
        goes on with radau5 when the explicit stiffness test fires; an
        explicit 'dopri5' warns then (`StiffnessWarning`).
    jacobian : callable (t, x, u, w) -> (nx, nx), optional
        d f / d x of the core for the implicit method (array or sparse);
        default `linear_jacobian` or forward differences.
    linear_jacobian : ndarray, optional
        The state matrix of a linear core (its exact Jacobian).
    progress : bool
        A progress bar of the simulated time (`core.progress`).
    monitor : callable (t, t_new, values) -> str or None, optional
        Called after each accepted step [t, t_new]; ``values(tp)`` gives
        the states (nx, m) and outputs (ny, m) at times tp in [t, t_new]
        from the step's dense output (`sampler.OutputSampler.values`).  A
        string ends the run there (a success, the string its message).
    input_jumps : array_like, optional
        Times where the inputs jump: landed on, with the inputs' left
        limit at the end of the step landing there (their arrivals through
        the delays must be among `breakpoints`).
    find_jumps : bool
        Find the jumps of the inputs inside rejected steps (a callable
        input; `jumps.JumpFinder`) and land on them, and on their arrivals
        `jump_arrivals(tb)` (a callable, or None: none).
    """
    parts = _set_up(rhs_out, out, nx, ny, delays, hist, u_of_t, x0, timepts,
                    rtol=rtol, atol=atol, max_step=max_step,
                    fixed_step=fixed_step, breakpoints=breakpoints,
                    max_steps=max_steps, first_step=first_step,
                    neutral=neutral, track_jumps=track_jumps,
                    error_norm=error_norm, timing=timing,
                    entry_map=entry_map, state_output_map=state_output_map,
                    state_blocks=state_blocks,
                    delayed_input_map=delayed_input_map, method=method,
                    jacobian=jacobian, linear_jacobian=linear_jacobian,
                    jumps=(input_jumps, find_jumps, jump_arrivals))
    success, message, nsteps = _run(parts, max_steps, max_abs, progress,
                                    monitor)
    stepper, sampler = parts.stepper, parts.sampler
    nfev = parts.nfev
    if success and parts.schedule.at_end:
        nfev += sampler.end_right_limit(stepper.t, stepper.x,
                                        parts.controller.h)
    message += parts.switch.note()
    t_out, X, Y = sampler.result()
    return IntegrationResult(t_out, X, Y, success, message, nsteps,
                             parts.controller.nrej,
                             nfev + stepper.nfev + parts.jac.nfev,
                             stepper.method.name, parts.switch.switched_at,
                             parts.jac.nevals)


@dataclass
class _Parts:
    """The parts of one integration, made by `_set_up`."""
    stepper: Stepper
    sampler: OutputSampler
    controller: StepController
    schedule: BreakpointSchedule
    switch: StiffnessSwitch
    jac: CoreJacobian
    nfev: int                   # evaluations made while setting up


def _set_up(rhs_out, out, nx, ny, delays, hist, u_of_t, x0, timepts, *,
            rtol, atol, max_step, fixed_step, breakpoints, max_steps,
            first_step, neutral, track_jumps, error_norm, timing, entry_map,
            state_output_map, state_blocks, method, jacobian,
            linear_jacobian, delayed_input_map=None,
            jumps=((), False, None)) -> _Parts:
    """The parts of the integration (`integrate`'s arguments; `jumps`:
    its input_jumps, find_jumps and jump_arrivals), with the first stage
    evaluated and the system's declarations checked at t0."""
    t0, t_end = float(timepts[0]), float(timepts[-1])
    tau = np.asarray(delays, dtype=float)
    nd = tau.size
    min_tau = (timing.min_delay if timing is not None else
               float(tau.min()) if nd else np.inf)
    x = np.array(x0, dtype=float)
    norm = _maxnorm if error_norm == "max" else _rms
    fixed = fixed_step is not None

    # -- the first stage, the declared maps, the kink sub-steps --
    reads = StepReads(hist, tau, ny, out, u_of_t, neutral=neutral, Cz=None,
                      atol=atol, rtol=rtol, norm=norm, fixed=fixed,
                      timing=timing)
    w = reads.lookup(t0, 0.0, 1.0)
    # a jump of the inputs given at t0: the run starts from their right
    # limit there (an ulp later, as at every jump landed on)
    t0_right = float(np.nextafter(t0, np.inf)) if np.any(
        np.asarray(jumps[0], dtype=float) == t0) else t0
    k1, yz = rhs_out(t0, x, u_of_t(t0_right), w)
    sampler = OutputSampler(timepts, nx, ny, out, u_of_t, reads.lookup,
                            state_output_map, nd=nd)
    sampler.first(x, yz[:ny])
    z_t = yz[ny:]
    Cz = _declared_maps(hist, x, yz, ny, nd, neutral, entry_map,
                        state_output_map)
    # the outputs at the step ends are needed unless the channel pieces and
    # the external outputs both come from the states
    need_out = not (Cz is not None and (ny == 0
                                        or state_output_map is not None))
    reads.set_entry_map(Cz)
    reduced = _reduced_inputs(delayed_input_map, reads, rhs_out, u_of_t,
                              t0, t0_right, x, w, k1, need_out,
                              state_blocks)
    kinks, kinks_until, nfev = _kink_steps(
        state_blocks, Cz, entry_map, timing, hist, reads, rhs_out, u_of_t,
        t0, x, w, z_t, atol, rtol, reduced)
    kink_sources = () if timing is None else timing.kink_sources
    problem = LoopProblem(rhs_out, out, u_of_t, nx, ny, tau, t0, t_end,
                          atol, rtol, norm, fixed, need_out,
                          frozenset(np.asarray(kink_sources).tolist()))

    # -- the method, the step control, the breakpoints --
    method_, jac = _make_method(method, problem, jacobian, linear_jacobian,
                                state_blocks, x, w, reduced)
    controller = StepController(
        initial_step(x, k1, t0, t_end, rtol=rtol, atol=atol,
                     fixed_step=fixed_step, first_step=first_step), t0,
        max_step=max_step, fixed_step=fixed_step, min_tau=min_tau,
        neutral=bool(neutral), kinks_until=kinks_until)
    caps = [("max_step", max_step)]
    if fixed:
        caps.append(("fixed_step", float(fixed_step)))
    if neutral and nd:
        caps.append((f"the smallest delay ({min_tau:.3g}) of a neutral loop "
                     "(its channel entries depend on delayed values)",
                     min_tau))
    # (attributed to simulate's caller: _set_up, integrate, simulate)
    warn_many_steps(t_end - t0, caps, max_steps, stacklevel=4)
    input_jumps, find_jumps, jump_arrivals = jumps
    schedule = BreakpointSchedule(
        t0, t_end, breakpoints, tau=tau, track_jumps=track_jumps,
        arrival=None if timing is None else timing.arrival, atol=atol,
        rtol=rtol, jumps=input_jumps, jump_arrivals=jump_arrivals)
    if nd:
        schedule.push_jumps(t0, _left_entries(hist, t0, nd), z_t)
    stepper = Stepper(problem, method_, reads, controller, schedule, x, k1,
                      z_t, kinks, JumpFinder(u_of_t, atol, rtol)
                      if find_jumps and not fixed else None)
    switch = StiffnessSwitch(method, lambda: RadauIIA5(method_.problem))
    return _Parts(stepper, sampler, controller, schedule, switch, jac,
                  nfev + 1)


def _run(parts: _Parts, max_steps: int, max_abs: float, progress: bool,
         monitor=None):
    """The stepping loop: (success, message, accepted steps).  A `monitor`
    that returns a string after a step ends the run there, a success with
    that message."""
    stepper, sampler, controller = parts.stepper, parts.sampler, \
        parts.controller
    p = stepper.problem
    t0, t_end, nx = p.t0, p.t_end, p.nx
    # (bound once: the loop runs once per step)
    take_step, sample, advance = stepper.step, sampler.sample, stepper.advance
    accepted = controller.accepted
    # (a monitored run ends where its monitor says, not at t_end)
    pace_at = _control.PACE_STEPS if monitor is None else -1
    nsteps = 0
    success, message = True, "integration finished"
    bar = progress_bar(t_end - t0, enabled=progress, desc="simulate",
                       unit="s")
    try:
        while stepper.t < t_end:
            if nsteps >= max_steps:
                return False, (f"stopped at t = {stepper.t:.6g} after "
                               f"max_steps = {max_steps} steps; raise "
                               "max_steps or loosen rtol/atol"), nsteps
            if stepper.at_breakpoint:
                # right-hand values at a breakpoint: outputs there are
                # right limits
                sampler.right_limit(stepper.t, stepper.right_limits())
            step = take_step()
            if step is None:
                return False, stepper.failure, nsteps
            sample(step)
            stop = None if monitor is None else monitor(
                step.t, step.t_new, lambda tp, s=step: sampler.values(s, tp))
            stiff = advance(step)
            nsteps += 1
            if nsteps == pace_at:
                # (attributed to simulate's caller: warn_pace, _run,
                # integrate, simulate)
                _control.warn_pace(t0, stepper.t, t_end, nsteps, max_steps,
                                   stacklevel=4)
            bar.set(stepper.t - t0)
            # (the ufunc's reduce: the same maximum without ndarray.max)
            xmax = _MAX(np.abs(stepper.x)) if nx else 0.0
            if nx and xmax > max_abs:
                return False, (f"solution blew up: |x| = {xmax:.3g} > "
                               f"max_abs = {max_abs:.3g} at t = "
                               f"{stepper.t:.6g}; the response is returned "
                               "up to that time"), nsteps
            if stop is not None:
                return True, stop, nsteps
            accepted(stepper.method, step.err, step.attempt, step.lands)
            if stiff:
                # (attributed to simulate's caller: _run, integrate,
                # simulate)
                stepper.method = parts.switch(stepper.t, stepper.method,
                                              stacklevel=4)
    finally:
        bar.close()
    return success, message, nsteps


def _left_entries(hist, t0, nd):
    """The channel entries just before t0 (from the history)."""
    return hist(np.full(nd, t0), np.full(nd, t0 - 1e-12 * max(1.0,
                                                             abs(t0))))


def _declared_maps(hist, x, yz, ny, nd, neutral, entry_map,
                   state_output_map):
    """Check what the system declares at t0 (shared entries, z = entry_map
    @ x, y = state_output_map @ x); returns the stored rows' map of the
    states (None: the entries come from the core's outputs)."""
    z_t = yz[ny:]
    # channels sharing one entry signal: one history row each (rows `zsel`)
    zsel = hist.representatives
    k = hist.unshared(z_t)
    if k is not None:
        j = hist.representative(k)
        raise ValueError(
            f"shared_entries declares channel {k} to carry channel {j}'s "
            f"entry, but at t0 they are {z_t[k]:.6g} and {z_t[j]:.6g}")
    Cz = None
    if entry_map is not None and nd:
        if neutral:
            raise ValueError(
                "entry_map declares the channel entries a map of the states "
                "alone, but they depend on the delayed values w (a neutral "
                "system): drop entry_map")
        zx = entry_map @ x
        k = first_mismatch(z_t, zx)
        if k is not None:
            raise ValueError(
                f"entry_map declares z = entry_map @ x, but at t0 channel "
                f"{k}'s entry is {z_t[k]:.6g} and entry_map @ x gives "
                f"{zx[k]:.6g}")
        Cz = entry_map if zsel is None else entry_map[zsel]
    if state_output_map is not None and ny:
        yx = state_output_map @ x
        k = first_mismatch(yz[:ny], yx)
        if k is not None:
            raise ValueError(
                f"state_output_map declares y = state_output_map @ x, but at "
                f"t0 output {k} is {yz[k]:.6g} and state_output_map @ x "
                f"gives {yx[k]:.6g}")
    return Cz


def _reduced_inputs(declared, reads, rhs_out, u_of_t, t0, t0_right, x, w,
                    k1, need_out, state_blocks):
    """A `delayed_input_map` checked at t0 (at w and at a perturbed w;
    ValueError if the core's derivative differs) and, where the stage
    reads can be its sums (`StepReads.set_reduced`; outputs not needed at
    the step ends, each row of M read by one block's kink sub-steps), the
    methods' rhs of the sums (t, x, u, v, want_out) -> (xdot, None) and
    the kink sub-steps' (`kinks.ReducedValues`); else None."""
    if declared is None or not reads.nd:
        return None
    M, rhs = declared
    u0 = u_of_t(t0_right)
    rng = np.random.default_rng(0)
    w2 = w + 1e-3 * (1.0 + np.abs(w)) * rng.standard_normal(w.size)
    for wi, fi in ((w, k1), (w2, rhs_out(t0, x, u0, w2, False)[0])):
        got = np.asarray(rhs(t0, x, u0, M @ wi), dtype=float).reshape(-1)
        k = first_mismatch(fi, got) if got.shape == fi.shape else 0
        if k is not None:
            raise ValueError(
                f"delayed_input_map declares the derivative rhs(t, x, u, "
                f"M @ w), but at t0 state {k}'s derivative is {fi[k]:.6g} "
                f"and rhs gives "
                f"{got[k] if got.shape == fi.shape else got.shape}: the "
                f"core must depend on w only through M @ w")
    sub_steps = ReducedValues(M, lambda t, x_, v: rhs(t, x_, u_of_t(t), v))
    if need_out or (state_blocks is not None and not sub_steps.fits(
            state_blocks[1])) or not reads.set_reduced(M):
        return None

    def stage_rhs(t, x_, u, v, want_out=False):
        return rhs(t, x_, u, v), None
    return stage_rhs, sub_steps


def _kink_steps(state_blocks, Cz, entry_map, timing, hist, reads, rhs_out,
                u_of_t, t0, x, w, z_t, atol, rtol, reduced=None):
    """The blocks' declaration checked at t0 and, with an entry map, the
    kink sub-steps: (KinkSteps or None, the time of the last kink, the
    evaluations made); `reduced`: `_reduced_inputs`' pair."""
    if state_blocks is None:
        return None, -np.inf, 0
    tau = reads.tau

    def core_rhs(t_, x_, w_):
        return rhs_out(t_, x_, u_of_t(t_), w_, False)[0]
    sb_, cb_, *tblocks = state_blocks
    tblocks = tblocks[0] if tblocks else ()
    # without kink sub-steps (no entry map) only the blocks' independence
    # matters (the Jacobian's sparsity), not time
    src = np.empty(0) if timing is None else timing.kink_sources
    check_blocks(core_rhs, t0, x, w, sb_, cb_, first_mismatch,
                 tblocks if Cz is not None else np.unique(sb_),
                 horizon=min(1.0, 0.9 * (float(src[0]) - t0))
                 if src.size else 1.0)
    if Cz is None or not (timing is None or timing.splits):
        return None, -np.inf, 7

    def read_sub(tt, shift, chans):
        if timing is not None:
            return reads.read_channels(tt, shift, chans)
        s_ = tt - tau[chans]
        idx = reads.cursor_now()
        return hist.read_at(s_, s_ + shift, chans,
                            None if idx is None else idx[chans])
    # entries that jump at t0 (a history not continuous with x0)
    z_left = _left_entries(hist, t0, tau.size)
    jumps = np.abs(z_t - z_left) > atol + rtol * np.maximum(
        np.abs(z_left), np.abs(z_t))
    kink_sources = () if timing is None else timing.kink_sources
    splitter = KinkSplitter(t0, tau, sb_, cb_, Cz, jumps=jumps,
                            entry_map=entry_map, time_blocks=tblocks,
                            arrival=None if timing is None else
                            timing.arrival, sources=kink_sources,
                            pair_arrival=None if timing is None else
                            timing.pair_arrival)
    kinks_until = float(splitter.kt[-1]) if splitter.kt.size else -np.inf
    return KinkSteps(splitter, core_rhs, read_sub, None if reduced is None
                     else reduced[1]), kinks_until, 7


def _make_method(method, problem, jacobian, linear_jacobian, state_blocks,
                 x, w, reduced=None):
    """The first method of the run (dopri5 for 'auto') and the implicit
    method's Jacobian (a user's checked for its shape at t0)."""
    if method not in METHOD_NAMES:
        raise ValueError(f"method must be one of {', '.join(METHOD_NAMES)}; "
                         f"got {method!r}")
    p = problem
    rhs_out = p.rhs_out

    def core_f(t_, x_, u_, w_):
        return rhs_out(t_, x_, u_, w_, False)[0]
    jac = CoreJacobian(core_f, p.nx, user=jacobian, constant=linear_jacobian,
                       blocks=None if state_blocks is None else
                       np.asarray(state_blocks[0]))
    sp = StepProblem(rhs_out, p.u_of_t, p.nx, p.need_out, p.rtol, p.atol,
                     p.norm, p.fixed, jac,
                     None if reduced is None else reduced[0])
    if jacobian is not None:
        jac(p.t0, x, p.u_of_t(p.t0), w)  # its shape checked before the run
    name = "dopri5" if method == "auto" else method
    return METHODS[name](sp), jac
