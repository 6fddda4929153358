"""Benchmark (run by hand): time-varying per-link delays and switching.

A two-way ring of n = 1000 integrator agents, x_i' = sum K_ji (x_j(t -
T_ji(t)) - x_i), x0_i = sin(i) held before 0, 20 s, 201 output times, at
the default tolerances (rtol 1e-6, atol 1e-9):

- ``const``: constant per-link delays T_k = 0.3 + 0.1 sin(phi_k), phi_k
  uniform (seeded): the reference;
- ``varying``: T_k(t) = 0.3 + 0.1 sin(2 t + phi_k), one `varying_delay`
  law for all 2000 links;
- ``switch``: the constant delays, and the graph switching every 2 s
  between the ring (gain 1) and the ring without every 4th edge (gain 2),
  a `SwitchingNetwork`;
- ``both``: time-varying delays and the switching (the issue's case).

Each case's error is against the same case at rtol 1e-10 (max |x - x_ref|
over agents and output times).  Times are medians of ``--repeat`` runs,
the cases alternating; the ratios against ``const`` are within the run.

    python benchmarks/bench_timing.py [--repeat N] [--n N]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import wavecontrol as wc  # noqa: E402
from timing import timed  # noqa: E402

T = np.linspace(0.0, 20.0, 201)


def build(n, case):
    ring = wc.ring_graph(n)
    base = wc.Network(ring)
    L = base.nlinks
    phi = np.random.default_rng(0).uniform(0, 2 * np.pi, L)
    cph, sph = np.cos(phi), np.sin(phi)

    def tau(t):
        # sin(2 t + phi) by the addition theorem: one sine per time, not
        # one per link (the law is evaluated on (times, links) arrays)
        return 0.3 + 0.1 * (np.sin(2 * t) * cph + np.cos(2 * t) * sph)
    law = wc.varying_delay(tau, max_delay=np.full(L, 0.4), min_delay=0.2)
    const = 0.3 + 0.1 * np.sin(phi)
    if case == "const":
        return wc.Network(ring, delays=const)
    if case == "varying":
        return wc.Network(ring, delays=law)
    # the ring, and the ring without every 4th edge with gain 2
    cut = [(i, (i + 1) % n) for i in range(0, n, 4)]
    cut += [(b, a) for a, b in cut]
    edges = [e for e in base.links]
    kept = [(lk.src, lk.dst) for lk in edges
            if (base.index(lk.src), base.index(lk.dst)) not in set(cut)]
    sched = wc.schedule(np.arange(0.0, 20.0, 2.0), np.arange(10) % 2)
    m0 = wc.Network(ring, nodes=base.nodes)
    m1 = wc.Network(kept, directed=True, gain=2.0, nodes=base.nodes)
    # the union of the modes' links is the ring's, in its order: the
    # constant delays, or the law, per union link
    return wc.SwitchingNetwork([m0, m1], sched,
                               delays=const if case == "switch" else law)


def run(net, x0, rtol=1e-6):
    return wc.simulate(net, T, initial_state=x0, rtol=rtol, atol=1e-9)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--n", type=int, default=1000)
    args = ap.parse_args()
    n = args.n
    x0 = np.sin(np.arange(n))
    cases = ["const", "varying", "switch", "both"]
    nets = {c: build(n, c) for c in cases}
    for c in cases:                                   # warm up (builds)
        run(nets[c], x0)
    times = {c: [] for c in cases}
    results = {}
    for _ in range(args.repeat):
        for c in cases:
            t, r = timed(lambda: run(nets[c], x0), 1)
            times[c].append(t)
            results[c] = r
    errs = {}
    for c in cases:
        ref = run(nets[c], x0, rtol=1e-10)
        errs[c] = float(np.max(np.abs(np.asarray(results[c].x)
                                      - np.asarray(ref.x))))
    med = {c: float(np.median(times[c])) for c in cases}
    print(f"# bench_timing, n = {n}, {time.strftime('%Y-%m-%d %H:%M')}, "
          f"{platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, median of {args.repeat}")
    print("| case | time (s) | range (s) | / const | error vs rtol 1e-10 |")
    print("|---|---|---|---|---|")
    for c in cases:
        print(f"| {c} | {med[c]:.3f} | {min(times[c]):.3f}-"
              f"{max(times[c]):.3f} | {med[c] / med['const']:.2f} | "
              f"{errs[c]:.1e} |")


if __name__ == "__main__":
    main()
