"""Fast evaluation of a delay-free core: one call for the state derivative
and the outputs, without python-control's per-call checks."""

from __future__ import annotations

import copy
import math

import numpy as np
import control as ct

from ..core import pcontrol

__all__ = ["core_evaluator", "check_sizes"]


# --------------------------------------------------------------------------
# fast evaluation of a delay-free core
# --------------------------------------------------------------------------
#: the derivative of a core without states
_NO_STATES = np.zeros(0)
_NO_STATES.flags.writeable = False
_NDARRAY = np.ndarray
_FLOAT = np.dtype(float)


def core_evaluator(core, params=None):
    """Fast ``(rhs_out, out)`` callables for a python-control core.

    ``rhs_out(t, x, u, w, want_out=True) -> (xdot, yz)`` (yz None when
    not wanted) and ``out(t, x, u, w) -> yz`` with the core's inputs
    ``[u; w]``.  Parameters are merged as
    python-control does (subsystem < interconnection < `params`) and passed
    to the update and output functions directly; a core of another kind is
    deep-copied before its parameters are set.  The user's system is never
    modified.
    """
    if isinstance(core, ct.StateSpace):
        sys = core if not params else None
        if sys is None:
            raise ValueError("params given for a linear system: a StateSpace "
                             "core has no parameters to set")
        A, B, C, D = (np.asarray(M, dtype=float) for M in
                      (core.A, core.B, core.C, core.D))
        # [u; w] written into one array per run (the products make new
        # arrays: nothing keeps it)
        buf = np.empty(B.shape[1])

        def rhs_out(t, x, u, w, want_out=True):
            n = u.size
            buf[:n] = u
            buf[n:] = w
            return A.dot(x) + B.dot(buf), (C.dot(x) + D.dot(buf)) if want_out \
                else None

        def out(t, x, u, w):
            return C.dot(x) + D.dot(np.concatenate([u, w]))
        out.at_rows = _LinearRows(C, D)
        return rhs_out, out

    if type(core) is ct.NonlinearIOSystem:
        # read the functions and merged parameters: no copy, no mutation
        prm = dict(core.params)
        prm.update(params or {})
        rhs, outf = _leaf_functions(core, prm)
        if rhs is None:             # no states: no update to call
            def rhs(t, x, uw):
                return _NO_STATES

        def rhs_out(t, x, u, w, want_out=True):
            uw = np.concatenate([u, w]) if u.size else w
            return rhs(t, x, uw), outf(t, x, uw) if want_out else None

        def out(t, x, u, w):
            return outf(t, x, np.concatenate([u, w]) if u.size else w)
        return rhs_out, out
    if pcontrol.has_interconnection_maps(core) and all(
            type(s) is ct.NonlinearIOSystem or isinstance(s, ct.StateSpace)
            for s in pcontrol.subsystems(core)):
        # python-control's parameter precedence: subsystem < interconnection
        # < call, computed here instead of set on the (user's) subsystems
        prms = []
        for s in pcontrol.subsystems(core):
            local = dict(s.params)
            local.update(core.params)
            local.update(params or {})
            prms.append(local)
        return _interconnected_evaluator(core, prms)
    sys = copy.deepcopy(core)
    pcontrol.update_params(sys, params)
    if pcontrol.has_interconnection_maps(sys):
        return _interconnected_evaluator(sys)
    f, h = pcontrol.rhs_function(sys), pcontrol.out_function(sys)

    def rhs_out(t, x, u, w, want_out=True):
        uw = np.concatenate([u, w])
        return f(t, x, uw), h(t, x, uw) if want_out else None

    def out(t, x, u, w):
        return h(t, x, np.concatenate([u, w]))
    return rhs_out, out


class _LinearRows:
    """The outputs of a linear core at many points in one call: rows r of
    the result equal ``C @ X[r] + D @ UW[r]`` bit for bit (numpy's stacked
    matmul makes the same matrix-vector product for every row as for one
    point), for the states X (m, nx) and the inputs [u; w] UW (m, nu + nd)
    as rows."""

    def __init__(self, C, D):
        self.C, self.D = C, D

    def __call__(self, X, UW):
        return (np.matmul(self.C, X[:, :, None])
                + np.matmul(self.D, UW[:, :, None]))[:, :, 0]

    def of_states(self, X):
        """The rows ``C @ X[r]`` (add ``D @ uw`` for inputs uw that are
        the same at every point)."""
        return np.matmul(self.C, X[:, :, None])[:, :, 0]


def _leaf_functions(s, prm=None):
    """(rhs(t, x, u), out(t, x, u)) of one subsystem, without python-control's
    per-call wrappers where the system's structure allows it; `prm`: the
    parameters to pass (default: the ones python-control set on it)."""
    if isinstance(s, ct.StateSpace):          # incl. LinearICSystem
        A, B, C, D = (np.asarray(M, dtype=float) for M in (s.A, s.B, s.C, s.D))
        if s.nstates == 0:
            return None, (lambda t, x, u: D.dot(u))
        return (lambda t, x, u: A.dot(x) + B.dot(u)), \
            (lambda t, x, u: C.dot(x) + D.dot(u))
    if type(s) is ct.NonlinearIOSystem:
        upd, outf = s.updfcn, s.outfcn
        if prm is None:
            prm = pcontrol.current_params(s)
        ny = s.noutputs

        # (a 1-D float array returned as it is: the same values as its
        # reshaped view, without the two calls)
        def rhs(t, x, u):
            r = upd(t, x, u, prm)
            if type(r) is _NDARRAY and r.dtype is _FLOAT and r.ndim == 1:
                return r
            return np.asarray(r, dtype=float).reshape(-1)
        if outf is None:
            def out(t, x, u):
                return x[:ny]
        else:
            def out(t, x, u):
                r = outf(t, x, u, prm)
                if type(r) is _NDARRAY and r.dtype is _FLOAT and \
                        r.ndim == 1:
                    return r
                return np.asarray(r, dtype=float).reshape(-1)
        return (rhs if s.nstates else None), out
    return (pcontrol.rhs_function(s) if s.nstates else None), \
        pcontrol.out_function(s)


def _interconnected_evaluator(sys, prms=None):
    """Evaluator of a python-control InterconnectedSystem core.

    The static connections resolve to python-control's fixed point: the
    subsystem outputs y and inputs u with u = connect_map @ y + input_map
    @ [u; w] and y = the subsystems' outputs at u.  When the connections
    between output signals have no loop (`_StaticSchedule`), the blocks
    are evaluated once per level of that graph instead of in passes until
    nothing changes; otherwise (an algebraic loop, a non-finite signal) it
    is python-control's iteration (at most nsys + 1 passes), with the
    outputs and the state derivative computed from one resolution.
    """
    maps = pcontrol.interconnection_maps(sys)
    leaves = []
    si = ui = yi = 0
    for k, s in enumerate(maps.syslist):
        rhs, out = _leaf_functions(s, None if prms is None else prms[k])
        leaves.append((rhs, out, slice(si, si + s.nstates),
                       slice(ui, ui + s.ninputs), slice(yi, yi + s.noutputs)))
        si += s.nstates
        ui += s.ninputs
        yi += s.noutputs
    cmap, imap, omap = maps.connect_map, maps.input_map, maps.output_map
    nsub_y = yi
    nx = sys.nstates
    passes = len(leaves) + 1
    sched = _StaticSchedule.build(maps.syslist, leaves, cmap, imap)

    def iterate(t, x, uw):
        ext = imap.dot(uw)
        ulist = ext
        y = np.zeros(nsub_y)
        for _ in range(passes):
            for rhs, out, xs, us, ys in leaves:
                y[ys] = out(t, x[xs], ulist[us])
            new = cmap.dot(y) + ext
            if np.array_equal(new, ulist):
                return ulist, y
            ulist = new
        return _unsettled(t, x, uw, y, ulist)

    def _unsettled(t, x, uw, y, ulist):
        # off the hot path: say why the connections did not settle
        if np.all(np.isfinite(y)) and np.all(np.isfinite(ulist)):
            raise RuntimeError(f"algebraic loop detected in '{sys.name}': "
                               "the static connections do not settle")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(uw))):
            return ulist, y        # a step that blew up: the integrator
        # resolve again, stopping at the first block whose output is not
        # finite while its inputs are
        ext = imap @ uw
        ulist, y = ext, np.zeros(nsub_y)
        for _ in range(passes):
            for (rhs, out, xs, us, ys), s in zip(leaves, maps.syslist):
                if np.all(np.isfinite(ulist[us])):
                    yk = out(t, x[xs], ulist[us])
                    if not np.all(np.isfinite(yk)):
                        raise ValueError(
                            f"the output function of block '{s.name}' in "
                            f"'{sys.name}' returned a non-finite value at "
                            f"t = {t:.6g} with finite states and inputs")
                    y[ys] = yk
            ulist = cmap @ y + ext
        raise ValueError(f"a non-finite signal in '{sys.name}' at t = "
                         f"{t:.6g} with finite states and inputs")

    def iterated(t, x, uw):
        return iterate(t, x, uw) + (None,)
    # resolve(t, x, uw) -> (u, y, [y; u] or None)
    resolve = iterated if sched is None else sched.resolver(
        imap, cmap, nsub_y, iterated)
    states = [(rhs, xs, us) for rhs, out, xs, us, ys in leaves
              if rhs is not None]

    # an output map of picks (one 1 per row): [y; u] read at them when
    # the resolution gave it (finite, so 1 * v plus zeros is v, up to the
    # sign of a zero)
    opick = _picks(omap)

    def outputs(ulist, y, yu):
        # (the arguments in the order resolve returns them)
        if yu is None:
            return omap.dot(np.concatenate([y, ulist]))
        return yu[opick] if opick is not None else omap.dot(yu)

    # one block holds every state: its derivative is the core's
    whole = len(states) == 1 and states[0][1] == slice(0, nx)

    def rhs_out(t, x, u, w, want_out=True):
        uw = np.concatenate([u, w]) if u.size else w
        ulist, y, yu = resolve(t, x, uw)
        if whole:
            rhs, xs, us = states[0]
            xdot = rhs(t, x, ulist[us])
        else:
            xdot = np.empty(nx)
            for rhs, xs, us in states:
                xdot[xs] = rhs(t, x[xs], ulist[us])
        if not want_out:
            return xdot, None
        return xdot, outputs(ulist, y, yu)

    def out(t, x, u, w):
        return outputs(*resolve(t, x, np.concatenate([u, w]) if u.size
                                else w))
    return rhs_out, out


def _picks(M, zero_rows=False):
    """The column each row of the matrix M picks, when every row is one 1
    and zeros, else None.  With `zero_rows`, rows of zeros are allowed too
    (given as -1) provided that every column is picked by some row."""
    M = np.asarray(M)
    if M.ndim != 2:
        return None
    nz = M != 0
    count = nz.sum(axis=1)
    if np.any(count > 1) or np.any(M[nz] != 1.0) or (
            np.any(count == 0) and not zero_rows):
        return None
    if zero_rows and not np.all(nz.any(axis=0)):
        return None
    return np.where(count == 1, nz.argmax(axis=1), -1).astype(np.intp)


class _StaticSchedule:
    """The order in which the blocks of an interconnection give their
    outputs, when the connections between output signals have no loop.

    An output signal's level is 0 when it depends on no other block's
    output (a state output, an external input passed on), else one more
    than the highest level it depends on: through the connect map to the
    inputs of its block, and from those through the block (every input of
    a nonlinear block with an output function, the non-zero entries of a
    state-space block's D).  Evaluating the blocks level by level, the
    inputs recomputed as ``connect_map @ y + input_map @ uw`` after each,
    gives every output from inputs that are final, so the result is
    python-control's fixed point itself (its products are the same, with
    the same non-zero terms; only the sign of a zero sum can differ), with
    each block evaluated once per level of its outputs instead of in
    every pass.  Static blocks whose D selects one input per output (the
    delay blocks' passages) are read as copies of those inputs.
    """

    def __init__(self, steps, wiring=None):
        #: per level: (blocks to evaluate, output columns copied, the input
        #: rows copied into them)
        self.steps = steps
        #: `_Wiring`, when every connection is a plain wire
        self.wiring = wiring

    @classmethod
    def build(cls, syslist, leaves, cmap, imap=None):
        """The schedule, or None (a loop among the output signals, or a
        block of another kind)."""
        ny = cmap.shape[1]
        src = [None] * ny           # output col -> input rows it reads
        copy_of = {}                # output col -> the input row it copies
        for s, (rhs, out, xs, us, ys) in zip(syslist, leaves):
            rows = np.arange(us.start, us.stop)
            if isinstance(s, ct.StateSpace):
                D = np.asarray(s.D, dtype=float)
                for j in range(s.noutputs):
                    nz = np.flatnonzero(D[j])
                    src[ys.start + j] = rows[nz]
                    if s.nstates == 0 and nz.size == 1 and D[j, nz[0]] == 1.0:
                        copy_of[ys.start + j] = int(rows[nz[0]])
            elif type(s) is ct.NonlinearIOSystem:
                dep = rows if s.outfcn is not None else rows[:0]
                for j in range(ys.start, ys.stop):
                    src[j] = dep
            else:
                return None
        feeds = [np.flatnonzero(cmap[r]) for r in range(cmap.shape[0])]
        level = _levels(src, feeds)
        if level is None:
            return None
        steps = []
        for lev in range(max(level, default=-1) + 1):
            cols = [j for j in range(ny) if level[j] == lev]
            blocks = sorted({k for k, (*_, ys) in enumerate(leaves)
                             for j in cols if ys.start <= j < ys.stop
                             and j not in copy_of})
            copied = [j for j in cols if j in copy_of]
            steps.append(([leaves[k] for k in blocks],
                          np.array(copied, dtype=np.intp),
                          np.array([copy_of[j] for j in copied],
                                   dtype=np.intp)))
        wiring = None if imap is None else _Wiring.build(
            cmap, imap, leaves, copy_of, level)
        return cls(steps, wiring)

    def resolver(self, imap, cmap, ny, fallback):
        """resolve(t, x, uw) -> (u, y), the fixed point; `fallback` (the
        iteration) when an output is not finite, so that its messages
        are python-control's."""
        if self.wiring is not None:
            return self.wiring.resolver(imap, fallback)
        steps = [(blocks, cols if cols.size else None, rows)
                 for blocks, cols, rows in self.steps]
        isfinite = math.isfinite

        def resolve(t, x, uw):
            ext = imap.dot(uw)
            ulist = ext
            y = np.zeros(ny)
            for blocks, cols, rows in steps:
                for rhs, out, xs, us, ys in blocks:
                    y[ys] = out(t, x[xs], ulist[us])
                if cols is not None:
                    y[cols] = ulist[rows]
                ulist = cmap.dot(y) + ext
            if not isfinite(y.dot(y)):
                # (or an overflow of the square: the iteration is exact)
                return fallback(t, x, uw)
            return ulist, y, None
        return resolve


class _Wiring:
    """An interconnection whose every connection is a plain wire: each
    subsystem input is one subsystem output (connect map entry 1, no
    external input on that row) or external inputs only (no connect map
    entry); the delay blocks' passages are copies.

    Then every signal is one of the primary ones (an external input's row
    of ``input_map @ uw``, or an output of a block that is not a copy),
    and python-control's fixed point holds it exactly (``1 * v`` plus
    zeros, up to the sign of a zero): the blocks read their inputs from
    the primaries, in the order of the levels, and the copies and wired
    inputs are filled from them at the end.  One array holds [y; u].
    """

    def __init__(self, ncols, plan, targets, sources):
        self.ncols = ncols
        self.plan = plan            # (out, xs, ys, input indices) in order
        self.targets, self.sources = targets, sources

    @classmethod
    def build(cls, cmap, imap, leaves, copy_of, level):
        nrows, ncols = cmap.shape
        row = {}                    # input row -> the output col it is
        for r in range(nrows):
            nz = np.flatnonzero(cmap[r])
            if nz.size == 1 and cmap[r, nz[0]] == 1.0 and \
                    not np.any(imap[r]):
                row[r] = int(nz[0])
            elif nz.size:
                return None

        def primary_row(r):
            for _ in range(nrows + 1):
                if r not in row:
                    return ncols + r    # [y; u] index of an external row
                j = row[r]
                if j not in copy_of:
                    return j
                r = copy_of[j]
            return None                 # (copies in a loop: no levels)
        prim = {r: primary_row(r) for r in range(nrows)}
        if any(v is None for v in prim.values()):
            return None
        plan = []
        for k, (rhs, out, xs, us, ys) in enumerate(leaves):
            idx = np.array([prim[r] for r in range(us.start, us.stop)],
                           dtype=np.intp)
            for lev in sorted({level[j] for j in range(ys.start, ys.stop)
                               if j not in copy_of}):
                plan.append((lev, k, (out, xs, ys, idx)))
        plan.sort(key=lambda e: (e[0], e[1]))
        targets = sorted(copy_of) + [ncols + r for r in sorted(row)]
        sources = [prim[copy_of[j]] for j in sorted(copy_of)] + \
            [prim[r] for r in sorted(row)]
        return cls(ncols, [e[2] for e in plan],
                   np.array(targets, dtype=np.intp),
                   np.array(sources, dtype=np.intp))

    def resolver(self, imap, fallback):
        ncols, plan = self.ncols, self.plan
        n = ncols + imap.shape[0]
        targets, sources = self.targets, self.sources
        copies = targets.size > 0
        isfinite = math.isfinite

        # an input map of picks (every input used: a non-finite one shows
        # in v): the external rows read from uw (1 * uw plus zeros is uw,
        # up to the sign of a zero)
        picks = _picks(imap, zero_rows=True)
        prow = pcol = picks
        if picks is not None:
            prow = ncols + np.flatnonzero(picks >= 0)
            pcol = picks[picks >= 0]

        # v . 0 is 0 for finite v and NaN otherwise, without overflowing
        # as v . v does for |v| > 1e154 (a RuntimeWarning)
        nought = np.zeros(n)

        def resolve(t, x, uw):
            v = np.zeros(n)
            if picks is None:
                v[ncols:] = imap.dot(uw)
            else:
                v[prow] = uw[pcol]
            for out, xs, ys, idx in plan:
                v[ys] = out(t, x[xs], v[idx])
            if copies:
                v[targets] = v[sources]
            if not isfinite(v.dot(nought)):
                return fallback(t, x, uw)
            return v[ncols:], v[:ncols], v
        return resolve


def _levels(src, feeds):
    """Level of each output signal (see `_StaticSchedule`), None when the
    signals depend on each other in a loop."""
    n = len(src)
    level = [-1] * n
    state = [0] * n                 # 0 new, 1 on the path, 2 done
    for j0 in range(n):
        if state[j0]:
            continue
        stack = [(j0, iter(c for r in src[j0] for c in feeds[r]))]
        state[j0] = 1
        while stack:
            j, it = stack[-1]
            c = next(it, None)
            if c is None:
                stack.pop()
                state[j] = 2
                deps = [level[c] for r in src[j] for c in feeds[r]]
                level[j] = 1 + max(deps) if deps else 0
            elif state[c] == 1:
                return None
            elif state[c] == 0:
                state[c] = 1
                stack.append((c, iter(cc for r in src[c]
                                      for cc in feeds[r])))
    return level


def check_sizes(core, rhs_out, t, x, u, w):
    """Evaluate the core once at (t, x, u, w) and check the sizes of what
    the user's update and output functions return; a wrong size is a
    ValueError naming the block and the function (numpy would say only
    "could not broadcast", or nothing at all)."""
    try:
        xdot, yz = rhs_out(t, x, u, w)
    except ValueError as err:
        _blame(core, t, x)
        raise err
    for what, got, want in (("update", np.size(xdot), core.nstates),
                            ("output", np.size(yz), core.noutputs)):
        if got != want:
            _blame(core, t, x)
            unit = "states" if what == "update" else "outputs"
            raise ValueError(f"the {what} function of '{core.name}' "
                             f"returned {got} values at t = {t:.6g}; it "
                             f"has {want} {unit}")
    return xdot, yz


def _blame(core, t, x):
    """Find the block of `core` whose function returns the wrong number of
    values (evaluated at its states and zero inputs) and raise naming it."""
    blocks = pcontrol.subsystems(core) if isinstance(
        core, ct.InterconnectedSystem) and pcontrol.subsystems(core) \
        is not None else [core]
    offsets = pcontrol.state_offsets(core)
    for s, x0 in zip(blocks, offsets):
        if type(s) is not ct.NonlinearIOSystem:
            continue
        xs, us = x[x0:x0 + s.nstates], np.zeros(s.ninputs)
        prm = dict(s.params)
        for what, fn, want, unit in (("update", s.updfcn, s.nstates, "states"),
                                     ("output", s.outfcn, s.noutputs,
                                      "outputs")):
            if fn is None or (what == "update" and not s.nstates):
                continue
            try:
                got = np.size(fn(t, xs, us, prm))
            except Exception:
                continue            # not a size error: let the call say it
            if got != want:
                raise ValueError(f"the {what} function of block '{s.name}' "
                                 f"returned {got} values at t = {t:.6g}; "
                                 f"it has {want} {unit}")
