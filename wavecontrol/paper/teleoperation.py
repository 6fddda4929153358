"""Bilateral teleoperation through scattering (wave) variables.

A master mass pushed by an operator, a slave mass against a stiff wall, and
a communication delay T each way.  Through the scattering channel
(Niemeyer & Slotine), u = (b xdot + F)/sqrt(2b), v = (b xdot - F)/sqrt(2b),
the channel is passive whatever T: the energy it stores never becomes
negative and the operator's force reaches the wall.  The classic direct
force feedback (master position and velocity to a PD-controlled slave, the
wall force back to the master, both delayed by the same T) goes unstable.

    master:  m xm'' = Fh + tau21 - B xm'
    slave:   m xs'' = tau12 - Kw xs - (Bw + B) xs'      (in contact, wall at 0)

Run:  wavecontrol run teleoperation --out out/
"""

import numpy as np
import control as ct

import wavecontrol as wc
from ..waves.channels import couple, wave_channel
from ..waves.energy import channel_energy

M, B = 1.0, 2.0            # masses (kg), damping of each device (N s/m)
KW, BW = 400.0, 2.0        # wall stiffness (N/m) and damping
F0 = 5.0                   # operator force (N), reached after 2 s
KP, KD = 100.0, 20.0       # slave PD of the direct force feedback


def operator_force(t):
    return F0 * (0.5 - 0.5 * np.cos(np.pi * t / 2)) if t < 2 else F0


def master(name="master", damping=B):
    """The master mass pushed by the operator (inputs tau, Fh)."""
    return ct.nlsys(
        lambda t, s, u, p: [s[1], (u[1] + u[0] - damping * s[1]) / M],
        None, states=["x", "v"], inputs=["tau", "Fh"], outputs=["x", "v"],
        name=name)


def slave(name="slave"):
    return ct.nlsys(
        lambda t, s, u, p: [s[1], (u[0] - KW * s[0] - (BW + B) * s[1]) / M],
        lambda t, s, u, p: [s[0], s[1], KW * s[0] + BW * s[1]],
        states=["x", "v"], inputs=["tau"], outputs=["x", "v", "Fe"],
        name=name)


def wave_teleoperation(T, b):
    """Both sides velocity in, force out; the channel reads the velocity."""
    ch = wave_channel("scattering", 1.0, 1.0, T12=T, T21=T, b=b)
    return couple(master(), slave(), ch, x1="v", x2="v")


def direct_force_feedback(T):
    m = ct.nlsys(lambda t, s, u, p: [s[1], (u[1] - u[0] - B * s[1]) / M],
                 None, states=["x", "v"], inputs=["Fr", "Fh"],
                 outputs=["x", "v"], name="master")

    def supd(t, s, u, p):
        fc = KP * (u[0] - s[0]) + KD * (u[1] - s[1])
        return [s[1], (fc - KW * s[0] - (BW + B) * s[1]) / M]
    s = ct.nlsys(supd, lambda t, s, u, p: [s[0], KW * s[0] + BW * s[1]],
                 states=["x", "v"], inputs=["xm", "vm"], outputs=["x", "Fe"],
                 name="slave")
    fwd = wc.delay(T, inputs=["xm", "vm"], outputs=["xmd", "vmd"], name="fwd")
    bwd = wc.delay(T, inputs=["Fe"], outputs=["Fed"], name="bwd")
    return wc.interconnect(
        [m, s, fwd, bwd],
        connections=[["fwd.xm", "master.x"], ["fwd.vm", "master.v"],
                     ["slave.xm", "fwd.xmd"], ["slave.vm", "fwd.vmd"],
                     ["bwd.Fe", "slave.Fe"], ["master.Fr", "bwd.Fed"]],
        inplist=["master.Fh"], inputs=["Fh"],
        outlist=["master.x", "slave.x", "slave.Fe"],
        outputs=["xm", "xs", "Fe"], name="direct")


NAME = "teleoperation"
TITLE = ("Teleoperation: scattering wave channel stays passive where direct "
         "force feedback goes unstable")


def run(out, quick=False, fmt="png", T=0.2, b=10.0):
    from . import Claim, Result
    from ._plot import REF, TIME, ZERO, figure, save
    res = Result(NAME)
    t = np.linspace(0, 12, 1201 if quick else 2401)
    sys = wave_teleoperation(T, b)
    r = wc.simulate(sys, t, inputs=lambda s: [operator_force(s)])
    E = channel_energy(r, sys)
    y = dict(zip(r.output_labels, np.asarray(r.y)))
    fe = y["slave_Fe"]
    res.claims.append(Claim(
        NAME, f"wave channel (T = {T:g} s each way): passive, the stored "
        "energy never becomes negative", f"min stored energy "
        f"{E.min_energy:.1e} J, final {E.energy[-1]:.4f} J (closed form "
        f"2 T F^2/(4 b) = {2 * T * F0 ** 2 / (4 * b):.4f} J)",
        bool(E.min_energy > -1e-9 and abs(
            E.energy[-1] - 2 * T * F0 ** 2 / (4 * b)) < 1e-3)))
    res.claims.append(Claim(
        NAME, "the operator's force reaches the wall",
        f"wall force {fe[-1]:.4f} N at 12 s (operator {F0:g} N)",
        abs(fe[-1] - F0) < 1e-2))
    td = np.linspace(0, 4, 801)
    rd = wc.simulate(direct_force_feedback(T), td,
                     inputs=lambda s: [operator_force(s)], max_abs=1e4)
    fd = np.asarray(rd.y)[rd.output_labels.index("Fe")]
    err = np.abs(fd - np.array([operator_force(s) for s in rd.time]))
    env = [np.max(err[(rd.time >= a) & (rd.time < a + 0.5)], initial=0.0)
           for a in (0.5, 1.0, 1.5)]
    res.claims.append(Claim(
        NAME, "direct force feedback with the same delay goes unstable",
        f"max |Fe - Fh| on [0.5, 1), [1, 1.5), [1.5, 2) s: {env[0]:.3g}, "
        f"{env[1]:.3g}, {env[2]:.3g} N", env[0] < env[1] < env[2]))
    r0 = wc.simulate(direct_force_feedback(0.0), td,
                     inputs=lambda s: [operator_force(s)])
    f0 = np.asarray(r0.y)[r0.output_labels.index('Fe')][-1]
    res.claims.append(Claim(
        NAME, "direct force feedback without delay is stable",
        f"wall force {f0:.4f} N at 4 s", abs(f0 - F0) < 1e-2))

    fig, axs = figure(2, 2, width=10, height=6.5, sharey=False)
    ax = axs[0, 0]
    ax.plot(r.time, y["master_x"], label="master $x_m$")
    ax.plot(r.time, y["slave_x"], label="slave $x_s$ (wall at 0)")
    ax.set_ylabel(r"position $x$ [m]")
    ax.set_title("Positions")
    ax = axs[0, 1]
    ax.plot(r.time, [operator_force(s) for s in r.time], **REF,
            label="operator $F_h$")
    ax.plot(r.time, fe, label="wall force $F_e$")
    ax.plot(r.time, -y["tau21[0]"], label=r"force felt at the master "
            r"$-\tau_{21}$")
    ax.set_ylabel(r"force $F$ [N]")
    ax.set_title("Forces")
    ax = axs[1, 0]
    ax.plot(E.time, E.energy, label="stored in the channel")
    ax.axhline(0, **ZERO)
    ax.set_ylabel(r"energy $E$ [J]")
    ax.set_title("Channel energy (never negative)")
    ax = axs[1, 1]
    ax.semilogy(rd.time, np.maximum(err, 1e-6), "C3",
                label=f"direct force feedback, $T = {T:g}$ s")
    early = r.time <= 4
    fh = np.array([operator_force(s) for s in r.time[early]])
    ax.semilogy(r.time[early], np.maximum(np.abs(fe[early] - fh), 1e-6), "C0",
                label="wave channel, same $T$")
    ax.set_ylabel(r"force error $|F_e - F_h|$ [N]")
    ax.set_title("Force error: direct force feedback grows")
    for a in axs.flat:
        a.set_xlabel(TIME)
        a.legend()
    res.figures.append(save(
        fig, out, "teleoperation", "Teleoperation through a scattering "
        f"wave channel, $T = {T:g}$ s each way, $b = {b:g}$", fmt))
    return res
