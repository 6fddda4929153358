"""Extension (beyond the paper): teleoperation through sampled, lossy lines.

The teleoperation example (master, slave against a stiff wall, scattering
channel with b = 10, T = 0.2 s each way: `paper.teleoperation`), with each
line a network link: the wave sent every 10 ms, delivered after 0.2 s,
each packet lost with probability 0.1 (independently, seeded); the return
line's clock is offset by half a period.  On a lost packet the receiver
outputs a zero wave until the next packet (``on_loss='zero'``), or holds
the last one (``on_loss='hold'``).

A zero wave carries no energy, so with 'zero' the channel cannot give out
more than it was given: its stored energy stays >= the energy in transit
(the waves sent but not yet due), the surplus being the energy of the lost
packets, which the channel absorbs.  A held packet re-emits energy that
was sent once: 'hold' has no such guarantee (its stored energy is only
measured here).

Run:  wavecontrol run lossy_teleoperation --out out/
"""

import numpy as np
from scipy.interpolate import CubicSpline

import wavecontrol as wc
from ..waves.channels import couple, wave_channel
from ..waves.energy import channel_energy
from .teleoperation import F0, master, operator_force, slave

NAME = "lossy_teleoperation"
TITLE = ("Teleoperation through sampled lossy lines (10 ms packets, 10 % "
         "loss): zero wave or hold on a lost packet")

T, WAVE_B = 0.2, 10.0          # delay of each packet (s), wave impedance
PERIOD, LOSS = 0.01, 0.1       # sampling period (s), loss probability
OFFSET21 = PERIOD / 2          # the return line's clock offset
SEED12, SEED21 = 1, 101


def lines(on_loss):
    """The two sampled lossy lines (1 -> 2, 2 -> 1)."""
    return (wc.sampled(PERIOD, delay=T, loss=LOSS, on_loss=on_loss,
                       seed=SEED12),
            wc.sampled(PERIOD, delay=T, loss=LOSS, on_loss=on_loss,
                       seed=SEED21, offset=OFFSET21))


def lossy_teleoperation(on_loss):
    """`paper.teleoperation`'s master and slave through a scattering
    channel whose lines are sampled and lossy."""
    l12, l21 = lines(on_loss)
    ch = wave_channel("scattering", 1.0, 1.0, T12=l12, T21=l21, b=WAVE_B)
    return couple(master(), slave(), ch, x1="v", x2="v")


def last_send(t, offset):
    """The newest send time whose packet is due (sent + T <= t)."""
    return offset + PERIOD * np.floor((t - T - offset) / PERIOD + 1e-9)


def energy_in_transit(t, sent, offsets):
    """sum over the lines of int_{s(t)}^t |v|^2 / 2, s(t) the newest send
    time due by t: the energy sent that has not yet been due at the
    receiver (from the sent waves, zero before t[0]), by the antiderivative
    of a cubic spline of |v|^2 / 2."""
    out = np.zeros_like(t)
    for v, off in zip(sent, offsets):
        A = CubicSpline(t, 0.5 * v ** 2).antiderivative()
        out += A(t) - A(np.clip(last_send(t, off), t[0], None))
    return out


def observed_losses(t, sent, received, offset):
    """(lost, total): the packets due inside the run that carried a
    non-zero wave, and those of them whose slot (arrival to next arrival)
    shows a received wave of exactly zero at its midpoint: read off the
    simulated waves on the grid `t` of half periods (which holds the send
    times and the slots' midpoints)."""
    dt = t[1] - t[0]
    send = offset + PERIOD * np.arange(int((t[-1] - T - offset) / PERIOD))
    ks = np.rint((send - t[0]) / dt).astype(int)
    km = np.rint((send + T + PERIOD / 2 - t[0]) / dt).astype(int)
    ok = (ks >= 0) & (km < t.size)
    ks, km = ks[ok], km[ok]
    assert np.allclose(t[km], send[ok] + T + PERIOD / 2, rtol=0,
                       atol=1e-6 * dt)
    carried = sent[ks] != 0.0          # (the waves are 0 until pushed)
    return (int(np.sum(carried & (received[km] == 0.0))),
            int(np.sum(carried)))


def run(out, quick=False, fmt="png"):
    from . import Claim, Result
    from ._plot import REF, TIME, ZERO, figure, save

    res = Result(NAME)
    t_end = 5.0 if quick else 12.0
    # a grid of half periods: the slots' midpoints are on it
    t = np.linspace(0, t_end, int(round(t_end / (PERIOD / 2))) + 1)
    E, y, transit = {}, {}, {}
    for mode in ("zero", "hold"):
        sys = lossy_teleoperation(mode)
        r = wc.simulate(sys, t, inputs=lambda s: [operator_force(s)])
        E[mode] = channel_energy(r, sys)
        y[mode] = dict(zip(r.output_labels, np.asarray(r.y)))
        transit[mode] = energy_in_transit(
            t, [y[mode]["v12[0]"], y[mode]["v21[0]"]], [0.0, OFFSET21])
    Ez, tz = E["zero"].energy, transit["zero"]
    peak = float(np.max(tz))
    gap = float(np.min(Ez - tz))
    rtol = 1e-3
    res.claims.append(Claim(
        NAME, "zero wave on a lost packet: the channel stays passive, its "
        "stored energy never below the energy in transit sum_lines "
        "int_{s(t)}^t v^2/2 (from the sent waves; to "
        f"{rtol:g} of its peak), so never negative",
        f"min stored energy {E['zero'].min_energy:.1e} J; min (stored - in "
        f"transit) {gap:.1e} J (peak in transit {peak:.3f} J); at "
        f"{t_end:g} s stored {Ez[-1]:.3f} J, in transit {tz[-1]:.3f} J: "
        f"{Ez[-1] - tz[-1]:.3f} J absorbed from lost packets",
        bool(E["zero"].min_energy > -1e-9 and gap > -rtol * peak)))

    fe = y["zero"]["slave_Fe"]
    last = t >= t_end - 2.0
    mean, dev = float(fe[last].mean()), float(np.max(np.abs(fe[last] - F0)))
    ftol = 0.05
    res.claims.append(Claim(
        NAME, "zero wave on a lost packet: the operator's force still "
        f"reaches the wall (mean wall force over the last 2 s within "
        f"{ftol:.0%} of the operator's {F0:g} N)",
        f"mean {mean:.3f} N ({(mean - F0) / F0:+.1%}), dips to "
        f"{fe[last].min():.2f} N at lost packets (max abs(Fe - Fh) {dev:.2f} "
        f"N); with hold: mean {y['hold']['slave_Fe'][last].mean():.4f} N",
        abs(mean - F0) < ftol * F0))

    lost, total = 0, 0
    for snt, rcv, off in (("v12[0]", "u12[0]", 0.0),
                          ("v21[0]", "u21[0]", OFFSET21)):
        a, b = observed_losses(t, y["zero"][snt], y["zero"][rcv], off)
        lost, total = lost + a, total + b
    p = lost / total
    se = np.sqrt(LOSS * (1 - LOSS) / total)
    drawn = [ln.realise(0.0, t_end).lost_fraction for ln in lines("zero")]
    res.claims.append(Claim(
        NAME, f"the realised loss fraction is the nominal {LOSS:.0%} within "
        "3 binomial standard errors (losses seen as zero waves at the "
        "receivers, among the packets carrying a non-zero wave)",
        f"{lost} of {total} packets lost: {p:.2%} +- {se:.2%} (the "
        f"lines' draws: {drawn[0]:.2%}, {drawn[1]:.2%})",
        bool(abs(p - LOSS) < 3 * se)))

    Eh, th = E["hold"].energy, transit["hold"]
    res.claims.append(Claim(
        NAME, "hold on a lost packet (no passivity guarantee): measured, "
        "the stored energy stays >= 0 in this run",
        f"min stored energy {E['hold'].min_energy:.1e} J; min (stored - in "
        f"transit) {float(np.min(Eh - th)):.1e} J (with zero wave "
        f"{gap:.1e} J); at {t_end:g} s stored {Eh[-1]:.3f} J",
        bool(E["hold"].min_energy > -1e-9)))

    fig, axs = figure(1, 3, width=14, height=4.2, sharey=False)
    ax = axs[0]
    ax.plot(t, [operator_force(s) for s in t], **REF, label="operator $F_h$")
    ax.plot(t, fe, "C0", lw=0.8, label="wall force $F_e$, zero on loss")
    ax.plot(t, y["hold"]["slave_Fe"], "C1", label="wall force $F_e$, hold")
    ax.set_ylabel(r"force $F$ [N]")
    ax.set_title("Forces")
    ax = axs[1]
    ax.plot(t, Ez, "C0", label="stored, zero on loss")
    ax.plot(t, tz, **REF, label=r"in transit, $\sum \int_{s(t)}^{t} "
            r"|v|^2/2$ (zero)")
    ax.plot(t, Eh, "C1", label="stored, hold")
    ax.axhline(0, **ZERO)
    ax.set_ylabel(r"channel energy $E$ [J]")
    ax.set_title("Channel energy (never negative with zero waves)")
    ax = axs[2]
    win = (t >= t_end - 1.0)
    ax.plot(t[win], y["zero"]["u12[0]"][win], "C0", lw=0.8,
            label="zero on loss")
    ax.plot(t[win], y["hold"]["u12[0]"][win], "C1", lw=0.8, label="hold")
    ax.axhline(0, **ZERO)
    ax.set_ylabel(r"received wave $u_{12}$ [$\sqrt{\mathrm{W}}$]")
    ax.set_title("Wave received by the slave (last 1 s)")
    for a in axs:
        a.set_xlabel(TIME)
        a.legend(loc="lower right" if a is axs[0] else "best")
    res.figures.append(save(
        fig, out, NAME, "Extension (beyond the paper): teleoperation through "
        f"sampled lines ({PERIOD * 1e3:g} ms, $T = {T:g}$ s, "
        f"{LOSS:.0%} loss), $b = {WAVE_B:g}$", fmt))
    return res
