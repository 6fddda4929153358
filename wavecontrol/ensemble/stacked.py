"""The members of an ensemble stacked into one delayed system: one core
evaluating every member at once, the members' channels concatenated.

Layout of the stacked core (members in order, each block member-major):
states ``[x_0; x_1; ...]``; inputs ``[u; w_0; w_1; ...]`` with the
external inputs ``u`` *shared* by every member (one diagram, one input
signal); outputs ``[y_0; y_1; ...; z_0; z_1; ...]``.

Three ways to evaluate it, chosen per ensemble:

- ``'linear'``: every member's core is linear (a `control.StateSpace`, or
  declared ``linear_core``, or linearised with ``linear=True``): one
  block-diagonal scipy.sparse matrix ``[A B; C D]`` over ``[x; u; w]``,
  one sparse product per evaluation;
- ``'vectorised'``: the members are one `control.nlsys` model (the same
  update and output functions) with different parameters, and the
  functions broadcast: one call on states of shape (nstates, N), inputs
  (ninputs, N) and each parameter an array of N values;
- ``'loop'``: anything else: each member's core evaluated in turn, in one
  loop per evaluation (the history, breakpoints and step control are
  still shared).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import control as ct

from ..core.checks import set_labels
from ..core.delaysys import DelaySystem
from ..core.join import CHANNEL_IN, CHANNEL_OUT, _channel_labels
from ..sim.evaluator import core_evaluator
from .laws import merge_laws

__all__: list[str] = []


class StackedSystem(DelaySystem):
    """A `DelaySystem` made of independent parts (the members of an
    ensemble): ``channel_parts[k]`` is the member of channel k.  `simulate`
    lands on the union of the members' own breakpoint schedules (a jump
    travels within its member only), not on sums of delays of different
    members."""

    def __init__(self, core, delays, parts, **kw):
        super().__init__(core, delays, **kw)
        parts = np.asarray(parts, dtype=np.int64)
        parts.setflags(write=False)
        self._parts = parts

    @property
    def channel_parts(self) -> np.ndarray:
        """The member of each channel (read-only)."""
        return self._parts


class Layout:
    """Offsets of each member's states, outputs and channels in the stack."""

    def __init__(self, members):
        self.n = len(members)
        m0 = members[0]
        self.nu, self.ny = m0.ninputs, m0.noutputs
        self.nx = np.array([m.nstates for m in members], dtype=np.int64)
        self.nd = np.array([m.nchannels for m in members], dtype=np.int64)
        self.xo = np.concatenate([[0], np.cumsum(self.nx)])
        self.do = np.concatenate([[0], np.cumsum(self.nd)])
        self.nstates = int(self.xo[-1])
        self.nchannels = int(self.do[-1])

    def states(self, i):
        return slice(int(self.xo[i]), int(self.xo[i + 1]))

    def channels(self, i):
        return slice(int(self.do[i]), int(self.do[i + 1]))

    def outputs(self, i):
        return slice(i * self.ny, (i + 1) * self.ny)


#: stacks with at most this many rows (states and outputs) are evaluated
#: with dense matrices
DENSE_ROWS = 600


def _blocks(mat_list):
    return sp.block_diag(mat_list, format="csr") if mat_list else \
        sp.csr_matrix((0, 0))


def linear_parts(members, mats):
    """The stacked [A B; C D] (sparse) from each member's (A, B, C, D) in
    its own partition [u; w] -> [y; z]."""
    lay = Layout(members)
    nu, ny = lay.nu, lay.ny
    A, Bu, Bw, Cy, Cz, Dyu, Dyw, Dzu, Dzw = ([] for _ in range(9))
    for (a, b, c, d) in mats:
        A.append(sp.csr_matrix(a))
        Bu.append(sp.csr_matrix(b[:, :nu]))
        Bw.append(sp.csr_matrix(b[:, nu:]))
        Cy.append(sp.csr_matrix(c[:ny]))
        Cz.append(sp.csr_matrix(c[ny:]))
        Dyu.append(sp.csr_matrix(d[:ny, :nu]))
        Dyw.append(sp.csr_matrix(d[:ny, nu:]))
        Dzu.append(sp.csr_matrix(d[ny:, :nu]))
        Dzw.append(sp.csr_matrix(d[ny:, nu:]))
    vs = [sp.vstack(Bu), sp.vstack(Dyu), sp.vstack(Dzu)] if nu else None
    top = [_blocks(A)] + ([vs[0]] if nu else []) + [_blocks(Bw)]
    mid = [_blocks(Cy)] + ([vs[1]] if nu else []) + [_blocks(Dyw)]
    bot = [_blocks(Cz)] + ([vs[2]] if nu else []) + [_blocks(Dzw)]
    AB = sp.hstack(top, format="csr")
    CD = sp.vstack([sp.hstack(mid), sp.hstack(bot)], format="csr")
    if AB.shape[0] + CD.shape[0] <= DENSE_ROWS:
        # small stacks: a dense product costs less than scipy's dispatch
        AB, CD = AB.toarray(), CD.toarray()
    return lay, AB, CD


def _linear_functions(AB, CD):
    def updfcn(t, x, u, params):
        return AB @ np.concatenate([x, u])

    def outfcn(t, x, u, params):
        return CD @ np.concatenate([x, u])
    return updfcn, outfcn


def _loop_functions(members, lay):
    """Each member's core evaluated in turn (fast evaluators, no copies)."""
    evals = [core_evaluator(m.core) for m in members]
    nu, ny, n = lay.nu, lay.ny, lay.n
    xs = [lay.states(i) for i in range(n)]
    ws = [slice(nu + int(lay.do[i]), nu + int(lay.do[i + 1]))
          for i in range(n)]
    zo = [slice(n * ny + int(lay.do[i]), n * ny + int(lay.do[i + 1]))
          for i in range(n)]
    nout = n * ny + lay.nchannels

    def updfcn(t, x, uw, params):
        xd = np.empty(lay.nstates)
        u = uw[:nu]
        for (ro, _), sx, sw in zip(evals, xs, ws):
            if sx.stop > sx.start:
                xd[sx] = ro(t, x[sx], u, uw[sw], want_out=False)[0]
        return xd

    def outfcn(t, x, uw, params):
        yz = np.empty(nout)
        u = uw[:nu]
        for i, ((_, of), sx, sw) in enumerate(zip(evals, xs, ws)):
            v = of(t, x[sx], u, uw[sw])
            yz[i * ny:(i + 1) * ny] = v[:ny]
            yz[zo[i]] = v[ny:]
        return yz
    return updfcn, outfcn


class Broadcast:
    """One `control.nlsys` model over all members at once: the functions
    called on (nstates, N) states, (ninputs, N) inputs and parameters of N
    values each (see `check`)."""

    def __init__(self, members):
        cores = [m.core for m in members]
        c0 = cores[0]
        self.f, self.h = c0.updfcn, c0.outfcn
        self.n = len(cores)
        self.nx, self.nd = c0.nstates, members[0].nchannels
        self.nu, self.ny = members[0].ninputs, members[0].noutputs
        keys = sorted(c0.params)
        self.params = {k: np.array([float(c.params[k]) for c in cores])
                       for k in keys}
        self.single = [dict(c.params) for c in cores]

    def stacked(self, t, X, UW):
        """(F (nx, N), H (ny + nd, N)) of the members at once."""
        F = np.asarray(self.f(t, X, UW, self.params), dtype=float) \
            if self.nx else np.zeros((0, self.n))
        H = X[:self.ny + self.nd] if self.h is None else np.asarray(
            self.h(t, X, UW, self.params), dtype=float)
        return F.reshape(self.nx, self.n), H.reshape(-1, self.n)

    def check(self):
        """'' when the stacked call equals the per-member calls at random
        points (1e-12), else why not."""
        rng = np.random.default_rng(2026)
        X = rng.standard_normal((self.nx, self.n))
        UW = rng.standard_normal((self.nu + self.nd, self.n))
        t = float(rng.uniform(0.1, 1.0))
        try:
            F, H = self.stacked(t, X, UW)
            Fr = np.column_stack([np.asarray(self.f(
                t, X[:, i], UW[:, i], self.single[i]), float).reshape(-1)
                for i in range(self.n)]) if self.nx else F
            Hr = np.column_stack([X[:self.ny + self.nd, i] if self.h is None
                                  else np.asarray(self.h(
                                      t, X[:, i], UW[:, i], self.single[i]),
                                      float).reshape(-1)
                                  for i in range(self.n)])
        except Exception as exc:        # any failure: it does not broadcast
            return f"{type(exc).__name__}: {exc}"
        if F.shape != Fr.shape or H.shape != Hr.shape:
            return "the stacked call returns arrays of the wrong shape"
        if not (np.allclose(F, Fr, rtol=1e-12, atol=1e-14)
                and np.allclose(H, Hr, rtol=1e-12, atol=1e-14)):
            return "the stacked call differs from the per-member calls"
        return ""


def _vectorised_functions(bc, lay):
    n, nu, ny, nd, nx = lay.n, lay.nu, lay.ny, bc.nd, bc.nx

    def split(x, uw):
        X = x.reshape(n, nx).T
        W = uw[nu:].reshape(n, nd).T
        U = np.repeat(uw[:nu, None], n, axis=1)
        return X, np.vstack([U, W])

    def updfcn(t, x, uw, params):
        X, UW = split(x, uw)
        return bc.stacked(t, X, UW)[0].T.reshape(-1)

    def outfcn(t, x, uw, params):
        X, UW = split(x, uw)
        H = bc.stacked(t, X, UW)[1]
        return np.concatenate([H[:ny].T.reshape(-1), H[ny:].T.reshape(-1)])
    return updfcn, outfcn


def stack(members, kind, mats=None, broadcast=None, name="ensemble"):
    """The `StackedSystem` of `members` evaluated the `kind` way
    ('linear' with each member's (A, B, C, D) in `mats`, 'vectorised' with
    a checked `Broadcast`, or 'loop')."""
    if kind == "linear":
        lay, AB, CD = linear_parts(members, mats)
        updfcn, outfcn = _linear_functions(AB, CD)
    else:
        lay = Layout(members)
        updfcn, outfcn = (_vectorised_functions(broadcast, lay)
                          if kind == "vectorised"
                          else _loop_functions(members, lay))
    n, nd = lay.n, lay.nchannels
    dt = members[0].dt
    core = ct.nlsys(updfcn, outfcn, states=0, inputs=0, outputs=0,
                    name=name, **({} if dt in (0, None) else {"dt": dt}))
    m0 = members[0]
    ylab = [f"{lab}[{i}]" for i in range(n) for lab in m0.output_labels]
    xlab = [f"m{i}_{lab}" for i, m in enumerate(members)
            for lab in m.state_labels]
    set_labels(core, list(m0.input_labels) + _channel_labels(CHANNEL_IN, nd),
               ylab + _channel_labels(CHANNEL_OUT, nd), xlab)
    delays = merge_laws([d for m in members for d in m.channel_delays])
    parts = np.repeat(np.arange(n), lay.nd)
    return StackedSystem(core, delays, parts, linear_core=kind == "linear"), \
        lay
