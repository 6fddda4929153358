"""The block-diagram build path of a `Network`: python-control blocks (one
per node, one static coupling block per node, one `delay` block per
delayed link, a source block or system per leader) joined by
`wavecontrol.interconnect`.  Readable, for small networks."""

from __future__ import annotations

import numpy as np
import control as ct

from ..core.delaysys import DelaySystem
from ..core.delayblock import delay
from ..core.connect import interconnect
from .nodes import _wrap_nlsys

__all__: list[str] = []


def _block_diagram(net) -> DelaySystem:
    """The `Network` `net` as blocks joined by `interconnect` (see
    `Network.block_diagram`); reads its validated links, gains, delays,
    node models and leaders."""
    n, m = net.n, net.m
    dtkw = {} if net.dt is None else {"dt": net.dt}
    sysl: list = []
    for k in range(n):
        sysl.append(_wrap_nlsys(net._node_model(k), net._sys_name(k),
                                net.dt if net._discrete else 0,
                                [f"u[{c}]" for c in range(m)],
                                [f"y[{c}]" for c in range(m)]))
    lead_pos = {}
    for q, ls in enumerate(net._leaders):
        if ls.kind == "sys":
            lead_pos[q] = len(sysl)
            sysl.append(_wrap_nlsys(ls.sys, ls.name,
                                    net.dt if net._discrete else 0,
                                    [], [f"y[{c}]" for c in range(m)]))
    conns: list[list] = []              # [receiver, sender] pairs
    # incoming terms per receiver: list of (source spec list, gain)
    terms: list[list] = [[] for _ in range(n)]
    lab = net._labels
    for k in range(net.nlinks):
        j, i = int(net.link_src[k]), int(net.link_dst[k])
        T = float(net.link_delays[k]) if net.link_timing is None or \
            net.link_timing[k] is None else net.link_timing[k]
        _add_term(sysl, conns, terms[i], j, T,
                  net.link_gains[k], f"d{lab[j]}_{lab[i]}", m, dtkw)
    for q, ls in enumerate(net._leaders):
        if ls.kind == "sys":
            p0 = lead_pos[q]
            for f, i in enumerate(ls.followers):
                _add_term(sysl, conns, terms[i], p0, float(ls.delays[f]),
                          ls.gains[f], f"d{ls.name}_{lab[i]}", m, dtkw)
        else:
            uniq = np.unique(ls.delays)
            fn = ls.fn
            shifts = uniq * (1.0 if net.dt in (None, True) else
                             float(net.dt))

            def src_out(t, x, u, p, fn=fn, shifts=shifts):
                return np.concatenate([fn(t - s) for s in shifts])
            pos = len(sysl)
            sysl.append(ct.nlsys(None, src_out, inputs=0,
                                 outputs=m * uniq.size,
                                 name=f"{ls.name}src", **dtkw))
            for f, i in enumerate(ls.followers):
                u = int(np.searchsorted(uniq, ls.delays[f]))
                terms[i].append(([(pos, u * m + c) for c in range(m)],
                                 ls.gains[f]))
    # coupling blocks
    for i in range(n):
        tl = terms[i]
        ni = len(tl)
        D = np.zeros((m, m * (ni + 1)))
        Ksum = np.zeros((m, m))
        for r, (_, K) in enumerate(tl):
            D[:, r * m:(r + 1) * m] = K
            Ksum += K
        D[:, ni * m:] = -Ksum
        cblk = ct.ss(np.zeros((0, 0)), np.zeros((0, D.shape[1])),
                     np.zeros((m, 0)), D, name=f"c{lab[i]}",
                     inputs=D.shape[1], outputs=m, **dtkw)
        pos = len(sysl)
        sysl.append(cblk)
        for r, (specs, _) in enumerate(tl):
            for c in range(m):
                conns.append([(pos, r * m + c), specs[c]])
        for c in range(m):
            conns.append([(pos, ni * m + c), (i, c)])
            conns.append([(i, c), (pos, c)])
    outlist = [(k, c) for k in range(n) for c in range(m)]
    sys = interconnect(sysl, connections=conns, inplist=[],
                       outlist=outlist, outputs=net.output_labels,
                       name=net.name, warn_duplicate=False)
    if not isinstance(sys.core, ct.StateSpace) and all(
            isinstance(net._node_model(k), ct.StateSpace)
            for k in range(n)) and all(ls.kind != "sys"
                                       for ls in net._leaders):
        # linear nodes, leaders as signal sources: an affine core, which
        # the linear analyses linearise without an operating point
        sys = DelaySystem(sys.core, sys.channel_delays, linear_core=True)
    return sys


def _add_term(sysl, conns, terms_i, sender, T, K, name, m, dtkw):
    """Add to `terms_i` (a receiver's incoming terms) the signal of block
    `sender` with gain K: through a new delay block `name` when T > 0,
    else directly."""
    if not isinstance(T, float) or T > 0:
        pos = len(sysl)
        sysl.append(delay(T, inputs=m, name=name, **dtkw))
        for c in range(m):
            conns.append([(pos, c), (sender, c)])
        sender = pos
    terms_i.append(([(sender, c) for c in range(m)], K))
