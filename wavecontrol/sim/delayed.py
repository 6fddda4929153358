"""The delayed values of a step, and the step's own piece of the delay lines.

`StepReads` reads w_k(t) = z_k(t - tau_k) for a step's stages from the
dense channel history (`ChannelHistory`), keeping a cursor per channel, and
builds the step's channel piece from its dense state output: the mapped
dense output when the entries are a map of the states, else the quartic
through z at theta = 0, 1/4, 1/2, 3/4, 1 (the states at the interior nodes
from the continuous extension), checked at theta = 5/8.

When the step is longer than a delay some reads fall inside the step: a
tentative piece then stands for the step in the history (first the last
piece continued, then the piece of the method's current iterate), and
`settle` reads again and says how much the reads changed, in units of the
tolerance.
"""

from __future__ import annotations

import numpy as np

from .history import ChannelHistory

__all__ = ["StepReads", "NODES", "NODE_TO_COEF", "CHECK_NODES"]

# Quartic through equispaced nodes: coefficients = values @ NODE_TO_COEF.
NODES = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
NODE_TO_COEF = np.linalg.inv(np.vander(NODES, 5, increasing=True)).T
# interior nodes where z is computed from the dense state, and a check point
CHECK_NODES = np.array([0.25, 0.5, 0.75, 0.625])
_CHECK_POWERS = np.stack([CHECK_NODES ** k for k in range(1, 5)])
# z at the check node from the quartic's coefficients
_CHECK_MONOMIALS = CHECK_NODES[3] ** np.arange(5)
# (index, node as a float) of the check nodes, for the loop of a piece
_CHECK_LIST = [(j, float(th)) for j, th in enumerate(CHECK_NODES)]


def _selection(M):
    """The column of each row when the sparse matrix M selects entries
    (exactly one 1.0 per row), else None."""
    if M is None or M.nnz != M.shape[0] or not np.all(
            np.diff(M.indptr) == 1) or not np.all(M.data == 1.0):
        return None
    return M.indices


def _rows(ts, u_of_t, W):
    """The core's inputs [u; w] at the times `ts` as rows (m, nu + nd),
    from the inputs u_of_t and the delayed values W (m, nd)."""
    const = getattr(u_of_t, "constant", None)
    if const is None:
        U = np.array([u_of_t(t) for t in ts], dtype=float).reshape(
            len(ts), -1)
        return np.concatenate([U, W], axis=1)
    nu = const.size
    UW = np.empty((len(ts), nu + W.shape[1]))
    UW[:, :nu] = const
    UW[:, nu:] = W
    return UW


class StepReads:
    """Reads of the delay lines for the steps of one integration.

    Parameters
    ----------
    hist : ChannelHistory
    tau : ndarray
        Channel delays.
    ny : int
        Number of external outputs (the core's outputs are [y; z]).
    out : callable (t, x, u, w) -> yz
    u_of_t : callable
    neutral : bool
        z depends directly on w (then w is read at the check nodes too).
    Cz : scipy.sparse matrix, optional
        The stored rows as a map of the states (declared entry map).
    atol, rtol, norm, fixed
        The tolerances, the error norm, and whether steps are fixed (no
        check of the piece).
    """

    def __init__(self, hist: ChannelHistory, tau, ny, out, u_of_t, *,
                 neutral, Cz, atol, rtol, norm, fixed, timing=None):
        self.hist, self.tau, self.ny = hist, tau, ny
        self.out, self.u_of_t = out, u_of_t
        # a linear core's outputs at many points in one call
        self.at_rows = getattr(out, "at_rows", None)
        self._du = None
        self.nd = nd = tau.size
        # channel timing laws (`timed.SystemTiming`), or None: constant
        self.timing = timing
        self._chans = np.arange(nd)
        self.min_tau = (timing.min_delay if timing is not None else
                        float(tau.min()) if nd else np.inf)
        self.neutral = neutral
        self.atol, self.rtol, self.norm, self.fixed = atol, rtol, norm, fixed
        # (as 0-d arrays: cheaper operands for numpy than Python floats)
        self._atol = np.array(atol, dtype=float)
        self._rtol = np.array(rtol, dtype=float)
        self.zsel = hist.representatives
        self.set_entry_map(Cz)
        self.w_zero = np.zeros(nd)
        # piece of t - tau for each channel (compiled reads, or many
        # channels: for a few, numpy's binary search is as cheap), kept
        # valid when old pieces are dropped
        t0 = hist.t_end
        self.idx = hist.cursor(t0 - tau) if timing is None and (
            nd >= 64 or (nd and hist.compiled)) else None
        self.dropped = hist.shifted
        # compiled stage reads whose last row is the step end leave the
        # cursors of the step end in `cur_next`
        self.use_next = self.idx is not None and hist.compiled and \
            not neutral and timing is None
        self.cur_next = np.empty(nd, dtype=np.int64) if self.use_next \
            else None
        self.next_dropped = self.dropped
        # stage reads straight into the compiled read (constant delays)
        self._direct = self.idx is not None and hist.compiled and \
            timing is None
        if self._direct:
            # (the pieces of the last row of a read that does not ask)
            self._nxt = np.empty(nd, dtype=np.int64)
            self._read = hist.stage_reader(tau) or (
                lambda rows_t, shifts, start, nxt: hist.read_rows(
                    rows_t, shifts, tau, start, nxt))
        # the stage reads of the sums M @ w (`set_reduced`)
        self._reduced_read = None
        self._shift_nodes = self._shift_base = None
        self._reduced = False
        self.t = self.h = self.t_new = 0.0
        self.inside = False
        self.tentative = False
        self.piece_nfev = 0
        self.z_t = None
        self._nodes = None
        self.W_check = None
        # (the check node of a piece built without its check)
        self._check: tuple | None = None

    def set_entry_map(self, Cz):
        """The stored rows as a map of the states (None: computed from the
        core's outputs)."""
        self.Cz = Cz
        self.zidx = _selection(Cz)
        self.zident = self.zidx is not None and Cz.shape[1] == \
            self.zidx.size and np.array_equal(self.zidx,
                                              np.arange(self.zidx.size))

    def set_reduced(self, M) -> bool:
        """Read the stages as the sums ``M @ w`` where asked
        (``stages(c, reduced=True)``), in one compiled pass: whether that
        can be done (compiled stage reads of constant delays, M
        holding each channel once; see `ChannelHistory.reduced_reader`)."""
        self._reduced_read = self.hist.reduced_reader(self.tau, M) \
            if self._direct and not self.neutral else None
        return self._reduced_read is not None

    # -- cursors --------------------------------------------------------
    def cursor_now(self):
        if self.idx is None:
            return None
        if self.hist.shifted != self.dropped:
            self.idx = np.maximum(self.idx - (self.hist.shifted
                                              - self.dropped), 0)
            self.dropped = self.hist.shifted
        return self.idx

    def lookup(self, t, c, h, rows_sorted=False, nxt=None):
        """Delayed values at time(s) t (scalar or (m,)) with local step
        coordinates c; the index time is moved towards the inside of the
        step so that a breakpoint hit up to rounding is read from the side
        the step lies on.  `rows_sorted`: the times t increase (stage
        rows of one step), which allows the cheaper one-piece read; `nxt`
        (compiled reads): receives each channel's piece of the last row."""
        hist, tau = self.hist, self.tau
        if self.nd == 0:
            return np.empty(np.shape(t) + (0,))
        t = np.asarray(t, dtype=float)
        c = np.asarray(c, dtype=float)
        shift = (0.5 - c) * 1e-9 * max(h, 1e-300)
        if self.timing is not None:
            return self._lookup_timed(t, shift)
        start = self.cursor_now()
        if self._direct and t.ndim == 1 and shift.ndim == 1:
            # (rows of times, the sampler's: the stage reads' one call)
            return self._read(np.ascontiguousarray(t), shift, start,
                              self._nxt if nxt is None else nxt)
        if start is not None and (hist.compiled or (t.ndim == 1
                                                    and rows_sorted)):
            rows = hist.read_rows(np.atleast_1d(t), np.atleast_1d(shift),
                                  tau, start, nxt)
            return rows if t.ndim else rows[0]
        s = t[..., None] - tau
        return hist(s, s + shift[..., None], start=start)

    def _lookup_timed(self, t, shift):
        """Delayed values at times t through the channels' timing laws:
        w_k = g_k(t) z_k(s_k(t)), the piece chosen by a binary search at
        the earliest read (read times may jump backwards at events)."""
        hist = self.hist
        tt = np.atleast_1d(t)
        sh = np.broadcast_to(np.atleast_1d(shift), tt.shape)
        S, G = self.timing.read(tt, tt + sh)
        SI = self.timing.index_times(S, sh[:, None])
        start = hist.cursor(SI.min(axis=0))
        if hist.compiled:
            W = hist.read_at(S, SI, self._chans, start)
        else:
            W = hist(S, SI, start=start)
        if G is not None:
            W = W * G
        return W if t.ndim else W[0]

    def read_channels(self, tt, shift, chans):
        """Delayed values of the channels `chans` (k,) at per-channel
        times tt (m, k), the index times moved by `shift` (m, k): the
        kink sub-steps' reads through the timing laws."""
        S, G = self.timing.read_channels(tt, tt + shift, chans)
        SI = self.timing.index_times(S, shift, chans)
        hist = self.hist
        start = hist.cursor(SI.min(axis=0))
        W = hist.read_at(S, SI, chans, start) if hist.compiled else \
            hist(S, SI, start=start, chans=chans)
        return W if G is None else W * G

    def lookup_at(self, t):
        """The delayed values at time t (the current step's start)."""
        return self.lookup(t, 0.0, max(self.h, 1e-300))

    # -- one step -------------------------------------------------------
    def begin(self, t, h, z_t, allow_inside, t_new=None):
        """Start an attempt of the step [t, t_new] (t_new = t + h unless
        given: a step landing on a breakpoint ends on it exactly) from
        channel entries z_t; with `allow_inside`, a step longer than the
        smallest delay reads its own (tentative) piece."""
        self.t, self.h, self.z_t = t, h, z_t
        self.t_new = t + h if t_new is None else t_new
        self.inside = bool(allow_inside and self.nd
                           and h > self.min_tau * (1 + 1e-12))
        self._install_predictor()

    def _install_predictor(self):
        if self.tentative:
            self.hist.retract()
            self.tentative = False
        if self.inside:
            self.hist.append(self.t, self.t_new,
                             self.hist.extrapolated(self.h))
            self.tentative = True

    def restart(self):
        """Back to the predicted piece (a new iteration of the same step)."""
        self._install_predictor()

    def stages(self, c, reduced=False):
        """Delayed values at t + c h for a method's nodes c (the last one
        1); for neutral systems the check nodes' are read along.
        `reduced` (after `set_reduced`): the sums M @ w instead, rows
        (c.size, nv)."""
        t, h = self.t, self.h
        self._reduced = reduced
        if self.neutral:
            cc = np.concatenate([c, CHECK_NODES])
            W = self.lookup(t + cc * h, cc, h, rows_sorted=False,
                            nxt=self.cur_next)
            self.W_check = W[c.size:]
            W = W[:c.size]
        elif self._direct:
            # (lookup's compiled read of sorted rows, without its checks;
            # or of their sums, which `set_reduced` makes only here)
            self._nodes = c
            if c is not self._shift_nodes:
                self._shift_nodes, self._shift_base = c, (0.5 - c) * 1e-9
            read = self._reduced_read if reduced else self._read
            W = read(t + c * h, self._shift_base * max(h, 1e-300),
                     self.cursor_now(), self.cur_next)
        else:
            self._nodes = c
            W = self.lookup(t + c * h, c, h, rows_sorted=True,
                            nxt=self.cur_next)
        # the pieces dropped when cur_next's indices were taken
        self.next_dropped = self.dropped
        return W

    def settle(self, W):
        """Read the stages again (after `piece` installed the current
        iterate) and return (new reads, their change in units of the
        tolerance)."""
        Wn = self.stages(self._nodes, self._reduced)
        scale = self._atol + self._rtol * np.abs(Wn)
        return Wn, self.norm((Wn - W) / scale)

    def piece(self, x, Qh, x_new, yz_new, check=True):
        """(coefficients, scaled check error) of the channel piece of the
        step from x with dense coefficients Qh (nx, 4); installed as the
        tentative piece when the step reads inside itself.  Without
        `check` (a round of an iteration that may not be the last), an
        error still to be checked is None: `check_error` gives it."""
        self.piece_nfev = 0
        Cz = self.Cz
        zerr: float | None = 0.0
        if Cz is not None:
            if self.zident and not self.inside:
                zcoef = (x, Qh)           # written straight into the store
            elif self.zidx is not None:
                zcoef = np.empty((self.zidx.size, 5))
                zcoef[:, 0] = x[self.zidx]
                zcoef[:, 1:] = Qh[self.zidx]
            else:
                Xc = np.empty((x.size, 5))
                Xc[:, 0] = x
                Xc[:, 1:] = Qh
                zcoef = Cz @ Xc
        else:
            zcoef, zerr = self._node_piece(x, Qh, yz_new, check)
        if self.inside:
            self.hist.replace_last(zcoef)
        return zcoef, zerr

    def _node_piece(self, x, Qh, yz_new, check=True):
        """The quartic through z at the nodes (the interior ones from the
        dense states) and its scaled error at the check node (None
        without `check`: z there is computed by `check_error`, if asked;
        none with fixed steps, which do not check)."""
        t, h, ny, zsel = self.t, self.h, self.ny, self.zsel
        zn = np.empty((5, self.hist.nrows))
        z_t, z_end = self.z_t, yz_new[ny:]
        zn[0] = z_t if zsel is None else z_t[zsel]
        zn[4] = z_end if zsel is None else z_end[zsel]
        xm = x[:, None] + Qh.dot(_CHECK_POWERS)
        W_check = self.W_check if self.neutral else None
        w_zero = self.w_zero
        z_check = None
        at_rows = self.at_rows
        if at_rows is not None:
            # a linear core: z at the four nodes in one call
            Z = self._linear_nodes(at_rows, np.ascontiguousarray(xm.T),
                                   W_check)[:, ny:]
            if zsel is not None:
                Z = Z[:, zsel]
            zn[1:4] = Z[:3]
            z_check = Z[3]
        self.piece_nfev = 0 if at_rows is None else 4
        for j, th_j in () if at_rows is not None else _CHECK_LIST[:3]:
            zn[j + 1] = self._z_at(t + th_j * h, xm[:, j],
                                   w_zero if W_check is None else W_check[j])
            self.piece_nfev += 1
        zcoef = zn.T.dot(NODE_TO_COEF)
        self._check = None
        if self.fixed:
            return zcoef, 0.0
        if z_check is None:
            # the check node's state and reads, for `check_error`
            self._check = (xm[:, 3], w_zero if W_check is None else
                           W_check[3], zcoef, zn)
            return zcoef, self.check_error() if check else None
        return zcoef, self._check_norm(zcoef, zn, z_check)

    def _z_at(self, tj, xj, wj):
        """The stored rows of the core's entries at time tj, states xj and
        reads wj."""
        zj = self.out(tj, xj, self.u_of_t(tj), wj)[self.ny:]
        return zj if self.zsel is None else zj[self.zsel]

    def _check_norm(self, zcoef, zn, z_check):
        z_pred = zcoef.dot(_CHECK_MONOMIALS)
        zscale = self._atol + self._rtol * np.maximum.reduce(np.abs(zn))
        return self.norm((z_pred - z_check) / zscale)

    def check_error(self) -> float:
        """The scaled error at the check node of the last piece built
        without its check (`piece(..., check=False)`), its z computed now
        (0 when there is nothing to check)."""
        if self._check is None:
            return 0.0
        xj, wj, zcoef, zn = self._check
        self._check = None
        self.piece_nfev += 1
        return self._check_norm(zcoef, zn, self._z_at(
            self.t + float(CHECK_NODES[3]) * self.h, xj, wj))

    def _linear_nodes(self, at_rows, X, W_check):
        """A linear core's outputs at the check nodes (states X as rows);
        with constant inputs and no reads there (not neutral), the inputs'
        part D @ [u; 0] is the same at every node and every step."""
        const = getattr(self.u_of_t, "constant", None)
        if W_check is None and const is not None:
            if self._du is None:
                self._du = at_rows.D.dot(np.concatenate([const,
                                                         self.w_zero]))
            return at_rows.of_states(X) + self._du
        ts = [self.t + th_j * self.h for j, th_j in _CHECK_LIST]
        W = np.zeros((4, self.nd)) if W_check is None else W_check
        return at_rows(X, _rows(ts, self.u_of_t, W))

    def abandon(self):
        """The attempt is rejected: drop its tentative piece."""
        if self.tentative:
            self.hist.retract()
            self.tentative = False

    def accept(self, t, t_new, zcoef, sub):
        """Store the accepted step's piece."""
        hist = self.hist
        if self.tentative:
            hist.replace_last(zcoef)
            self.tentative = False
        elif self.nd:
            hist.append(t, t_new, zcoef, sub=sub)

    def advance(self, t_new):
        """Move the cursors on to the step end (after the step's outputs
        were read)."""
        if self.use_next:
            # indices of before the append (and of any read since, which
            # may have shifted idx): cursor_now shifts them by the pieces
            # dropped since
            self.idx, self.cur_next = self.cur_next, self.idx
            self.dropped = self.next_dropped
        else:
            idx = self.cursor_now()
            if idx is not None:
                self.idx = self.hist.advance_to(idx, t_new, self.tau)
