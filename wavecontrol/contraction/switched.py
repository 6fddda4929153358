"""What the theorems say about a network that switches.

The paper's Theorems 2-5 are for one graph with constant delays.  For a
`SwitchingNetwork` the certificate lists each mode's own certificate and
the joint connectivity of the modes, and certifies agreement only where a
result covers switching:

- every mode delay-free and meeting Theorem 2 (symmetric gains, connected,
  the paper's integrator agents): each mode is contracting towards the
  agreement subspace in the same metric (the identity on its orthogonal
  complement, with rate at least the least algebraic connectivity of the
  modes), and contraction in a common metric is kept under arbitrary
  switching; symmetric gains keep the average, so the nodes agree on it;
- with delays, no result of the paper applies: adding a link adds the
  energy its line holds to the network's Lyapunov-Krasovskii function, so
  the per-mode decrease does not chain across switches.  Each mode's
  verdict and joint connectivity are reported; agreement is simulated.
"""

from __future__ import annotations

import numpy as np

from ..networks.network import Network
from ..networks.structure import check_connected
from .certificate import Certificate, Condition

__all__ = ["certify_switching"]


def _algebraic_connectivity(net) -> float:
    """lambda_2 of the symmetric Laplacian of a scalar-gain network."""
    n = net.n
    Lap = np.zeros((n, n))
    for s, d, K in zip(net.link_src, net.link_dst, net.link_gains):
        k = float(np.min(np.linalg.eigvalsh(0.5 * (K + K.T))))
        Lap[d, s] -= k
        Lap[d, d] += k
    Lap = 0.5 * (Lap + Lap.T)
    ev = np.sort(np.linalg.eigvalsh(Lap))
    return float(ev[1]) if n > 1 else 0.0


def certify_switching(sw, mode_certs):
    """The `Certificate` of a `SwitchingNetwork` `sw`, from its modes'
    certificates `mode_certs` (see module notes)."""
    subject = (f"SwitchingNetwork {sw.name!r} ({sw.n} nodes, "
               f"{len(sw.modes)} modes, "
               f"{sw.schedule.switch_times.size} switches)")
    conds = []
    for q, c in enumerate(mode_certs):
        verdict = (f"{c.theorem} certifies it" if c.holds else
                   "not certified" if c.theorem is None else
                   f"{c.theorem} fails")
        conds.append(Condition(f"mode {q}: {verdict}", bool(c.holds),
                               str(c), False, c))
    edges = [(a, b) for a, b in sw.links]
    union = Network(edges, directed=True, nodes=sw.nodes, m=sw.m)
    jc = check_connected(union)
    conds.append(Condition("joint connectivity (the union of the modes' "
                           "graphs is connected)", bool(jc.holds),
                           jc.detail, False, jc))
    delay_free = not sw.delayed and all(
        not np.any(q.link_delays > 0) and q.link_timing is None
        for q in sw.modes)
    thm2 = all(c.holds and str(c.theorem).startswith("Theorem 2")
               for c in mode_certs)
    notes = ["the modes' theorems are for a fixed graph: each one holds "
             "between switches for its own graph"]
    if delay_free and thm2:
        lam = min(_algebraic_connectivity(q) for q in sw.modes)
        conds.append(Condition(
            "common metric: every mode contracting towards agreement in the "
            "identity metric", lam > 0,
            f"least algebraic connectivity over the modes {lam:.6g} (the "
            "common contraction rate)", False, lam))
        guarantee = (f"agreement on the average of the initial states "
                     f"under any switching, |x - mean| decaying at least "
                     f"as exp(-{lam:.4g} t)")
        return Certificate(subject, "Theorem 2 in a common metric (delay-"
                           "free modes, arbitrary switching)", lam > 0,
                           conds, guarantee, notes)
    why = ("links with delays switch: the paper's theorems do not chain "
           "across switches (adding a link adds the energy its delay line "
           "holds)" if not delay_free else
           "some mode does not meet Theorem 2, so there is no common metric")
    notes.append(f"no theorem of the paper applies to the switching: {why}; "
                 "agreement is to be simulated (SwitchingNetwork.simulate, "
                 "wavecontrol.agreement)" + (
                     "" if jc.holds else "; and the modes are not even "
                     "jointly connected"))
    return Certificate(subject, None, False, conds, "", notes)
