"""Runge-Kutta integration of delay-differential(-algebraic) systems in LFT
form: x' = f(t, x, u, w), [y; z] = g(t, x, u, w), w_k(t) = z_k(t - tau_k).

The method is the Dormand-Prince 5(4) pair with Shampine's quartic
continuous extension.  Delayed values are read at every stage from the dense
channel history (`ChannelHistory`), so the step-size control sees their
variation; steps are at most the smallest delay long, so every lookup falls
in the completed history (explicit scheme, no iteration); steps land on the
breakpoints propagated from the start (derivative jumps at t0 + sums of
delays) up to the order that matters, and on all of them for neutral
systems, whose jumps never smooth out.

The channel history over a step is the quartic through z at theta = 0, 1/4,
1/2, 3/4, 1, with the states at the interior nodes taken from the continuous
extension: its error is O(h^5) like that of the extension itself, so the
method keeps order 5 with delays in the loop.
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np

import heapq

from .history import ChannelHistory, first_mismatch
from .kinks import KinkSplitter, check_blocks

__all__ = ["DormandPrince54", "IntegrationResult", "integrate",
           "propagate_breakpoints"]


class DormandPrince54:
    """Butcher tableau, error weights and dense output of DOPRI5 (FSAL)."""

    order = 5
    error_estimator_order = 4
    n_stages = 6
    C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1])
    A = np.array([
        [0, 0, 0, 0, 0],
        [1 / 5, 0, 0, 0, 0],
        [3 / 40, 9 / 40, 0, 0, 0],
        [44 / 45, -56 / 15, 32 / 9, 0, 0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
    B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
    E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200,
                  -22 / 525, 1 / 40])
    # x(t + theta h) = x + h K^T (P [theta, theta^2, theta^3, theta^4])
    P = np.array([
        [1, -8048581381 / 2820520608, 8663915743 / 2820520608,
         -12715105075 / 11282082432],
        [0, 0, 0, 0],
        [0, 131558114200 / 32700410799, -68118460800 / 10900136933,
         87487479700 / 32700410799],
        [0, -1754552775 / 470086768, 14199869525 / 1410260304,
         -10690763975 / 1880347072],
        [0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632],
        [0, -282668133 / 205662961, 2019193451 / 616988883,
         -1453857185 / 822651844],
        [0, 40617522 / 29380423, -110615467 / 29380423,
         69997945 / 29380423]])


# Quartic through equispaced nodes: coefficients = values @ _NODE_TO_COEF.
_NODES = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
_NODE_TO_COEF = np.linalg.inv(np.vander(_NODES, 5, increasing=True)).T
# interior nodes where z is computed from the dense state, and a check point
_CHECK_NODES = np.array([0.25, 0.5, 0.75, 0.625])


def propagate_breakpoints(t0: float, t_end: float, delays: np.ndarray, *,
                          neutral: bool, max_level: int,
                          max_count: int) -> np.ndarray:
    """Times t0 + (sums of delays) in (t0, t_end], sorted and merged.

    A derivative jump at t0 reaches t0 + tau_i, t0 + tau_i + tau_j, ...;
    each passage through a delay smooths it by one order unless the system
    is neutral.  Levels (number of delays summed) up to `max_level` are kept
    (all levels for neutral systems), whole levels only, while the total
    stays within `max_count`.
    """
    span = t_end - t0
    if delays.size == 0 or span <= 0:
        return np.empty(0)
    d = np.unique(delays)
    d = d[d <= span]
    if d.size > max_count:
        return np.empty(0)                  # the first level is too many
    out: list[float] = []
    level = {0.0}
    nlev = 0
    while level and (neutral or nlev < max_level):
        nxt = {a + b for a in level for b in d if a + b <= span * (1 + 1e-14)}
        if not nxt or len(out) + len(nxt) > max_count:
            break
        out.extend(nxt)
        level = nxt
        nlev += 1
    if not out:
        return np.empty(0)
    bp = np.unique(np.array(out))
    tol = 1e-12 * max(span, 1.0)
    keep = np.concatenate([[True], np.diff(bp) > tol])
    return t0 + bp[keep]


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


def _selection(M):
    """The column of each row when the sparse matrix M selects entries
    (exactly one 1.0 per row), else None."""
    if M is None or M.nnz != M.shape[0] or not np.all(
            np.diff(M.indptr) == 1) or not np.all(M.data == 1.0):
        return None
    return M.indices


def integrate(rhs_out, out, nx, ny, delays, hist: ChannelHistory, u_of_t,
              x0, timepts, *, rtol, atol, max_step, fixed_step,
              breakpoints, max_steps, max_abs, first_step=None,
              neutral=True, track_jumps=False, error_norm="max",
              entry_map=None, state_output_map=None, state_blocks=None):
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
    error_norm : {'max', 'rms'}
        Norm of the scaled error estimates (states and channel pieces).
    track_jumps : bool
        Find the jumps of z on the way (at t0 and at each breakpoint) and
        land on their arrival times t + tau_k (neutral systems, where jumps
        do not smooth out).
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
        t0 + tau_k inside a step take sub-steps there (`kinks`).
    """
    tab = DormandPrince54
    A, C, B, E, P = tab.A, tab.C, tab.B, tab.E, tab.P
    t0, t_end = float(timepts[0]), float(timepts[-1])
    tau = np.asarray(delays, dtype=float)
    nd = tau.size
    min_tau = float(tau.min()) if nd else np.inf
    x = np.array(x0, dtype=float)
    m_total = len(timepts)
    # column-major: each output time's states are written contiguously
    X = np.empty((nx, m_total), order="F")
    Y = np.empty((ny, m_total), order="F")
    nfev = 0

    def lookup(t, c, h, rows_sorted=False, nxt=None):
        """Delayed values at time(s) t (scalar or (m,)) with local step
        coordinates c; the index time is moved towards the inside of the
        step so that a breakpoint hit up to rounding is read from the side
        the step lies on.  `rows_sorted`: the times t increase (stage
        rows of one step), which allows the cheaper one-piece read; `nxt`
        (compiled reads): receives each channel's piece of the last row."""
        if nd == 0:
            return np.empty(np.shape(t) + (0,))
        t = np.asarray(t, dtype=float)
        c = np.asarray(c, dtype=float)
        shift = (0.5 - c) * 1e-9 * max(h, 1e-300)
        start = cursor_now()
        if start is not None and (hist.compiled or (t.ndim == 1
                                                    and rows_sorted)):
            rows = hist.read_rows(np.atleast_1d(t), np.atleast_1d(shift),
                                  tau, start, nxt)
            return rows if t.ndim else rows[0]
        s = t[..., None] - tau
        return hist(s, s + shift[..., None], start=start)

    # piece of t - tau for each channel (compiled reads, or many channels:
    # for a few, numpy's binary search is as cheap), kept valid when old
    # pieces are dropped
    cur = {"idx": hist.cursor(t0 - tau) if nd >= 64 or (nd and hist.compiled)
           else None,
           "dropped": hist.shifted}

    def cursor_now():
        if cur["idx"] is None:
            return None
        if hist.shifted != cur["dropped"]:
            cur["idx"] = np.maximum(cur["idx"] - (hist.shifted
                                                  - cur["dropped"]), 0)
            cur["dropped"] = hist.shifted
        return cur["idx"]

    # compiled stage reads whose last row is the step end (c = 1) leave the
    # cursors of the step end in `cur_next`: no separate walk on accepting
    use_next = cur["idx"] is not None and hist.compiled and not neutral
    cur_next = np.empty(nd, dtype=np.int64) if use_next else None

    def advance_cursor(t_now):
        # move each channel's cursor to the piece holding t_now - tau
        idx = cursor_now()
        if idx is not None:
            cur["idx"] = hist.advance_to(idx, t_now, tau)

    # all lookups of a step at once (steps never exceed the smallest delay,
    # so they only read completed history); rows: stages 1..5 (the last
    # one, c = 1, also serves the end point);
    # the nodes of the channel piece only when z depends on w (neutral):
    # otherwise z at the nodes is computed with w = 0, which it ignores
    c_all = np.concatenate([C[1:], _CHECK_NODES]) if neutral else C[1:]
    ROW_END = 4
    w_zero = np.zeros(nd)

    # first output and first stage
    w = lookup(t0, 0.0, 1.0)
    k1, yz = rhs_out(t0, x, u_of_t(t0), w)
    nfev += 1
    X[:, 0] = x
    Y[:, 0] = yz[:ny]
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
    # the outputs at the step ends are needed unless the channel pieces and
    # the external outputs both come from the states
    need_out = not (Cz is not None and (ny == 0
                                        or state_output_map is not None))
    # maps that select states (one 1 per row): indices instead
    ysel = _selection(state_output_map)
    zidx = _selection(Cz)
    zident = zidx is not None and zidx.size == nx and np.array_equal(
        zidx, np.arange(nx))
    splitter = None
    if state_blocks is not None and Cz is not None:
        def core_rhs(t_, x_, w_):
            return rhs_out(t_, x_, u_of_t(t_), w_, False)[0]

        def read_sub(s_, si_, chans):
            idx = cursor_now()
            return hist.read_at(s_, si_, chans,
                                None if idx is None else idx[chans])
        sb_, cb_, *tblocks = state_blocks
        tblocks = tblocks[0] if tblocks else ()
        check_blocks(core_rhs, t0, x, w, sb_, cb_, first_mismatch, tblocks)
        nfev += 7
        # entries that jump at t0 (a history not continuous with x0)
        z_left = hist(np.full(nd, t0), np.full(nd, t0 - 1e-12 * max(
            1.0, abs(t0))))
        jumps = np.abs(z_t - z_left) > atol + rtol * np.maximum(
            np.abs(z_left), np.abs(z_t))
        splitter = KinkSplitter(t0, tau, sb_, cb_, Cz, jumps=jumps,
                                entry_map=entry_map, time_blocks=tblocks)
    ip = 1                               # next output index

    def rms(v):
        if not v.size:
            return 0.0
        big = float(np.max(np.abs(v)))
        if not 0.0 < big < 1e150:
            # scaled first, so that squares cannot overflow
            return big * float(np.sqrt(np.mean((v / big) ** 2))) if \
                0.0 < big < np.inf else big
        return float(np.sqrt(np.mean(v * v)))

    def maxnorm(v):
        return float(np.max(np.abs(v))) if v.size else 0.0

    norm = maxnorm if error_norm == "max" else rms

    if fixed_step is not None:
        h = float(fixed_step)
    elif first_step is not None:
        h = float(first_step)
    else:
        scale = atol + rtol * np.abs(x)
        d0, d1 = rms(x / scale), rms(k1 / scale)
        h = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        # a tiny atol on a state starting at 0 with a non-zero slope makes
        # d1 huge: keep the first step clear of the underflow test below
        h = max(h, 100 * np.finfo(float).eps * max(1.0, abs(t0),
                                                    abs(t_end)))
        h = min(h, 0.1 * (t_end - t0))
    h = min(h, max_step, min_tau)
    # breakpoints: the static ones (derivative jumps propagated from t0) and,
    # for channels that jump (neutral systems), the jumps found on the way:
    # a jump of z_k at time b reaches w_k at b + tau_k
    # a breakpoint within rounding of t_end would leave a step of a few ulps
    # to t_end (an underflow): t_end stands for it
    end_tol = 1e-12 * max(1.0, abs(t_end))
    pending = [float(b) for b in breakpoints
               if t0 < b < t_end - end_tol] + [t_end]
    heapq.heapify(pending)

    # whether t_end is a breakpoint: its output is then a right limit too
    end_bp = [bool(nd) and any(abs(b - t_end) <= end_tol
                               for b in breakpoints)]

    def push_jumps(tb, z_left, z_right):
        if track_jumps and nd:
            jtol = atol + rtol * np.maximum(np.abs(z_left), np.abs(z_right))
            for b in tb + tau[np.abs(z_right - z_left) > jtol]:
                if b < t_end - end_tol:
                    heapq.heappush(pending, float(b))
                elif b <= t_end + end_tol:
                    end_bp[0] = True

    if nd:
        z_before = hist(np.full(nd, t0), np.full(nd, t0 - 1e-12 * max(
            1.0, abs(t0))))
        push_jumps(t0, z_before, z_t)
    t = t0
    K = np.empty((7, nx))
    nsteps = nrej = 0
    message = "integration finished"
    success = True
    fac_max = 10.0
    at_breakpoint = False
    while t < t_end:
        if nsteps >= max_steps:
            success = False
            message = (f"stopped at t = {t:.6g} after max_steps = {max_steps} "
                       "steps; raise max_steps or loosen rtol/atol")
            break
        if at_breakpoint:
            # right-hand values at a breakpoint: re-evaluate the first stage,
            # and send the jumps found there down their delay lines
            k1, yz = rhs_out(t, x, u_of_t(t), lookup(t, 0.0, h))
            nfev += 1
            if ny and ip and timepts[ip - 1] == t and state_output_map is None:
                # outputs at a breakpoint are right limits (as python-control's
                # step responses: a delayed step is 1 from t0 + tau on)
                Y[:, ip - 1] = yz[:ny]
            push_jumps(t, z_t, yz[ny:])
            z_t = yz[ny:]
            at_breakpoint = False
        while pending and pending[0] <= t + 1e-13 * max(1.0, abs(t)):
            heapq.heappop(pending)
        t_next_bp = pending[0] if pending else t_end
        h_bp = t_next_bp - t
        h_try = float(fixed_step) if fixed_step is not None else \
            min(h, max_step, min_tau)
        # land on the breakpoint, also instead of leaving a sliver before it
        lands = h_try >= h_bp or (fixed_step is None and 1.05 * h_try >= h_bp)
        h_free = h_try                       # proposal kept past a landing
        h = h_bp if lands else h_try
        if h <= 10 * np.finfo(float).eps * max(1.0, abs(t)):
            success = False
            message = (f"step size underflow at t = {t:.6g}: the solution is "
                       "likely singular or too stiff for this method")
            break
        Wst = lookup(t + c_all * h, c_all, h, rows_sorted=not neutral,
                     nxt=cur_next)
        # the pieces dropped when cur_next's indices were taken
        next_dropped = cur["dropped"]
        K[0] = k1
        for i in range(1, 6):
            ti = t + C[i] * h
            xi = x + h * (A[i, :i] @ K[:i])
            K[i], _ = rhs_out(ti, xi, u_of_t(ti), Wst[i - 1], False)
        t_new = t_next_bp if lands else t + h
        x_new = x + h * (B @ K[:6])
        k7, yz_new = rhs_out(t_new, x_new, u_of_t(t_new), Wst[ROW_END],
                             need_out)
        K[6] = k7
        nfev += 6
        split = None
        if splitter is not None and np.all(np.isfinite(x_new)):
            # blocks with a kink inside the step: sub-steps at the kinks
            split = splitter.split(t, t_new, x, K, Wst, core_rhs, read_sub,
                                   A=A, B=B, C=C, E=E, P=P, atol=atol,
                                   rtol=rtol)
            if split is not None:
                x_new[split.states] = split.x_end
                K[6, split.states] = split.k_end
                k7 = K[6].copy()
                if need_out:
                    yz_new = out(t_new, x_new, u_of_t(t_new), Wst[ROW_END])
                    nfev += 1
                nfev += split.nfev
        if fixed_step is None and nx:
            scale = atol + rtol * np.maximum(np.abs(x), np.abs(x_new))
            ev = h * (E @ K) / scale
            if split is not None:
                ev[split.states] = split.err
            err = norm(ev)
        else:
            err = 0.0
        Qh = K.T @ (h * P)                                 # (nx, 4)

        def dense(theta):
            th = np.asarray(theta, dtype=float)
            pw = np.stack([th, th ** 2, th ** 3, th ** 4])
            return x[:, None] + Qh @ pw

        if Cz is not None and np.isfinite(err):
            # channel piece: the mapped dense output, exactly
            if zident:
                zcoef = (x, Qh)            # written straight into the store
            elif zidx is not None:
                zcoef = np.empty((zidx.size, 5))
                zcoef[:, 0] = x[zidx]
                zcoef[:, 1:] = Qh[zidx]
            else:
                Xc = np.empty((nx, 5))
                Xc[:, 0] = x
                Xc[:, 1:] = Qh
                zcoef = Cz @ Xc
        elif nd and np.isfinite(err):
            # channel piece: quartic through z at the nodes; its error is
            # checked against z computed at theta = 5/8 (the step control
            # sees the delayed values even when z is not a state, e.g. a
            # delayed input)
            zn = np.empty((5, hist.nrows))
            if zsel is None:
                zn[0] = z_t
                zn[4] = yz_new[ny:]
            else:
                zn[0] = z_t[zsel]
                zn[4] = yz_new[ny:][zsel]
            xm = dense(_CHECK_NODES)
            for j, th_j in enumerate(_CHECK_NODES):
                tj = t + th_j * h
                zj = out(tj, xm[:, j], u_of_t(tj),
                         Wst[5 + j] if neutral else w_zero)[ny:]
                if zsel is not None:
                    zj = zj[zsel]
                if j < 3:
                    zn[j + 1] = zj
                else:
                    z_check = zj
            nfev += 4
            zcoef = zn.T @ _NODE_TO_COEF
            if fixed_step is None:
                z_pred = zcoef @ (_CHECK_NODES[3] ** np.arange(5))
                zscale = atol + rtol * np.max(np.abs(zn), axis=0)
                err = max(err, norm((z_pred - z_check) / zscale))
        if not np.isfinite(err) or not np.all(np.isfinite(x_new)):
            if fixed_step is None and h > 1e-12 * max(1.0, abs(t)):
                h *= 0.2
                nrej += 1
                fac_max = 1.0
                continue
            success = False
            message = _not_finite_message(t, t_new, x, h, K, A, C)
            break
        if err > 1.0:
            h *= max(0.2, 0.9 * err ** (-1 / 5))
            nrej += 1
            fac_max = 1.0
            continue
        # -- accept: store the channel piece --
        if nd:
            hist.append(t, t_new, zcoef,
                        sub=None if split is None else split.sub)
        # -- outputs at the requested times in (t, t_new] --
        j1 = ip
        while j1 < m_total and timepts[j1] <= t_new:
            j1 += 1
        if j1 > ip:
            tp = timepts[ip:j1]
            th = (tp - t) / h
            xs = dense(th)
            if split is not None:
                for col, tq in enumerate(tp):
                    xs[split.states, col] = split.values(tq)
            if state_output_map is not None:
                # outputs from the states alone: no reads, no evaluations
                if tp[-1] == t_new:
                    xs[:, -1] = x_new
                Y[:, ip:j1] = xs[ysel] if ysel is not None else \
                    state_output_map @ xs
                tp = ()
            Wout = lookup(tp, th, h) if ny and len(tp) else None
            for col, tq in enumerate(tp):
                if tq == t_new:
                    xs[:, col] = x_new
                    if ny:
                        Y[:, ip + col] = yz_new[:ny]
                elif ny:
                    Y[:, ip + col] = out(tq, xs[:, col], u_of_t(tq),
                                         Wout[col])[:ny]
            X[:, ip:j1] = xs
            ip = j1
        nsteps += 1
        at_breakpoint = bool(nd and t_new < t_end and (lands or (
            pending and pending[0] <= t_new + 1e-13 * max(1.0, abs(t_new)))))
        t, x, k1 = t_new, x_new, k7
        if need_out:
            z_t = yz_new[ny:]
        if use_next:
            # indices of before the append (and of any read since, which
            # may have shifted cur["idx"]): cursor_now shifts them by the
            # pieces dropped since
            cur["idx"], cur_next = cur_next, cur["idx"]
            cur["dropped"] = next_dropped
        else:
            advance_cursor(t)
        if nx and np.max(np.abs(x)) > max_abs:
            success = False
            message = (f"solution blew up: |x| = {np.max(np.abs(x)):.3g} > "
                       f"max_abs = {max_abs:.3g} at t = {t:.6g}; the "
                       "response is returned up to that time")
            break
        if fixed_step is None:
            fac = fac_max if err == 0 else min(fac_max,
                                               0.9 * err ** (-1 / 5))
            # after a step shortened to land, resume from the free proposal
            h = h * max(fac, 0.2)
            if lands:
                h = max(h, h_free)
            fac_max = 10.0
    if success and end_bp[0] and ny and ip == m_total and \
            timepts[-1] == t and state_output_map is None:
        Y[:, ip - 1] = out(t, x, u_of_t(t), lookup(t, 0.0, h))[:ny]
        nfev += 1
    return IntegrationResult(timepts[:ip].copy(), X[:, :ip], Y[:, :ip],
                             success, message, nsteps, nrej, nfev)


def _not_finite_message(t, t_new, x, h, K, A, C):
    """Why a step could not be made finite: the update function returned
    a non-finite derivative at finite states (named, with the time), or the
    solution itself blew up."""
    for i in range(K.shape[0] - 1):
        xi = x + h * (A[i, :i] @ K[:i])
        if np.all(np.isfinite(xi)) and not np.all(np.isfinite(K[i])):
            return (f"the core's update function returned a non-finite "
                    f"derivative at t = {t + C[i] * h:.6g} with finite "
                    "states and inputs (a NaN or an overflow in it)")
    return f"solution is not finite at t = {t_new:.6g}: it blew up"


def step_discrete(upd_out, nx, ny, delays, zhist0, u_seq, x0, times,
                  max_abs):
    """Exact stepping of a discrete-time LFT with integer delays.

    ``zhist0`` (dmax, nd) holds z[n] for n = -dmax, ..., -1; ``u_seq(n)``
    is the input at sample n and ``times[n]`` its time.  Returns
    (states (nx, m), outputs (ny, m), success, message).
    """
    nsteps_total = len(times)
    d = np.asarray(delays, dtype=int)
    nd = d.size
    dmax = int(d.max()) if nd else 0
    Z = np.empty((dmax + nsteps_total, nd))
    Z[:dmax] = zhist0
    chan = np.arange(nd)
    x = np.array(x0, dtype=float)
    X = np.empty((nx, nsteps_total))
    Y = np.empty((ny, nsteps_total))
    for n in range(nsteps_total):
        w = Z[dmax + n - d, chan] if nd else np.empty(0)
        xn, yz = upd_out(times[n], x, u_seq(n), w)
        X[:, n] = x
        Y[:, n] = yz[:ny]
        Z[dmax + n] = yz[ny:]
        x = xn
        if nx and not (np.all(np.isfinite(x)) and np.max(np.abs(x)) <= max_abs):
            return X[:, :n + 1], Y[:, :n + 1], False, (
                f"solution blew up after step {n}: |x| = "
                f"{np.max(np.abs(x)):.3g} > max_abs = {max_abs:.3g}")
    return X, Y, True, "integration finished"

