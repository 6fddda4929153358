"""
Consensus over sampled, lossy links: a Monte Carlo over seeds
=============================================================

Ten integrator agents on a two-way ring run the consensus protocol
:math:`\\dot x_i = \\sum_j (w_{ji}(t) - x_i(t))`, where :math:`w_{ji}` is
what node i last received from node j.  With a constant 0.3 s delay the
paper's Theorem 2 guarantees agreement for any delay.  Real links sample:
here every link sends :math:`x_j` every 0.1 s, a packet arrives 0.3 s
later, and each packet is lost with probability 0.2; the receiver holds
the last value it got.  No theorem of the paper covers this, so
``certify`` says so, and we *measure*: one run per seed of the losses,
through ``wc.sweep``.
"""

import numpy as np
import matplotlib.pyplot as plt
import wavecontrol as wc

n, PERIOD, DELAY, LOSS = 10, 0.1, 0.3, 0.2
ring = wc.ring_graph(n)
L = wc.Network(ring).nlinks                      # 20 directed links
x0 = np.cos(2 * np.pi * np.arange(n) / n) + np.arange(n) / n
t = np.linspace(0, 30, 301)


def network(seed=None, loss=LOSS):
    """The ring; every link sampled, with its own losses drawn from one
    seed (one law spanning the links)."""
    if seed is None:
        return wc.Network(ring, delays=DELAY)
    link = wc.sampled(PERIOD, delay=DELAY, loss=loss, seed=seed, size=L)
    return wc.Network(ring, delays=link)


# %%
# What the theorems cover
# -----------------------

print(wc.certify(network()).theorem)             # constant delays
cert = wc.certify(network(seed=0))
print(cert.notes[-1])
assert wc.certify(network()).holds and cert.theorem is None

# %%
# One run per seed
# ----------------
# ``wc.sweep`` runs the points (here in this process; ``backend='local'``
# or ``'dask'`` spread them over processes or a cluster, with the same
# table).  Each point returns the final spread and the realised fraction
# of lost packets.


def run_spread(net):
    r = net.simulate(t, initial_state=x0)
    return float(np.ptp(r.outputs[:, -1]))


def run(seed):
    net = network(seed)
    link = net.link_timing[0].law
    return {"spread": run_spread(net),
            "lost": link.realise(0.0, t[-1]).lost_fraction}


table = wc.sweep(run, {"seed": list(range(8))}, backend="serial")
print(table)
# 8 seeds x 20 links x ~300 packets: the mean realised loss within five
# binomial standard errors of the probability
se = np.sqrt(LOSS * (1 - LOSS) / (8 * L * t[-1] / PERIOD))
assert abs(table.lost.mean() - LOSS) < 5 * se
# measured, not certified: every seed agrees to 1 % of the initial spread
# of 1.9 by t = 30 s, and more slowly than the same links without loss
lossless = run_spread(network(seed=0, loss=0.0))
print(f"spread at 30 s without loss {lossless:.2e}; with: "
      f"{table.spread.min():.2e} to {table.spread.max():.2e}")
assert (table.spread < 0.01 * np.ptp(x0)).all()
assert (table.spread > lossless).all()

# %%
# The agreement error over time
# -----------------------------
# The constant delay, the same links sampled without loss, and two seeds
# of the lossy links: losses slow the agreement down.

fig, ax = plt.subplots(figsize=(7, 4))
cases = [("constant 0.3 s delay", network()),
         ("sampled, no loss", network(seed=0, loss=0.0)),
         ("sampled, 20 % loss (seed 0)", network(seed=0)),
         ("sampled, 20 % loss (seed 1)", network(seed=1))]
for label, net in cases:
    r = net.simulate(t, initial_state=x0)
    ax.semilogy(r.time, wc.agreement_error(r)[0], label=label)
ax.set_xlabel("time $t$ [s]")
ax.set_ylabel(r"spread $\max_{ij} |x_i - x_j|$")
ax.legend()
ax.set_title("Ring of 10 agents over sampled, lossy links")
plt.show()
