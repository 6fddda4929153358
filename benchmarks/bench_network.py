"""Benchmark: large consensus networks with random per-link delays.

Ring (two-way) and 2-D lattice consensus, x_i' = sum_j (x_j(t - T_ji) - x_i),
delays uniform on [0.3, 0.7] s per link and direction, states held at
x0 ~ U(-1, 1) before 0, 20 s simulated, built with
`wavecontrol.consensus_network` and run on its vectorised path with
`wavecontrol.simulate` (atol 1e-9).  Each case runs in a fresh subprocess,
so that its time includes everything after the import and its peak
resident memory is its own.

1. n = 10,000 (and 100,000) at rtol 1e-6 (the default) and 1e-5; with
   ``--accuracy`` the global error of the n = 10,000 runs against an
   rtol 1e-10 run (max |x - x_ref| over agents and the 201 output times).
2. The n = 1000 ring against jitcdde (compile, and run alone) at several
   tolerances, errors against the same kind of reference, and the time
   ratio at matched accuracy: for each jitcdde run, the fastest
   wavecontrol run that is at least as accurate.

    python benchmarks/bench_network.py [--quick] [--accuracy] [--repeat N]
        [--no-jitcdde] [--no-100k]

With ``--repeat N`` each n = 10,000 case runs N times (alternating, each in
a fresh process) and the table gives the median end-to-end time and the
range: on a shared machine single runs vary by tens of percent.

The bandwidth columns: the bytes a step must move at the least
(`bytes_per_step`: the delayed reads, the coupling products, the
Dormand-Prince stages and the history append, each array read or written
once per use, counted from the network's sizes) times the steps taken,
over the memory bandwidth (`memory_bandwidth`: the best of a few numpy copies of a 1 GB array,
bytes read + written per second, measured in the same process after the
run, its memory not in the peak).  That is the floor time of a run that
only moves its data; measured / floor says how far the run is from it.
CPU s is the process's CPU time over build + simulate (all its threads):
on a loaded machine it moves less than the wall-clock times.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

DELAYS = (0.3, 0.7)
# the checkout this script belongs to: its cases import wavecontrol from
# there unless PYTHONPATH says otherwise (a script's own directory, not the
# current one, heads sys.path, so an installed wavecontrol would be found)
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if not os.environ.get("PYTHONPATH"):
    os.environ["PYTHONPATH"] = ROOT
    sys.path.insert(0, ROOT)
T_END = 20.0
TIMES = np.linspace(0, T_END, 201)


def build(kind, n, seed=0):
    from wavecontrol.networks.graphs import lattice_graph, ring_graph
    from wavecontrol.networks.network import consensus_network
    if kind == "ring":
        edges = ring_graph(n)
    else:
        side = int(round(np.sqrt(n)))
        edges = lattice_graph(side, side)
        n = side * side
    net = consensus_network(edges, gain=1.0,
                            delays=("uniform", *DELAYS, seed))
    return net, n


def initial(n):
    return np.random.default_rng(1).uniform(-1, 1, n)


def memory_bandwidth(nbytes=1 << 30, repeat=3):
    """Bytes per second (read + written) of the best of `repeat` numpy
    copies of an array of `nbytes` (the first, which faults the pages in,
    not counted)."""
    a = np.ones(nbytes // 8)
    b = np.empty_like(a)
    np.copyto(b, a)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        np.copyto(b, a)
        best = min(best, time.perf_counter() - t0)
    del a, b
    return 2 * nbytes / best


def bytes_per_step(n, nch, nnz_kw, nrows, reduced=False):
    """Least bytes one accepted Dormand-Prince step of the vectorised
    consensus network moves (float64 values, int64 indices of the reads,
    int32 of the sparse matrices), as a dict by part.

    - reads: one read of the 5 stage rows per step; per channel its delay,
      its row number and its cursor (read), the next cursor (written), the
      coefficients of one piece (5 values) and the 5 values (written);
      `reduced` (the sums Kw @ w read in one pass, `delayed_input_map`):
      per channel its column in Kw (int32) instead of the 5 values, and
      per node a row pointer (int32) and its 5 sums (written);
    - coupling: 6 core evaluations per step (5 stages and the end); each
      reads Kw (value and column of each entry, a row pointer per node), the
      channel values it multiplies and the states, and writes the
      derivative (the diagonal term reads the states and its diagonal);
      `reduced`: each reads the node's sum, the states and the diagonal,
      and writes the derivative;
    - stages: stage i (1..6) reads the i previous stages and x and writes
      its argument; the end state, the dense output (7 stages read, 4
      coefficients written) and the error estimate (7 stages and x, x_new
      read);
    - history: the step's piece (5 coefficients per stored row) written.
    """
    f = 8
    if reduced:
        reads = nch * (3 * 8 + 8 + 5 * f + 4) + n * (4 + 5 * f)
        coupling = 6 * (n * f * 3 + n * f)
    else:
        reads = nch * (3 * 8 + 8 + 5 * f + 5 * f)
        coupling = 6 * (nnz_kw * (f + 4) + n * 4 + nch * f + n * f * 3
                        + n * f)
    stages = n * f * (sum(i + 2 for i in range(1, 7)) + (7 + 4) + (7 + 2 + 1))
    history = nrows * 5 * f
    return dict(reads=reads, coupling=coupling, stages=stages,
                history=history)


def one_case(kind, n, rtol, error_norm="max", save=None, ref=None):
    """Run in a subprocess: build + simulate, print a JSON line."""
    t_imp = time.perf_counter()
    import wavecontrol as wc                               # noqa: F401
    t_imp = time.perf_counter() - t_imp
    rss_imp = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    # the steps taken, from the integrator's result
    import importlib
    sim_mod = importlib.import_module("wavecontrol.sim.simulate")
    taken = {}
    integrate = sim_mod.integrate

    def counting(*args, **kw):
        res = integrate(*args, **kw)
        taken["steps"] = res.nsteps
        taken["rejected"] = res.nrejected
        return res
    sim_mod.integrate = counting
    t0 = time.perf_counter()
    c0 = time.process_time()
    net, n = build(kind, n)
    sys_ = net.vectorised()
    t1 = time.perf_counter()
    x0 = initial(n)
    r = net.simulate(TIMES, x0, path="vectorised", rtol=rtol, atol=1e-9
                     if rtol >= 1e-9 else rtol * 1e-3, error_norm=error_norm)
    t2 = time.perf_counter()
    cpu = time.process_time() - c0
    sim_mod.integrate = integrate
    Kw = net._cache["vec_info"]["Kw"]
    nrows = int(np.unique(sys_.shared_entries).size) if getattr(
        sys_, "shared_entries", None) is not None else sys_.nchannels
    from wavecontrol.sim import kernels
    dim = getattr(sys_, "delayed_input_map", None)
    parts = bytes_per_step(n, sys_.nchannels, Kw.nnz, nrows,
                           reduced=dim is not None and kernels.reads_each_once(
                               dim[0], sys_.nchannels))
    attempts = taken.get("steps", 0) + taken.get("rejected", 0)
    rss_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    # (after the run, so that its 2 GB are not in the peak memory)
    bandwidth = memory_bandwidth()
    floor = attempts * sum(parts.values()) / bandwidth
    err = None
    if save:
        np.save(save, r.outputs)
    if ref and os.path.exists(ref):
        err = float(np.max(np.abs(r.outputs - np.load(ref))))
    print(json.dumps(dict(
        kind=kind, n=n, rtol=rtol, links=net.nlinks,
        channels=sys_.nchannels, import_s=t_imp, build_s=t1 - t0,
        sim_s=t2 - t1, total_s=t2 - t0, cpu_s=cpu,
        rss_after_import_MB=rss_imp,
        rss_peak_MB=rss_peak, success=bool(r.success), spread0=float(np.ptp(x0)),
        spread_end=float(np.ptp(r.outputs[:, -1])), error=err,
        steps=taken.get("steps"), rejected=taken.get("rejected"),
        bytes_per_step=parts, bandwidth_GBs=bandwidth / 1e9,
        floor_s=floor)))


def run_sub(kind, n, rtol, error_norm="max", save=None, ref=None):
    cmd = [sys.executable, __file__, "--case", kind, "--n", str(n),
           "--rtol", repr(rtol), "--error-norm", error_norm]
    if save:
        cmd += ["--save", save]
    if ref:
        cmd += ["--ref", ref]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode:
        print(out.stderr[-2000:])
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


def warm_up():
    """One small run in a fresh process (file caches warm); seconds."""
    code = ("import numpy as np, wavecontrol as wc; "
            "net = wc.consensus_network(wc.ring_graph(1100), "
            "delays=('uniform', 0.3, 0.7, 0)); "
            "net.simulate(np.linspace(0, 0.5, 3), np.zeros(1100))")
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True)
    return time.perf_counter() - t0


def jit_compare(n, tmp):
    """wavecontrol and jitcdde on the n-agent ring: rows (solver, rtol,
    run s, compile s, error)."""
    ref = os.path.join(tmp, f"ref_ring_{n}.npy")
    t0 = time.perf_counter()
    run_sub("ring", n, 1e-10, save=ref)
    t_ref = time.perf_counter() - t0
    rows = []
    for tol in (1e-5, 1e-6, 1e-7):
        res = run_sub("ring", n, tol, ref=ref)
        rows.append(("wavecontrol (build + simulate)", tol, res["total_s"],
                     None, res["error"]))
    try:
        from jitcdde import jitcdde, y, t
    except ImportError:
        print("jitcdde is not installed (pip install jitcdde): skipped")
        return rows, t_ref
    net, _ = build("ring", n)
    xref = np.load(ref)
    x0 = initial(n)
    src, dst = net.link_src, net.link_dst
    tau = net.link_delays
    K = net.link_gains[:, 0, 0]
    cwd = os.getcwd()
    try:
        os.chdir(tmp)                       # jitcdde writes its module here
        t0 = time.perf_counter()
        terms = [[] for _ in range(n)]
        for k in range(src.size):
            terms[dst[k]].append(K[k] * (y(int(src[k]), t - float(tau[k]))
                                         - y(int(dst[k]))))
        f = [sum(tt) for tt in terms]
        dde = jitcdde(f, verbose=False, max_delay=float(tau.max()))
        dde.compile_C(simplify=False, do_cse=False, verbose=False)
        t_comp = time.perf_counter() - t0
    except Exception as exc:               # compiler missing, etc.
        print(f"jitcdde could not compile ({type(exc).__name__}: {exc}): "
              "skipped")
        return rows, t_ref
    finally:
        os.chdir(cwd)
    for tol in (1e-4, 1e-5, 1e-6):
        t0 = time.perf_counter()
        dde.purge_past()
        dde.constant_past(x0, time=0.0)
        dde.set_integration_parameters(rtol=tol, atol=1e-9,
                                       first_step=1e-3, max_step=0.1)
        dde.adjust_diff()
        xs = np.array([dde.integrate(tt) for tt in TIMES]).T
        t_run = time.perf_counter() - t0
        rows.append(("jitcdde 1.8 (adjust_diff)", tol, t_run, t_comp,
                     float(np.max(np.abs(xs - xref)))))
    return rows, t_ref


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case")
    ap.add_argument("--n", type=int)
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--save")
    ap.add_argument("--ref")
    ap.add_argument("--quick", action="store_true",
                    help="n = 10,000 at rtol 1e-6 only, no jitcdde")
    ap.add_argument("--accuracy", action="store_true",
                    help="errors of the n = 10,000 runs (rtol 1e-10 "
                    "references, several minutes)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs of each n = 10,000 case (median reported)")
    ap.add_argument("--no-jitcdde", action="store_true")
    ap.add_argument("--no-100k", action="store_true")
    ap.add_argument("--error-norm", default="max", choices=["max", "rms"],
                    help="simulate's error_norm (default max)")
    a = ap.parse_args()
    if a.case:
        one_case(a.case, a.n, a.rtol, a.error_norm, a.save, a.ref)
        return
    from wavecontrol.sim import kernels
    print(f"# bench_network (error_norm={a.error_norm}): "
          f"{time.strftime('%Y-%m-%d %H:%M')}, "
          f"{platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, python {platform.python_version()}, "
          f"numpy {np.__version__}, compiled reads "
          f"{'built' if kernels.available() else 'NOT built'}")
    print(f"\nwarm-up (one small run, file caches): {warm_up():.1f} s")
    tmp = tempfile.mkdtemp(prefix="wc_bench_")
    rtols = [1e-6] if a.quick else [1e-6, 1e-5]
    refs = {}
    if a.accuracy:
        for kind in ("ring", "lattice"):
            refs[kind] = os.path.join(tmp, f"ref_{kind}.npy")
            t0 = time.perf_counter()
            run_sub(kind, 10_000, 1e-10, a.error_norm, save=refs[kind])
            print(f"reference {kind} n = 10,000 (rtol 1e-10): "
                  f"{time.perf_counter() - t0:.0f} s")
    print("\n| network | n | channels | rtol | build s | simulate s | "
          "end-to-end s (median, range) | CPU s | "
          "peak RSS MB (after imports) | "
          "max error | spread 0 -> 20 s | steps | MB / step | "
          "bandwidth GB/s | floor s | simulate / floor |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    cases = [(kind, 10_000, rtol) for rtol in rtols
             for kind in ("ring", "lattice")]
    runs = {c: [] for c in cases}
    for _ in range(max(1, a.repeat)):
        for kind, n, rtol in cases:
            res = run_sub(kind, n, rtol, a.error_norm, ref=refs.get(kind))
            if res is not None:
                runs[(kind, n, rtol)].append(res)
    if not (a.quick or a.no_100k):
        for kind in ("ring", "lattice"):
            c = (kind, 100_000, 1e-6)
            cases.append(c)
            res = run_sub(kind, 100_000, 1e-6, a.error_norm)
            runs[c] = [res] if res is not None else []
    for kind, n, rtol in cases:
        rs = runs[(kind, n, rtol)]
        if not rs:
            print(f"| {kind} | {n} | failed | | | | | | | | | | | | | |")
            continue
        tot = sorted(r["total_s"] for r in rs)
        res = sorted(rs, key=lambda r: r["total_s"])[len(rs) // 2]
        span = f" ({tot[0]:.2f}-{tot[-1]:.2f}, {len(rs)} runs)" \
            if len(rs) > 1 else ""
        err = "" if res["error"] is None else f"{res['error']:.1e}"
        print(f"| {kind} | {res['n']:,} | {res['channels']:,} | {rtol:g} | "
              f"{res['build_s']:.2f} | {res['sim_s']:.2f} | "
              f"{res['total_s']:.2f}{span} | {res['cpu_s']:.1f} | "
              f"{res['rss_peak_MB']:.0f} "
              f"({res['rss_after_import_MB']:.0f}) | {err} | "
              f"{res['spread0']:.2f} -> {res['spread_end']:.2e} | "
              f"{res['steps']} | "
              f"{sum(res['bytes_per_step'].values()) / 1e6:.0f} | "
              f"{res['bandwidth_GBs']:.1f} | {res['floor_s']:.2f} | "
              f"{res['sim_s'] / res['floor_s']:.1f} |", flush=True)
    if a.quick or a.no_jitcdde:
        return
    n = 1000
    rows, t_ref = jit_compare(n, tmp)
    print(f"\nn = {n} ring, error = max |x - x_ref| over agents and 201 "
          f"output times, x_ref: wavecontrol rtol 1e-10 ({t_ref:.1f} s)\n")
    print("| solver | rtol | run s | compile s | compile + run s | "
          "max error |")
    print("|---|---|---|---|---|---|")
    for name, tol, t_run, t_comp, err in rows:
        tc = "" if t_comp is None else f"{t_comp:.1f}"
        tot = t_run if t_comp is None else t_run + t_comp
        print(f"| {name} | {tol:g} | {t_run:.2f} | {tc} | {tot:.2f} | "
              f"{err:.1e} |")
    ours = [r for r in rows if r[3] is None]
    print("\nmatched accuracy (fastest wavecontrol run at least as "
          "accurate as each jitcdde run):\n")
    for name, tol, t_run, t_comp, err in rows:
        if t_comp is None:
            continue
        ok = [r for r in ours if r[4] <= err]
        if not ok:
            print(f"- jitcdde rtol {tol:g} (error {err:.1e}): no "
                  "wavecontrol run as accurate")
            continue
        best = min(ok, key=lambda r: r[2])
        print(f"- jitcdde rtol {tol:g} (error {err:.1e}): wavecontrol "
              f"rtol {best[1]:g} (error {best[4]:.1e}) in {best[2]:.2f} s; "
              f"run alone / wavecontrol = {t_run / best[2]:.0f}, "
              f"compile + run / wavecontrol = "
              f"{(t_run + t_comp) / best[2]:.0f}")


if __name__ == "__main__":
    main()
