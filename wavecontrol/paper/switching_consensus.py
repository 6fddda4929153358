"""Extension (beyond the paper): consensus under switching topologies, with
and without delays.

The paper's integrator agents x_i' = sum_j k (x_j(t - T_ji) - x_i), k = 1,
n = 8, on three connected symmetric graphs: a ring, a chain and a 2 x 4
lattice, each with its own link delays (drawn uniformly in [0.2, 0.8] s
per link and direction, a seed per mode).  The graph switches at random
every 2 s (seeded, `wavecontrol.random_schedule`).

- Each mode alone meets Theorem 3 (any constant delays), but no theorem of
  the paper covers the switching with delays (`wavecontrol.certify` says
  so); the simulation shows agreement anyway.
- Without delays every mode meets Theorem 2 in the same metric, which is
  kept under arbitrary switching: |x - mean x(0)| <= exp(-lambda t)
  |x(0) - mean x(0)|, lambda the least algebraic connectivity of the modes.

Run:  wavecontrol run switching_consensus --out out/
"""

import numpy as np

import wavecontrol as wc

NAME = "switching_consensus"
TITLE = ("Consensus under switching topologies (ring, chain, lattice), with "
         "and without delays")

N, GAIN, DWELL, T_END = 8, 1.0, 2.0, 40.0
SCHEDULE_SEED, X0_SEED = 4, 5


def graphs():
    return [("ring", wc.ring_graph(N)), ("chain", wc.chain_graph(N)),
            ("2 x 4 lattice", wc.lattice_graph(2, 4))]


def switching(delayed, t_end=T_END):
    """The switching network (delays in [0.2, 0.8] s, or none)."""
    sched = wc.random_schedule(3, DWELL, t_end, seed=SCHEDULE_SEED)
    modes = [wc.consensus_network(g, gain=GAIN, delays=(
        ("uniform", 0.2, 0.8, q + 1) if delayed else None))
        for q, (_, g) in enumerate(graphs())]
    return wc.SwitchingNetwork(modes, sched, name="delayed" if delayed
                               else "delay-free")


def run(out, quick=False, fmt="png"):
    from . import Claim, Result
    from ._plot import REF, TIME, figure, save, state_label

    res = Result(NAME)
    x0 = np.random.default_rng(X0_SEED).uniform(-10, 10, N)
    T = np.linspace(0, T_END, 401 if quick else 2001)
    names = [nm for nm, _ in graphs()]

    # (a) the certificates: each delayed mode alone, and the switching
    sw = switching(True)
    mode_certs = [wc.certify(net) for net in sw.modes]
    cert = wc.certify(sw)
    dmin = min(float(net.link_delays.min()) for net in sw.modes)
    dmax = max(float(net.link_delays.max()) for net in sw.modes)
    per_mode = ", ".join(f"{nm}: {c.theorem} {'holds' if c.holds else 'fails'}"
                         for nm, c in zip(names, mode_certs))
    res.claims.append(Claim(
        NAME, "with delays, each mode alone is certified but no theorem of "
        "the paper covers the switching (wc.certify)",
        f"switching: theorem {cert.theorem}; modes ({per_mode}); link delays "
        f"in [{dmin:.2f}, {dmax:.2f}] s",
        bool(cert.theorem is None and not cert.holds
             and all(c.holds for c in mode_certs))))

    # (b) the delayed switching still agrees (simulated)
    r = sw.simulate(T, x0, rtol=1e-8, atol=1e-10)
    Y = np.asarray(r.outputs)
    spread = wc.agreement_error(r)[0]
    tol = 1e-4
    res.claims.append(Claim(
        NAME, f"with delays the switching network still reaches agreement "
        f"(spread max_ij abs(x_i - x_j) < {tol:g} at t = {T_END:g} s)",
        f"spread {spread[-1]:.1e} at t = {T_END:g} s after "
        f"{sw.schedule.switch_times.size} switches; agreement value "
        f"{Y[:, -1].mean():.4f} (average of x(0) {x0.mean():.4f})",
        bool(r.success and spread[-1] < tol)))

    # (c) delay-free: certified in a common metric, the bound holds
    sw0 = switching(False)
    cert0 = wc.certify(sw0)
    lam = next(c.value for c in cert0.conditions
               if c.name.startswith("common metric"))
    # the certified rate, recomputed: least lambda_2 of the modes' Laplacians
    lam_ref = min(np.sort(np.linalg.eigvalsh(
        GAIN * _laplacian(g)))[1] for _, g in graphs())
    r0 = sw0.simulate(T, x0, rtol=1e-10, atol=1e-12)
    Y0 = np.asarray(r0.outputs)
    e0 = np.linalg.norm(Y0 - x0.mean(), axis=0)
    bound = e0[0] * np.exp(-lam * T)
    ratio = float(np.max(e0 / bound))        # 1 at t = 0
    inner = float(np.max(e0[1:] / bound[1:]))
    res.claims.append(Claim(
        NAME, "without delays the same switching is certified ('Theorem 2 "
        "in a common metric') and norm(x(t) - mean x(0)) <= exp(-lambda t) "
        "norm(x(0) - mean x(0)) at all times",
        f"{cert0.theorem}: {cert0.holds}; lambda = {lam:.5f} (least "
        f"algebraic connectivity of the modes' Laplacians, recomputed "
        f"{lam_ref:.5f}); max error / bound {ratio:.6f} (1 at t = 0; "
        f"{inner:.4f} over t > 0); final mean - "
        f"average {Y0[:, -1].mean() - x0.mean():.1e}",
        bool(cert0.holds and str(cert0.theorem).startswith(
            "Theorem 2 in a common metric") and abs(lam - lam_ref) < 1e-9
            and ratio <= 1 + 1e-6)))

    fig, axs = figure(1, 3, width=14, height=4.2, sharey=False)
    sched = sw.schedule
    for ax, (title, YY) in zip(axs[:2], [("with delays", Y),
                                         ("without delays", Y0)]):
        for i, lab in enumerate(r.output_labels):
            ax.plot(T, YY[i], lw=1.0, label=state_label(lab))
        for ts in sched.switch_times:
            ax.axvline(ts, color="0.6", lw=0.5, ls=":")
        ax.axhline(x0.mean(), **REF, label=r"average of $x_i(0)$")
        ax.set_xlim(0, 16)
        ax.set_ylabel(r"$x_i(t)$")
        ax.set_title(f"Node states, switching {title}\n(first 16 s; "
                     "dotted: switch times)")
    axs[1].legend(loc="upper right", ncol=3)
    ax = axs[2]
    ax.semilogy(T, np.maximum(np.linalg.norm(Y - Y[:, -1:].mean(), axis=0),
                              1e-16), "C3",
                label=r"with delays, $|x - \bar x(t_{end})|$")
    ax.semilogy(T, np.maximum(e0, 1e-16), "C0",
                label=r"without delays, $|x - \mathrm{mean}\,x(0)|$")
    ax.semilogy(T, bound, **REF, label=r"certified bound $e^{-\lambda t}"
                rf"|x(0) - \mathrm{{mean}}|$, $\lambda = {lam:.3f}$")
    for ts in sched.switch_times:
        ax.axvline(ts, color="0.6", lw=0.5, ls=":")
    ax.set_ylabel("agreement error")
    ax.set_title("Agreement error (log scale)")
    ax.legend(loc="lower left")
    for a in axs:
        a.set_xlabel(TIME)
    res.figures.append(save(
        fig, out, NAME, f"Extension (beyond the paper): consensus, $n = {N}$, "
        f"$k = {GAIN:g}$, switching among ring, chain and 2 x 4 lattice "
        f"(random, dwell {DWELL:g} s)", fmt))
    return res


def _laplacian(edges):
    """Laplacian of an undirected graph given as an edge list of labels
    1..N (unit weights), built directly from the edges."""
    Lap = np.zeros((N, N))
    for a, b in np.asarray(edges, dtype=int).reshape(-1, 2):
        i, j = a - 1, b - 1
        Lap[i, j] -= 1
        Lap[j, i] -= 1
        Lap[i, i] += 1
        Lap[j, j] += 1
    return Lap
