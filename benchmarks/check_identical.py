"""Check that two checkouts of wavecontrol give bit-identical simulations.

Runs the benchmark cases (the 1000-ring built by hand and as a consensus
network, the 1024 lattice, a scalar DDE, wave-variable teleoperation and
the direct force feedback with the same delay, the PI loop with short
delays, the stiff loop under each method, a neutral system, fixed steps
(one run that stops), timed channels: time-varying, switching, sampled
with losses; networks with leaders, matrix gains, mixed node models, a
stiff network under radau5, a discrete-time network, the vectorised
cores' matrices and declarations, and bench_small_dde.py's systems: the
small DDE as a diagram and as one block, five FOPDT + PI loops) once with
each checkout on ``PYTHONPATH`` (each in its own process), and compares
every array with ``np.array_equal``, along with the success flags and
messages; for the float arrays that differ, the largest difference, also
over the largest value of its array.

    python benchmarks/check_identical.py --ref /path/to/other/checkout
        [--this /path/to/this/checkout] [--only NAME ...] [--keep DIR]

Exits 1 when any case differs.  A refactoring of the stepping loop should
leave every array unchanged (the same floating-point operations in the same
order); a change of the numerics shows here first.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


# ------------------------------------------------------------------ cases
def _ring_hand():
    sys.path.insert(0, HERE)
    import wavecontrol as wc
    from ring import ring_consensus
    S, x0 = ring_consensus(1000, seed=1)
    return wc.simulate(S, np.linspace(0, 20, 201), initial_state=x0)


def _consensus(kind, n):
    import wavecontrol as wc
    if kind == "ring":
        edges = wc.ring_graph(n)
    else:
        side = int(round(np.sqrt(n)))
        edges = wc.lattice_graph(side, side)
        n = side * side
    net = wc.consensus_network(edges, gain=1.0,
                               delays=("uniform", 0.3, 0.7, 0))
    x0 = np.random.default_rng(1).uniform(-1, 1, n)
    return net.simulate(np.linspace(0, 20, 201), x0, path="vectorised",
                        rtol=1e-6, atol=1e-9)


def _scalar_dde(rtol):
    import control as ct
    import wavecontrol as wc
    core = ct.nlsys(lambda t, x, u, p: -u[0:1], lambda t, x, u, p: x,
                    inputs=1, outputs=1, states=1, name="dde")
    return wc.simulate(wc.DelaySystem(core, [1.0]), np.linspace(0, 10, 201),
                       history=1.0, rtol=rtol, atol=rtol * 1e-2)


def _teleop():
    import wavecontrol as wc
    from wavecontrol.paper.teleoperation import (operator_force,
                                                 wave_teleoperation)
    return wc.simulate(wave_teleoperation(0.2, 10.0),
                       np.linspace(0, 12, 1201),
                       inputs=lambda s: [operator_force(s)])


def _direct_ff():
    import wavecontrol as wc
    from wavecontrol.paper.teleoperation import (direct_force_feedback,
                                                 operator_force)
    return wc.simulate(direct_force_feedback(0.2), np.linspace(0, 4, 801),
                       inputs=lambda s: [operator_force(s)], max_abs=1e4)


def _pi(tau):
    import wavecontrol as wc
    s = wc.tf("s")
    L = (2 + 0.5 / s) * (1 / (10 * s + 1))
    T = wc.feedback(L * wc.delay(tau), 1)
    return wc.simulate(T, np.linspace(0, 100, 1001), inputs=1.0, rtol=1e-6,
                       atol=1e-9)


def _stiff(method):
    import wavecontrol as wc
    s = wc.tf("s")
    L = (2 + 0.5 / s) * (1 / (1e-4 * s + 1)) * (1 / (s + 1))
    T = wc.feedback(L * wc.delay(0.1), 1)
    n = 401 if method != "dopri5" else 41
    t_end = 20.0 if method != "dopri5" else 2.0
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return wc.simulate(T, np.linspace(0, t_end, n), inputs=1.0,
                           rtol=1e-6, atol=1e-9, method=method)


def _neutral():
    import control as ct
    import wavecontrol as wc
    # x' = -x + u + 0.3 w,  z = x + 0.5 w  (D22 = 0.5: neutral)
    core = ct.ss([[-1.0]], [[1.0, 0.3]], [[1.0], [1.0]],
                 [[0.0, 0.0], [0.0, 0.5]])
    return wc.simulate(wc.DelaySystem(core, [0.3]), np.linspace(0, 5, 101),
                       inputs=1.0)


def _fixed():
    import control as ct
    import wavecontrol as wc
    sys_ = wc.DelaySystem(ct.nlsys(lambda t, x, u, p: -u,
                                   lambda t, x, u, p: x, inputs=1, outputs=1,
                                   states=1), [0.01])
    return wc.simulate(sys_, np.linspace(0, 0.5, 11), history=1.0,
                       fixed_step=0.05, rtol=1e-12, atol=1e-14)


def _timed(case):
    sys.path.insert(0, HERE)
    import wavecontrol as wc
    from bench_timing import build
    n = 200
    return wc.simulate(build(n, case), np.linspace(0, 20, 201),
                       initial_state=np.sin(np.arange(n)), rtol=1e-6,
                       atol=1e-9)


def _sampled():
    import wavecontrol as wc
    g = wc.ring_graph(4)
    L = wc.Network(g, delays=0.3).nlinks
    law = wc.sampled(0.05, delay=0.1, jitter=0.05, loss=0.3, on_loss="hold",
                     seed=5, size=L)
    return wc.Network(g, delays=law).simulate(np.linspace(0, 3, 31),
                                              np.arange(4, dtype=float))


def _stops():
    import control as ct
    import warnings
    import wavecontrol as wc
    sys_ = wc.DelaySystem(ct.nlsys(lambda t, x, u, p: -u,
                                   lambda t, x, u, p: x, inputs=1, outputs=1,
                                   states=1), [0.01])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return wc.simulate(sys_, np.linspace(0, 2, 41), history=1.0,
                           fixed_step=0.4, rtol=1e-12, atol=1e-14)


def _stiff_network():
    import control as ct
    import wavecontrol as wc
    k = 1e4
    node = ct.nlsys(lambda t, x, u, p: np.array([x[1], -k * (x[1] - u[0])]),
                    lambda t, x, u, p: x[:1], inputs=1, outputs=1, states=2,
                    name="node")
    n = 30
    net = wc.Network([(i, (i + 1) % n) for i in range(n)], node,
                     delays=("uniform", 0.05, 0.2, 1))
    x0 = np.zeros(2 * n)
    x0[::2] = np.random.default_rng(0).uniform(-1, 1, n)
    return net.simulate(np.linspace(0, 1, 21), x0, method="radau5")


def _net_leaders_matrix_gains():
    # two node outputs per node, a 2x2 gain, a constant and a function
    # leader, one zero-delay link
    import wavecontrol as wc
    rng = np.random.default_rng(8)
    edges = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 0), (1, 4)]
    G = rng.standard_normal((2, 2)) * 0.3
    delays = rng.uniform(0.2, 0.8, 2 * len(edges))
    delays[3] = 0.0
    net = wc.Network(edges, gain_factor=G, m=2, delays=delays,
                     leaders=[wc.Leader([1.0, 2.0], [0], delays=0.3),
                              wc.Leader(lambda t: [np.sin(t), np.cos(t)],
                                        {4: 0.5}, delays=0.0, name="x00")])
    return net.simulate(np.linspace(0, 3, 16), rng.uniform(-1, 2, 12),
                        path="vectorised")


def _net_system_leader():
    import control as ct
    import wavecontrol as wc
    A = np.array([[0.0, 0.5], [-0.5, 0.0]])
    osc = ct.nlsys(lambda t, x, u, p: A @ x, lambda t, x, u, p: [10 * x[0]],
                   states=2, inputs=0, outputs=1, name="osc")
    lead = wc.Leader(osc, [1, 4], delays={1: 0.3, 4: 0.0}, gain=2.0,
                     initial_state=[0.0, 1.0])
    net = wc.consensus_network(wc.chain_graph(6), leader=lead, gain=1.0,
                               delays=("uniform", 0.2, 0.6, 5))
    return net.simulate(np.linspace(0, 4, 21), np.arange(6.0) / 6,
                        path="vectorised")


def _net_mixed_models():
    import control as ct
    import wavecontrol as wc
    models = {i: ct.nlsys(lambda t, x, u, p: -p["a"] * x + u, None,
                          states=1, inputs=1, outputs=1,
                          params={"a": 0.5 * i}, name=f"m{i}")
              for i in range(1, 9)}
    models[4] = ct.ss([[-1.0, 1.0], [0.0, -2.0]], [[0.0], [1.0]],
                      [[1.0, 0.0]], 0, name="lin")
    net = wc.Network(wc.ring_graph(8), models, gain=0.7,
                     delays=("uniform", 0.1, 0.5, 3))
    return net.simulate(np.linspace(0, 5, 26), np.linspace(-1, 1, 9),
                        path="vectorised")


def _net_discrete():
    import wavecontrol as wc
    net = wc.consensus_network(wc.chain_graph(5), delays=("uniform", 1, 3, 2),
                               dt=1, leader=10.0, followers=[1, 4])
    return net.simulate(np.arange(100.0), np.arange(5.0), path="vectorised")


def _structures():
    """The vectorised cores' matrices and declarations (a dict of arrays)
    for the network cases above."""
    import control as ct
    import wavecontrol as wc
    rng = np.random.default_rng(8)
    edges = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 0), (1, 4)]
    delays = rng.uniform(0.2, 0.8, 2 * len(edges))
    delays[3] = 0.0
    A = np.array([[0.0, 0.5], [-0.5, 0.0]])
    osc = ct.nlsys(lambda t, x, u, p: A @ x, lambda t, x, u, p: [10 * x[0]],
                   states=2, inputs=0, outputs=1, name="osc")
    nets = {
        "ring": wc.consensus_network(wc.ring_graph(50), delays=(
            "uniform", 0.3, 0.7, 0)),
        "gains": wc.Network(edges, gain_factor=rng.standard_normal((2, 2)),
                            m=2, delays=delays, leaders=[
                                wc.Leader([1.0, 2.0], [0], delays=0.3),
                                wc.Leader(lambda t: [np.sin(t), np.cos(t)],
                                          {4: 0.5}, delays=0.0, name="x00")]),
        "sysleader": wc.consensus_network(
            wc.chain_graph(6), leader=wc.Leader(
                osc, [1, 4], delays={1: 0.3, 4: 0.0}, gain=2.0,
                initial_state=[0.0, 1.0]), delays=("uniform", 0.2, 0.6, 5)),
    }
    out = {}
    for name, net in nets.items():
        S = net.vectorised()
        info = net._cache["vec_info"]
        out[f"{name}.Kw"] = info["Kw"].toarray()
        out[f"{name}.Ky"] = info["Ky"].toarray()
        out[f"{name}.delays"] = np.asarray(S.delays)
        for attr in ("shared_entries", "entry_map", "state_output_map"):
            v = getattr(S, attr)
            out[f"{name}.{attr}"] = np.array([]) if v is None else (
                v.toarray() if hasattr(v, "toarray") else np.asarray(v))
        for i, b in enumerate(S.state_blocks or ()):
            out[f"{name}.block{i}"] = np.asarray(b)
        x = np.linspace(-1, 1, S.nstates)
        w = np.linspace(0, 1, S.core.ninputs)
        out[f"{name}.f"] = S.core._rhs(0.3, x, w)
        out[f"{name}.h"] = S.core._out(0.3, x, w)
    return out


def _small(which):
    """benchmarks/bench_small_dde.py's systems: the DDE as a diagram (an
    interconnected core of wires) and as a one-block core, and five of
    the FOPDT + PI loops (linear cores)."""
    sys.path.insert(0, HERE)
    import wavecontrol as wc
    import bench_small_dde as b
    if which == "pi":
        tp = np.linspace(0.0, 60.0, 601)
        rs = [wc.simulate(L, tp, inputs=1.0, rtol=b.RTOL, atol=b.ATOL)
              for L in b.loops(5)]
        return {f"{k}.{i}": getattr(r, k) for i, r in enumerate(rs)
                for k in ("time", "states", "outputs")}
    S = b.dde_diagram() if which == "diagram" else b.dde_direct()
    return wc.simulate(S, b.TIMES, history=1.0, rtol=b.RTOL, atol=b.ATOL)


CASES = {
    "ring1000_hand": _ring_hand,
    "ring1000_network": lambda: _consensus("ring", 1000),
    "lattice1024_network": lambda: _consensus("lattice", 1024),
    "dde_rtol1e-6": lambda: _scalar_dde(1e-6),
    "dde_rtol1e-10": lambda: _scalar_dde(1e-10),
    "teleoperation": _teleop,
    "direct_force_feedback": _direct_ff,
    "pi_tau0.01": lambda: _pi(0.01),
    "pi_tau1e-5": lambda: _pi(1e-5),
    "stiff_auto": lambda: _stiff("auto"),
    "stiff_radau5": lambda: _stiff("radau5"),
    "stiff_dopri5": lambda: _stiff("dopri5"),
    "neutral": _neutral,
    "fixed_step": _fixed,
    "timed_const": lambda: _timed("const"),
    "timed_varying": lambda: _timed("varying"),
    "timed_switch": lambda: _timed("switch"),
    "timed_both": lambda: _timed("both"),
    "sampled_lossy": _sampled,
    "fixed_step_fails": _stops,
    "stiff_network_radau5": _stiff_network,
    "net_leaders_matrix_gains": _net_leaders_matrix_gains,
    "net_system_leader": _net_system_leader,
    "net_mixed_models": _net_mixed_models,
    "net_discrete": _net_discrete,
    "vectorised_structures": _structures,
    "small_dde_diagram": lambda: _small("diagram"),
    "small_dde_direct": lambda: _small("direct"),
    "fopdt_pi_loops": lambda: _small("pi"),
}


def dump(path, names):
    """Run the cases with the wavecontrol on sys.path; save their arrays."""
    import wavecontrol as wc
    out = {"__file__": np.array(wc.__file__)}
    for name in names:
        r = CASES[name]()
        if isinstance(r, dict):
            out.update({f"{name}/{k}": v for k, v in r.items()})
            continue
        out[f"{name}/t"] = np.asarray(r.time)
        out[f"{name}/y"] = np.asarray(r.outputs)
        out[f"{name}/x"] = np.asarray(r.states)
        out[f"{name}/success"] = np.array(bool(r.success))
        out[f"{name}/message"] = np.array(str(r.message))
    np.savez(path, **out)


def _sizes(R, N, keys):
    """How far the differing float arrays of one case are apart: the
    largest |this - ref| and that over the largest |ref| of its array."""
    worst_abs = worst_rel = 0.0
    for k in keys:
        if k not in R.files or k not in N.files:
            continue
        a, b = R[k], N[k]
        if a.shape != b.shape or a.dtype.kind != "f":
            continue
        fin = np.isfinite(a) & np.isfinite(b)
        if not np.array_equal(fin, np.isfinite(a) | np.isfinite(b)):
            return " (finite in one only)"
        if not fin.any():
            continue
        d = float(np.max(np.abs(a[fin] - b[fin])))
        scale = float(np.max(np.abs(a[fin])))
        worst_abs = max(worst_abs, d)
        worst_rel = max(worst_rel, d / scale if scale else d)
    if not worst_abs:
        return ""
    return f" (max |diff| {worst_abs:.1e}, {worst_rel:.1e} of max |ref|)"


def run_in(tree, path, names):
    env = dict(os.environ, PYTHONPATH=tree)
    subprocess.run([sys.executable, os.path.abspath(__file__), "--dump",
                    path, "--only", *names], env=env, check=True,
                   cwd=tempfile.gettempdir())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", help="the reference checkout")
    ap.add_argument("--this", default=os.path.dirname(HERE))
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--dump", help=argparse.SUPPRESS)
    ap.add_argument("--keep", help="directory for the .npz files")
    a = ap.parse_args()
    names = a.only or list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        sys.exit(f"unknown cases {unknown}; known: {', '.join(CASES)}")
    if a.dump:
        dump(a.dump, names)
        return
    if not a.ref:
        sys.exit("--ref (the reference checkout) is required")
    tmp = a.keep or tempfile.mkdtemp(prefix="wc_identical_")
    os.makedirs(tmp, exist_ok=True)
    files = {}
    for label, tree in (("ref", a.ref), ("this", a.this)):
        files[label] = os.path.join(tmp, f"{label}.npz")
        run_in(os.path.abspath(tree), files[label], names)
    R, N = np.load(files["ref"]), np.load(files["this"])
    print(f"reference: {R['__file__']}\nthis:      {N['__file__']}")
    bad = 0
    for name in names:
        keys = sorted(k for k in R.files if k.startswith(name + "/"))
        diffs = [k.split("/", 1)[1] for k in keys
                 if k not in N.files or not np.array_equal(R[k], N[k])]
        diffs += [k.split("/", 1)[1] for k in N.files
                  if k.startswith(name + "/") and k not in R.files]
        status = "identical" if not diffs else "DIFFERS in " + ", ".join(
            diffs) + _sizes(R, N, [f"{name}/{d}" for d in diffs])
        what = (f"y{R[name + '/y'].shape} success="
                f"{bool(R[name + '/success'])}" if name + "/y" in R.files
                else f"{len(keys)} arrays")
        print(f"{name:24s} {what}: {status}")
        bad += bool(diffs)
    print(f"{len(names) - bad} of {len(names)} cases bit-identical")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
