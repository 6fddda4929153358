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

    python benchmarks/bench_timing.py [--repeat N] [--n N] [--jitcdde]

``--jitcdde`` appends a second table: time-varying delays cross-checked
against jitcdde (an independent DDE solver; time-dependent delays as
y(j, t - tau(t)), tau a symengine expression in t, max_delay given), with
wavecontrol at rtol 1e-6 and 1e-8 (atol = rtol * 1e-3):

1. the pantograph x'(t) = -x(t/2) on [1, 10] as x' = -x(t - t/2), history
   on [1/2, 1] the exact series x = sum (-1)^n 2^(-n(n-1)/2) t^n / n!
   (jitcdde: Hermite anchors of the series and its derivative, no initial
   kink); reference the series, 91 output times; jitcdde at rtol 1e-8 and
   1e-10;
2. x' = -x(t - 1 - 0.5 sin t), x = 1 for t <= 0, [0, 20], 201 times:
   references jitcdde and wavecontrol at rtol 1e-11 (atol 1e-14), their
   difference reported; errors against the jitcdde reference;
3. the two-way ring of 6 integrators with T_k(t) = 0.3 + 0.1 sin(2 t +
   phi_k) (phi as in `build`), x0_i = sin(i) held before 0, 10 s, 101
   times, the jitcdde DDE written from ``link_src``/``link_dst``;
   references as in 2.

jitcdde handles the kink at t = 0 (cases 2, 3) with adjust_diff at
shift_ratio 1e-8 (the default 1e-4 biases the reference by ~1e-9;
step_on_discontinuities refuses time-dependent delays); it compiles once
per case (the compile time is given apart) in a temporary directory.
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
    ap.add_argument("--jitcdde", action="store_true",
                    help="append the jitcdde cross-check table")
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
    if args.jitcdde:
        bench_jitcdde(args)


# ---------------------------------------------------------------- jitcdde
# adjust_diff's width: shift_ratio times the past's last anchor spacing (1
# s for constant_past).  Its default 1e-4 replaces the constant past on
# [-1e-4, 0] by a Hermite cubic (derivative 0 -> the DDE's at 0), whose
# integral is off by ~ w^2 |jump in x'| / 12 ~ 1e-9: the reference's
# error (case 2: 8.7e-10 against wavecontrol at rtol 1e-13, 3.6e-12 with
# 1e-8).
KINK_SHIFT = 1e-8


def _err(a, b):
    return float(np.max(np.abs(np.asarray(a, float) - np.asarray(b, float))))


def _jit_compile(f, max_delay):
    """A compiled jitcdde of f (symengine expressions); (dde, compile s)."""
    from jitcdde import jitcdde
    t0 = time.perf_counter()
    dde = jitcdde(f, verbose=False, max_delay=max_delay)
    dde.compile_C(simplify=False, do_cse=False, verbose=False)
    return dde, time.perf_counter() - t0


def _jit_run(dde, tp, rtol, set_past):
    """Run the compiled `dde` from a fresh past (`set_past(dde)`, which
    handles the initial discontinuity) at rtol, atol = rtol * 1e-3: (run
    s, states at tp as (n, len(tp)))."""
    import warnings
    t0 = time.perf_counter()
    dde.purge_past()
    dde.set_integration_parameters(rtol=rtol, atol=rtol * 1e-3)
    set_past(dde)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = np.array([dde.integrate(tt) for tt in tp]).T
    return time.perf_counter() - t0, out


def _scalar_loop(law):
    """x' = -x(t - tau(t)): P (x' = -u, y = x) with w = x(t - tau) fed
    back positively (sign=+1: u = +w)."""
    import control as ct
    P = ct.nlsys(lambda t, x, u, p: -u, lambda t, x, u, p: x,
                 inputs=1, outputs=1, states=1, name="P")
    return wc.feedback(P, wc.delay(law), sign=1)


def _pantograph_exact(t, terms=60):
    from math import factorial
    t = np.asarray(t, float)
    return sum((-1.0) ** k * 0.5 ** (k * (k - 1) / 2) * t ** k / factorial(k)
               for k in range(terms))


def jit_pantograph(a, rows):
    from jitcdde import y, t
    name = "1. pantograph x' = -x(t/2), [1, 10]"
    tp = np.linspace(1.0, 10.0, 91)
    ex = _pantograph_exact(tp)
    law = wc.varying_delay(lambda s: 0.5 * s, max_delay=5.0, min_delay=0.5,
                           derivative=lambda s: 0.5 + 0 * s)
    sysw = _scalar_loop(law)
    hist = lambda s: [_pantograph_exact(s)]               # noqa: E731
    for rtol in (1e-6, 1e-8):
        tw, r = timed(lambda: wc.simulate(
            sysw, tp, 0, initial_state=[_pantograph_exact(1.0)],
            history=hist, rtol=rtol, atol=rtol * 1e-3), a.repeat)
        rows.append((name, "wavecontrol", rtol, f"{tw:.3f}",
                     f"{_err(r.states[0], ex):.1e} vs exact"
                     + ("" if r.success else f" (failed: {r.message})")))
    dde, tc = _jit_compile([-y(0, t - 0.5 * t)], max_delay=5.0)
    th = np.linspace(0.5, 1.0, 101)

    def past(d):
        # the series and its derivative x'(s) = -x(s/2): no kink at t = 1
        for s in th:
            d.add_past_point(s, [_pantograph_exact(s)],
                             [-_pantograph_exact(0.5 * s)])
        d.initial_discontinuities_handled = True
    for rtol in (1e-8, 1e-10):
        tr, xj = _jit_run(dde, tp, rtol, past)
        rows.append((name, f"jitcdde (+ compile {tc:.2f} s)", rtol,
                     f"{tr:.3f}", f"{_err(xj[0], ex):.1e} vs exact"))


def _ref_rows(name, rows, a, tp, wc_sim, dde, tc, past, pick=lambda x: x):
    """Rows of a case without closed form: jitcdde and wavecontrol at
    rtol 1e-11 (their difference), wavecontrol and jitcdde at 1e-6 and
    1e-8 against the jitcdde reference."""
    tr, ref = _jit_run(dde, tp, 1e-11, past)
    ref = pick(ref)
    rw = wc_sim(1e-11)
    rows.append((name, f"jitcdde reference (+ compile {tc:.2f} s)", 1e-11,
                 f"{tr:.3f}", "(reference)"))
    rows.append((name, "wavecontrol reference", 1e-11, "-",
                 f"{_err(rw.states, ref):.1e} vs jitcdde 1e-11 (the "
                 "references' difference)"))
    for rtol in (1e-6, 1e-8):
        tw, r = timed(lambda: wc_sim(rtol), a.repeat)
        rows.append((name, "wavecontrol", rtol, f"{tw:.3f}",
                     f"{_err(r.states, ref):.1e} vs jitcdde 1e-11, "
                     f"{_err(r.states, rw.states):.1e} vs wc 1e-11"
                     + ("" if r.success else f" (failed: {r.message})")))
    for rtol in (1e-6, 1e-8):
        tr, xj = _jit_run(dde, tp, rtol, past)
        xj = pick(xj)
        rows.append((name, "jitcdde", rtol, f"{tr:.3f}",
                     f"{_err(xj, ref):.1e} vs jitcdde 1e-11, "
                     f"{_err(xj, rw.states):.1e} vs wc 1e-11"))


def jit_sine(a, rows):
    import symengine
    from jitcdde import y, t
    name = "2. x' = -x(t - 1 - 0.5 sin t), [0, 20]"
    tp = np.linspace(0.0, 20.0, 201)
    law = wc.varying_delay(lambda s: 1 + 0.5 * np.sin(s), max_delay=1.5,
                           min_delay=0.5,
                           derivative=lambda s: 0.5 * np.cos(s))
    sysw = _scalar_loop(law)

    def wc_sim(rtol):
        return wc.simulate(sysw, tp, 0, initial_state=[1.0], history=[1.0],
                           rtol=rtol, atol=rtol * 1e-3)
    dde, tc = _jit_compile([-y(0, t - (1 + 0.5 * symengine.sin(t)))],
                           max_delay=1.5)

    def past(d):
        d.constant_past([1.0], time=0.0)
        d.adjust_diff(shift_ratio=KINK_SHIFT)
    _ref_rows(name, rows, a, tp, wc_sim, dde, tc, past)


def jit_ring(a, rows):
    import symengine
    from jitcdde import y, t
    n = 6
    name = "3. ring of 6, T_k(t) = 0.3 + 0.1 sin(2t + phi_k), 10 s"
    tp = np.linspace(0.0, 10.0, 101)
    net = build(n, "varying")
    src, dst = net.link_src, net.link_dst
    # the link order: link k is nodes[src[k]] -> nodes[dst[k]], its delay
    # the law's channel k (phi_k), as `build` generates it
    assert [(lk.src, lk.dst) for lk in net.links] == \
        [(net.nodes[j], net.nodes[i]) for j, i in zip(src, dst)]
    phi = np.random.default_rng(0).uniform(0, 2 * np.pi, net.nlinks)
    tau = [0.3 + 0.1 * symengine.sin(2 * t + float(ph)) for ph in phi]
    f = [sum(y(int(src[k]), t - tau[k]) - y(i)
             for k in np.flatnonzero(dst == i)) for i in range(n)]
    x0 = np.sin(np.arange(n))

    def wc_sim(rtol):
        return wc.simulate(net, tp, initial_state=x0, rtol=rtol,
                           atol=rtol * 1e-3)
    dde, tc = _jit_compile(f, max_delay=0.4)

    def past(d):
        d.constant_past(x0, time=0.0)
        d.adjust_diff(shift_ratio=KINK_SHIFT)
    _ref_rows(name, rows, a, tp, wc_sim, dde, tc, past)


def bench_jitcdde(a):
    import tempfile
    try:
        import jitcdde
    except ImportError:
        print("\n(jitcdde not installed: --jitcdde skipped)")
        return
    from importlib.metadata import version
    # jitcdde compiles with setuptools in the working directory: keep it
    # away from this project's pyproject.toml
    cwd = os.getcwd()
    os.chdir(tempfile.mkdtemp(prefix="bench_timing_jitcdde_"))
    rows = []
    try:
        jit_pantograph(a, rows)
        jit_sine(a, rows)
        jit_ring(a, rows)
    finally:
        os.chdir(cwd)
    del jitcdde
    print(f"\n## time-varying delays vs jitcdde {version('jitcdde')} "
          f"(wavecontrol atol = rtol * 1e-3; jitcdde likewise; times: "
          f"median of {a.repeat} for wavecontrol, one run for jitcdde)")
    print("| case | solver | rtol | time (s) | max error vs reference |")
    print("|---|---|---|---|---|")
    for c, sv, rt, tm, er in rows:
        print(f"| {c} | {sv} | {rt:.0e} | {tm} | {er} |")


if __name__ == "__main__":
    main()
