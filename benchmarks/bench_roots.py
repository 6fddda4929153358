"""Benchmark: rightmost characteristic roots of consensus networks.

    python benchmarks/bench_roots.py [--repeat 3] [--threads 1]

Cases (the paper's model x_i' = sum_j k (x_j(t - T_ji) - x_i(t)), k = 5,
Section 3.1):

1. the paper's 6-agent two-way chain, 10 directed links with distinct
   delays drawn around 0.5 s (uniform in [0.4, 0.6]);
2. a 200-agent two-way ring (200 states, 400 channels, 400 distinct delays
   in [0.4, 0.6]): the 20 rightmost roots;
3. the same ring with all delays 0.5 s, whose roots are known in closed form
   mode by mode (lambda + 2k = 2k cos(2 pi j / n) e^{-lambda tau}, Lambert
   W), as an accuracy reference for the large sparse solver.

Reported: wall time (best of --repeat), roots found, maximum relative
backward error (residual) and, for case 3, the maximum error against the
closed form.  BLAS threads are limited to --threads (default 1) because on
small shared machines multithreaded BLAS on small matrices is much slower.
"""

import argparse
import os
import sys
import time

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--repeat", type=int, default=3)
parser.add_argument("--threads", type=int, default=1)
args = parser.parse_args()
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, str(args.threads))

import numpy as np                      # noqa: E402  (after the env setup)
from scipy.special import lambertw      # noqa: E402

from wavecontrol.linear.system import LinearDelaySystem  # noqa: E402
from wavecontrol.linear.spectrum import characteristic_roots  # noqa: E402


def consensus(Adj, k, delays):
    n = Adj.shape[0]
    edges = [(i, j) for i in range(n) for j in range(n) if Adj[i, j]]
    B2 = np.zeros((n, len(edges)))
    C2 = np.zeros((len(edges), n))
    for c, (i, j) in enumerate(edges):
        B2[i, c] = k
        C2[c, j] = 1.0
    return LinearDelaySystem.from_matrices(
        -k * np.diag(Adj.sum(1)), None, B2, np.eye(n), C2, delays=delays)


def chain(n):
    A = np.zeros((n, n))
    for i in range(n - 1):
        A[i, i + 1] = A[i + 1, i] = 1
    return A


def ring(n):
    A = chain(n)
    A[0, -1] = A[-1, 0] = 1
    return A


def timed(f):
    best, out = np.inf, None
    for _ in range(args.repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def report(title, t, r, extra=""):
    print(f"{title}\n  time {t:.3f} s   roots {len(r.roots)}   "
          f"max residual {r.residuals.max():.1e}   N = {r.discretization}"
          f"   region Re >= {r.real_min:.4g}"
          f"{'' if r.complete else ' (not certified complete)'}{extra}")
    print(f"  rightmost: {r.roots[0]:.6g}"
          + (" (structural)" if r.structural[0] else "")
          + f", next {r.roots[1]:.6g}")


def main():
    rng = np.random.default_rng(2005)
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{os.cpu_count()} cpus, BLAS threads "
          f"{os.environ['OPENBLAS_NUM_THREADS']}\n")
    A6 = chain(6)
    tau6 = rng.uniform(0.4, 0.6, int(A6.sum()))
    net6 = consensus(A6, 5.0, tau6)
    t, r = timed(lambda: characteristic_roots(net6))
    report("1. paper 6-agent chain, 10 distinct delays, default region", t,
           r)
    t, r = timed(lambda: characteristic_roots(net6, num=10))
    report("   ... 10 rightmost", t, r)

    n = 200
    Ar = ring(n)
    taur = rng.uniform(0.4, 0.6, int(Ar.sum()))
    netr = consensus(Ar, 5.0, taur)
    t, r = timed(lambda: characteristic_roots(netr, num=20))
    report(f"2. {n}-agent ring, {int(Ar.sum())} distinct delays, 20 "
           "rightmost", t, r)

    tau0 = 0.5
    neq = consensus(Ar, 5.0, np.full(int(Ar.sum()), tau0))
    t, r = timed(lambda: characteristic_roots(neq, num=20))
    k = 5.0
    ex = []
    for j in range(n):
        c = 2 * k * np.cos(2 * np.pi * j / n)
        for br in range(-3, 4):
            ex.append(-2 * k + lambertw(c * tau0 * np.exp(2 * k * tau0), br)
                      / tau0)
    ex = np.array(ex)
    ex = ex[np.argsort(-ex.real)]
    err = max(np.min(np.abs(ex - z)) for z in r.roots)
    kth = r.roots.real.min()
    missing = sum(1 for e in ex[ex.real >= kth + 1e-9]
                  if np.min(np.abs(r.roots - e)) > 1e-8)
    report(f"3. {n}-agent ring, equal delays {tau0}, 20 rightmost", t, r,
           f"\n  max error vs Lambert W closed form {err:.1e}; closed-form "
           f"roots in the region not found: {missing}")


if __name__ == "__main__":
    main()
