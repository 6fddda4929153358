"""The vectorised build path of a `Network`: one `control.nlsys` core
evaluating all nodes at once, with scipy.sparse coupling matrices acting on
the stacked delayed channel values and node outputs, for networks of
thousands of agents.  The per-stage functions (`updfcn`, `outfcn`) do no
per-link or per-node Python work for a shared node model."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import control as ct

from ..core import pcontrol
from ..sim import kernels
from ..core.delaysys import DelaySystem
from ..core.join import name_core_deferred
from .nodes import _NodeGroup

__all__: list[str] = []


def _vectorised_core(net, mode_gains=None, mode_index=None):
    """The `Network` `net` as one vectorised core (see `Network.vectorised`).

    Returns ``(system, info)``, `info` a dict with the channel coupling
    ``Kw``, the direct coupling ``Ky`` and the node ``groups``.  With
    `mode_gains` (a list of link-gain arrays like ``net.link_gains``) and
    `mode_index` (t -> index into it), the coupling switches: the core of
    a `SwitchingNetwork` on the union of its modes' links.

    The steps: the states' layout (`_Layout`), the delay channels
    (`_Channels`), the coupling matrices (`_Coupling`, one set per mode),
    the function and constant leaders (`_FunctionLeaders`), the per-stage
    functions (`_stage_functions`), and the `DelaySystem` around the core
    with what it declares (`_declarations`).
    """
    lay = _Layout(net)
    ch = _Channels(net, lay)
    cp = _Coupling(net, lay, ch)
    mats = cp.matrices(net.link_gains)
    # a switching network: the matrices of each mode (its gains on the
    # union of the modes' links, zero where a mode has no link), chosen by
    # the mode at time t
    modes = None
    if mode_gains is not None:
        modes = ([cp.matrices(Kq) for Kq in mode_gains], mode_index)
    fl = _FunctionLeaders(net, lay)
    updfcn, outfcn, reduced = _stage_functions(lay, ch, mats, modes,
                                               cp.leader_matrix(), fl)
    kw = {} if net.dt is None else {"dt": net.dt}
    # (counts of 0, then the names in one pass: python-control would
    # make up default names for every signal first)
    # (the channels' names deferred: made when asked for)
    core = ct.nlsys(updfcn, outfcn, states=0, inputs=0, outputs=0,
                    name=net.name, **kw)
    name_core_deferred(core, [], net.output_labels, net.state_labels,
                       ch.nch)
    # (the delayed values enter through Kw alone, unless it switches)
    sys = DelaySystem(core, ch.delays_all, **_declarations(net, lay, ch),
                      delayed_input_map=(mats[0], reduced) if modes is None
                      and ch.nch and not net._discrete else None,
                      # linear nodes and no leader systems: the core is
                      # affine (constant or time-function leaders are
                      # inputs), so the linear analyses need no point
                      linear_core=not lay.lsys and mode_gains is None and all(
                          g.kind == "ss" for g in lay.groups))
    Kw, Ky = mats[:2]
    return sys, dict(Kw=Kw, Ky=Ky, groups=lay.groups)


class _Layout:
    """The states of the core: the nodes' (grouped by model, node-major)
    then the system leaders'."""

    def __init__(self, net):
        n = self.n = net.n
        m = self.m = net.m
        nxs = np.full(n, net._models[None].nstates) if None in net._models \
            else np.array([net._node_model(k).nstates for k in range(n)])
        self.offs = offs = np.concatenate([[0], np.cumsum(nxs)])
        self.nxn = nxn = int(offs[-1])
        self.groups = groups = [
            _NodeGroup(mdl, nodes, m, net._vectorised_flag,
                       f"node model '{mdl.name}'")
            for mdl, nodes in net._groups_spec]
        self.single = single = len(groups) == 1
        self.g0 = groups[0] if single else None
        self.nx1 = self.g0.nx if single else None
        self.fast_identity = single and self.g0.kind == "ss" and \
            self.g0.identity_out
        self.sys_leaders = [ls for ls in net._leaders if ls.kind == "sys"]
        self.fn_leaders = [ls for ls in net._leaders if ls.kind != "sys"]
        lead_off, lo = [], nxn
        for ls in self.sys_leaders:
            lead_off.append(slice(lo, lo + ls.sys.nstates))
            lo += ls.sys.nstates
        self.nstates = lo
        self.ly_off = {id(ls): q * m for q, ls in enumerate(self.sys_leaders)}
        self.nly = m * len(self.sys_leaders)
        # leader systems and their bound functions, fetched once
        self.lsys = [(ls.sys, sl) for ls, sl in zip(self.sys_leaders,
                                                    lead_off)]
        self.lrhs = [(pcontrol.rhs_function(s_), sl) for s_, sl in self.lsys]
        self.lout = [(pcontrol.out_function(s_), sl) for s_, sl in self.lsys]
        self.gather = None if single else [
            (g, (offs[g.nodes][None, :] + np.arange(g.nx)[:, None]))
            for g in groups]


class _Channels:
    """The delay channels: one per component of each delayed link, then
    one per component of each delayed system-leader link.

    The delayed links are taken in the order of their receivers (stably:
    link order among one receiver's), not of the links: the channels that
    one node sums are then neighbours, so that `simulate`'s reads of the
    sums Kw @ w of a step's stages (`DelaySystem`'s ``delayed_input_map``,
    `kernels.read_reduced`) walk the channels' delays and cursors forward
    (the history keeps one row per sender, in the senders' order).
    """

    def __init__(self, net, lay):
        m = lay.m
        T = net.link_delays
        cdx = np.arange(m)
        self.dl_links = dl = np.flatnonzero(T > 0)
        order = np.argsort(net.link_dst[dl], kind="stable")
        self.dl = dl = dl[order]
        # the channel number of each component of the delayed links taken
        # in link order (see `_Coupling.matrices`)
        pos = np.empty_like(order)
        pos[order] = np.arange(order.size)
        self.link_channel = (pos[:, None] * m + cdx).reshape(-1)
        self.zl = np.flatnonzero(T == 0)
        # into y_flat
        self.ch_src = (net.link_src[dl][:, None] * m + cdx).reshape(-1)
        ch_delay = np.repeat(T[dl], m)
        nch_links = self.ch_src.size
        lch_src, lch_delay, lch_rows, lch_vals, lch_cols = [], [], [], [], []
        # leader channel coupling entries
        for ls in lay.sys_leaders:
            for f, i in enumerate(ls.followers):
                if ls.delays[f] > 0:
                    base = nch_links + len(lch_src)
                    for c in range(m):
                        lch_src.append(lay.ly_off[id(ls)] + c)
                        lch_delay.append(ls.delays[f])
                    for a in range(m):
                        for c in range(m):
                            lch_rows.append(i * m + a)
                            lch_cols.append(base + c)
                            lch_vals.append(ls.gains[f][a, c])
        self.lch_src = np.array(lch_src, dtype=np.int64)
        self.lch_rows, self.lch_cols, self.lch_vals = \
            lch_rows, lch_cols, lch_vals
        self.nch = nch_links + self.lch_src.size
        delays_all = np.concatenate([ch_delay,
                                     np.asarray(lch_delay, float)])
        if net._discrete:
            delays_all = np.round(delays_all)
        if net.link_timing is not None:
            # timed links: each component of link k reads through its law
            lt = net.link_timing
            delays_all = [lt[k] if lt[k] is not None else float(T[k])
                          for k in dl for _ in range(m)] + \
                [float(v) for v in lch_delay]
        self.delays_all = delays_all


def _cat(parts, dt_):
    return np.concatenate(parts) if parts else np.empty(0, dt_)


class _Coupling:
    """The sparsity pattern of the coupling: Kw (n m, nch) from the
    channels, Ky (n m, n m) from the direct links, the -sum K self terms
    and the leaders' -G terms, Kly from the undelayed system leaders."""

    def __init__(self, net, lay, ch):
        self.n, self.m, self.ch = lay.n, lay.m, ch
        self.src, self.dst = net.link_src, net.link_dst
        cdx = np.arange(lay.m)
        a_i, c_i = np.meshgrid(cdx, cdx, indexing="ij")
        self.a_i, self.c_i = a_i, c_i = a_i.ravel(), c_i.ravel()
        m = lay.m
        extra_r, extra_c, extra_v = [], [], []
        Kly_r, Kly_c, Kly_v = [], [], []
        for ls in net._leaders:
            for f, i in enumerate(ls.followers):
                G = ls.gains[f]
                extra_r.append(i * m + a_i)
                extra_c.append(i * m + c_i)
                extra_v.append(-G[a_i, c_i])
                if ls.kind == "sys" and ls.delays[f] == 0:
                    Kly_r.append(i * m + a_i)
                    Kly_c.append(lay.ly_off[id(ls)] + c_i)
                    Kly_v.append(G[a_i, c_i])
        self.extra = (extra_r, extra_c, extra_v)
        self.Kly = (Kly_r, Kly_c, Kly_v)
        self.nly = lay.nly

    def matrices(self, K):
        """(Kw, Ky, diagonal of Ky or None, whether Kw's values are all 1)
        for link gains K."""
        n, m, ch = self.n, self.m, self.ch
        src, dst, a_i, c_i = self.src, self.dst, self.a_i, self.c_i
        zl = ch.zl
        extra_r, extra_c, extra_v = self.extra
        # Kw built with the delayed links in link order, then its columns
        # renumbered to the channels' (receiver) order without re-sorting
        # them: each row keeps its entries, and so its sums, in link
        # order, and the products are those of a link-ordered Kw to the
        # bit (with scalar nodes the indices come sorted: a receiver's
        # channels are consecutive, in link order)
        dll = ch.dl_links
        rows = (dst[dll][:, None] * m + a_i).reshape(-1)
        cols = (np.arange(dll.size)[:, None] * m + c_i).reshape(-1)
        vals = K[dll][:, a_i, c_i].reshape(-1)
        rows = np.concatenate([rows, np.asarray(ch.lch_rows, np.int64)])
        cols = np.concatenate([cols, np.asarray(ch.lch_cols, np.int64)])
        vals = np.concatenate([vals, np.asarray(ch.lch_vals, float)])
        Kw = sp.csr_matrix((vals, (rows, cols)), shape=(n * m, ch.nch))
        Kw.eliminate_zeros()
        renumber = np.concatenate([ch.link_channel, np.arange(
            ch.link_channel.size, ch.nch)]).astype(Kw.indices.dtype)
        Kw.indices = renumber[Kw.indices]
        Kw.has_sorted_indices = False
        # Ky: direct (zero-delay) links and the -sum K self terms
        r_d = (dst[zl][:, None] * m + a_i).reshape(-1)
        c_d = (src[zl][:, None] * m + c_i).reshape(-1)
        v_d = K[zl][:, a_i, c_i].reshape(-1)
        r_s = (dst[:, None] * m + a_i).reshape(-1)
        c_s = (dst[:, None] * m + c_i).reshape(-1)
        v_s = -K[:, a_i, c_i].reshape(-1)
        Ky = sp.csr_matrix(
            (np.concatenate([v_d, v_s, _cat(extra_v, float)]),
             (np.concatenate([r_d, r_s, _cat(extra_r, np.int64)]),
              np.concatenate([c_d, c_s, _cat(extra_c, np.int64)]))),
            shape=(n * m, n * m))
        Ky.sum_duplicates()
        Ky.eliminate_zeros()
        # Ky is often diagonal (the -sum K self terms, no zero-delay
        # links): then a product with its diagonal
        diag = Ky.diagonal() if Ky.nnz == np.count_nonzero(
            Ky.diagonal()) else None
        return Kw, Ky, diag, kernels.unit_values(Kw)

    def leader_matrix(self):
        """Kly (n m, m * system leaders): the undelayed system leaders'
        outputs into the followers, or None."""
        Kly_r, Kly_c, Kly_v = self.Kly
        if not Kly_v:
            return None
        return sp.csr_matrix((_cat(Kly_v, float), (_cat(Kly_r, np.int64),
                                                   _cat(Kly_c, np.int64))),
                             shape=(self.n * self.m, self.nly))


class _FunctionLeaders:
    """The function and constant leaders: Kl (n m, m * ndistinct delays)
    each, the constants summed into one input."""

    def __init__(self, net, lay):
        n, m = lay.n, lay.m
        cdx = np.arange(m)
        a_i, c_i = np.meshgrid(cdx, cdx, indexing="ij")
        a_i, c_i = a_i.ravel(), c_i.ravel()
        fl = []
        tscale = 1.0 if net.dt in (None, True) else float(net.dt)
        for ls in lay.fn_leaders:
            uniq = np.unique(ls.delays)
            r_, c_, v_ = [], [], []
            for f, i in enumerate(ls.followers):
                u = int(np.searchsorted(uniq, ls.delays[f]))
                r_.append(i * m + a_i)
                c_.append(u * m + c_i)
                v_.append(ls.gains[f][a_i, c_i])
            Kl = sp.csr_matrix((np.concatenate(v_), (np.concatenate(r_),
                                                     np.concatenate(c_))),
                               shape=(n * m, m * uniq.size))
            const = ls.kind == "const"
            cval = Kl @ np.tile(ls.fn(0.0), uniq.size) if const else None
            fl.append((ls.fn, uniq * tscale, Kl, const, cval))
        self.const_sum = sum((c[4] for c in fl if c[3]), np.zeros(n * m))
        #: (fn, delays, Kl) of the leaders that are functions of time
        self.varying = [c[:3] for c in fl if not c[3]]
        self.has_const = bool(fl) and np.any(self.const_sum != 0)


def _stage_functions(lay, ch, mats, modes, Kly, fl):
    """The core's (updfcn, outfcn): closures over the layout's arrays (no
    per-node or per-link Python work for a shared node model)."""
    n, m, nxn, nch = lay.n, lay.m, lay.nxn, ch.nch
    single, g0, nx1 = lay.single, lay.g0, lay.nx1
    fast_identity, gather = lay.fast_identity, lay.gather
    lsys, lrhs, lout = lay.lsys, lay.lrhs, lay.lout
    ch_src, lch_src = ch.ch_src, ch.lch_src
    has_const, const_sum, fl_var = fl.has_const, fl.const_sum, fl.varying
    mode_mats, mode_of = modes if modes is not None else (None, None)

    def node_outputs(t, x):
        """y_flat (n m,) node-major."""
        if single:
            if fast_identity:
                return x[:nxn] if nx1 == m else \
                    x[:nxn].reshape(n, nx1)[:, :m].reshape(-1)
            X = x[:nxn].reshape(n, nx1).T
            return g0.output(t, X).T.reshape(-1)
        Y = np.empty((m, n))
        for g, idx in gather:
            Y[:, g.nodes] = g.output(t, x[idx])
        return Y.T.reshape(-1)

    def leader_outputs(t, x):
        if not lsys:
            return np.empty(0)
        return np.concatenate([h_(t, x[sl], np.empty(0))
                               for h_, sl in lout])

    def coupling(t, x, w, yf, yl, v=None):
        # (v: Kw @ w given, the reduced derivative's input)
        if mode_of is not None:
            Kw, Ky, Ky_diag, unit = mode_mats[mode_of(t)]
        else:
            Kw, Ky, Ky_diag, unit = mats
        if v is not None:
            # (the same sums as Kw @ w followed by the terms in y)
            uc = v + (Ky_diag * yf if Ky_diag is not None else Ky @ yf)
        elif nch:
            # (a diagonal Ky: both products in one compiled pass, where
            # it applies)
            uc = None if Ky_diag is None else \
                kernels.coupling(Kw, Ky_diag, w, yf, unit)
            if uc is None:
                uc = Kw @ w
                if Ky_diag is not None:
                    uc += Ky_diag * yf
                else:
                    uc += Ky @ yf
        else:
            uc = Ky @ yf
        if Kly is not None:
            uc += Kly @ yl
        if has_const:
            uc += const_sum
        for fn, shifts, Kl in fl_var:
            uc += Kl @ np.concatenate([fn(t - s) for s in shifts])
        return uc

    def updfcn(t, x, u, params):
        yf = node_outputs(t, x)
        return derivative(t, x, coupling(t, x, u, yf, leader_outputs(t, x)))

    def reduced(t, x, u, v):
        """The derivative from v = Kw @ w (`delayed_input_map`)."""
        yf = node_outputs(t, x)
        return derivative(t, x, coupling(t, x, None, yf,
                                         leader_outputs(t, x), v))

    def derivative(t, x, uc):
        if single:
            if g0.kind == "ss" and fast_identity and nx1 == m:
                A, B = g0.A, g0.B
                if m == 1:
                    a, b = A[0, 0], B[0, 0]
                    xd = uc if b == 1.0 else b * uc
                    if a != 0.0:
                        xd = xd + a * x[:nxn]
                else:
                    X = x[:nxn].reshape(n, m)
                    xd = (X @ A.T + uc.reshape(n, m) @ B.T).reshape(-1)
            else:
                X = x[:nxn].reshape(n, nx1).T
                U = uc.reshape(n, m).T
                xd = g0.update(t, X, U).T.reshape(-1)
        else:
            xd = np.empty(nxn)
            U = uc.reshape(n, m).T
            for g, idx in gather:
                xd[idx] = g.update(t, x[idx], U[:, g.nodes])
        if lsys:
            parts = [xd] + [f_(t, x[sl], np.empty(0))
                            for f_, sl in lrhs]
            xd = np.concatenate(parts)
        return xd

    def outfcn(t, x, u, params):
        yf = node_outputs(t, x)
        if lch_src.size:
            yl = leader_outputs(t, x)
            return np.concatenate([yf, yf[ch_src], yl[lch_src]])
        return np.concatenate([yf, yf[ch_src]])

    return updfcn, outfcn, reduced


def _declarations(net, lay, ch):
    """What the `DelaySystem` declares of the core: shared entries, the
    entry and state-output maps, the state blocks."""
    n, m, nch, lo = lay.n, lay.m, ch.nch, lay.nstates
    single, nx1, fast_identity = lay.single, lay.nx1, lay.fast_identity
    ch_src, lch_src = ch.ch_src, ch.lch_src
    # channels leaving the same node output carry one signal: one
    # history row per sender (memory / fan-out)
    key = np.concatenate([ch_src, n * m + lch_src]).astype(np.int64)
    _, first, inv = np.unique(key, return_index=True,
                              return_inverse=True)
    # identity node outputs: the entries are states, z = E x, and the
    # channel pieces come straight from the states' dense output
    emap = None
    if single and fast_identity and nx1 == m and lch_src.size == 0 \
            and nch and not net._discrete:
        emap = sp.csr_matrix((np.ones(nch), (np.arange(nch), ch_src)),
                             shape=(nch, lo))
    # and with no zero-delay links and no leader systems the nodes
    # interact only through the delay lines: each node is a block (of the
    # implicit method's Jacobian; with the entry map, a block that may
    # take its own sub-steps at kinks).  LTI nodes are time-invariant,
    # and so are the followers of constant leaders (a constant input);
    # the followers of leaders that are functions of time are not (they
    # step over their kinks)
    blocks = None
    if single and nch and not net._discrete and ch.zl.size == 0 and all(
            ls.kind in ("const", "func") for ls in net._leaders):
        blocks = (np.repeat(np.arange(n), nx1),
                  np.repeat(net.link_dst[ch.dl], m))
        timed = [np.asarray(ls.followers, dtype=np.int64)
                 for ls in net._leaders if ls.kind == "func"]
        if timed:
            blocks += (np.unique(np.concatenate(timed)),)
    # identity node outputs: the outputs are states too
    ymap = None
    if single and fast_identity:
        cols = (np.arange(n)[:, None] * nx1 + np.arange(m)).reshape(-1)
        ymap = sp.csr_matrix((np.ones(n * m), (np.arange(n * m), cols)),
                             shape=(n * m, lo))
    return dict(shared_entries=first[inv.reshape(-1)], entry_map=emap,
                state_output_map=ymap, state_blocks=blocks)
