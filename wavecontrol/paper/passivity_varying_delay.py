"""Extension (beyond the paper): a scattering channel under a time-varying
delay, with and without the sqrt(1 - tau') correction.

The paper's channels have constant delays.  With a delay tau(t) that varies,
a line that reads its entry at t - tau(t) compresses or stretches the wave
in time, and its energy balance no longer closes: the channel can give
out more energy than it was given (passivity is lost).  Scaling the
received wave by sqrt(1 - tau'(t)) (``correction=True``) restores it: the
energy leaving a line is then exactly the energy that entered it,
time-compressed, so the stored energy equals the energy in transit,
``sum over lines of int_{t - tau(t)}^t |v|^2 / 2 >= 0``.

    master:  m xm'' = Fh + tau21 - B xm'
    slave:   m xs'' = tau12 - K xs - B xs'

with m = 1, B = 0.5, K = 4, b = 1, tau(t) = 0.3 + 0.2 sin(4 t + pi/2) s
each way and an operator force Fh = sin(4 t).

Run:  wavecontrol run passivity_varying_delay --out out/
"""

import numpy as np
from scipy.interpolate import CubicSpline
import control as ct

import wavecontrol as wc
from ..waves.channels import couple, wave_channel
from ..waves.energy import channel_energy
from .teleoperation import master as _teleoperation_master

M, B, K = 1.0, 0.5, 4.0    # masses (kg), damping (N s/m), slave spring (N/m)
WAVE_B = 1.0               # wave impedance b
OMEGA, PHASE = 4.0, np.pi / 2
TAU0, TAU1 = 0.3, 0.2      # tau(t) = TAU0 + TAU1 sin(OMEGA t + PHASE)

NAME = "passivity_varying_delay"
TITLE = ("Scattering channel under a time-varying delay: the sqrt(1 - tau') "
         "correction keeps it passive")


def tau(t):
    return TAU0 + TAU1 * np.sin(OMEGA * t + PHASE)


def dtau(t):
    return TAU1 * OMEGA * np.cos(OMEGA * t + PHASE)


def operator_force(t):
    return np.sin(OMEGA * t)


def master(name="master"):
    """The teleoperation example's master with this entry's damping."""
    return _teleoperation_master(name, damping=B)


def slave(name="slave"):
    return ct.nlsys(
        lambda t, s, u, p: [s[1], (u[0] - K * s[0] - B * s[1]) / M],
        None, states=["x", "v"], inputs=["tau"], outputs=["x", "v"],
        name=name)


def teleoperation(correction):
    """Master and slave through a scattering channel whose two lines have
    the delay tau(t)."""
    law = wc.varying_delay(tau, max_delay=TAU0 + TAU1,
                           min_delay=TAU0 - TAU1, derivative=dtau)
    ch = wave_channel("scattering", 1.0, 1.0, T12=law, T21=law, b=WAVE_B,
                      correction=correction)
    return couple(master(), slave(), ch, x1="v", x2="v")


def energy_in_transit(t, sent):
    """sum over the lines of int_{t - tau(t)}^t |v|^2 / 2, from the sent
    waves `sent` (rows, on the times t; zero before t[0], the lines start
    empty), by the antiderivative of a cubic spline of |v|^2 / 2."""
    out = np.zeros_like(t)
    lo = np.maximum(t - tau(t), t[0])
    for v in sent:
        A = CubicSpline(t, 0.5 * v ** 2).antiderivative()
        out += A(t) - A(lo)
    return out


def run(out, quick=False, fmt="png"):
    from . import Claim, Result
    from ._plot import REF, TIME, ZERO, figure, save

    res = Result(NAME)
    t_end = 10.0 if quick else 15.0
    t = np.linspace(0, t_end, 2001 if quick else 6001)
    E, transit = {}, {}
    for corr in (True, False):
        sys = teleoperation(corr)
        r = wc.simulate(sys, t, inputs=lambda s: [operator_force(s)])
        E[corr] = channel_energy(r, sys)
        y = dict(zip(r.output_labels, np.asarray(r.y)))
        transit[corr] = energy_in_transit(t, [y["v12[0]"], y["v21[0]"]])
    scale = float(np.max(transit[True]))
    dev = float(np.max(np.abs(E[True].energy - transit[True])))
    rtol = 1e-3
    res.claims.append(Claim(
        NAME, "with the sqrt(1 - tau') correction the channel stays passive: "
        "the stored energy never becomes negative and equals the energy in "
        "transit sum_lines int_{t-tau(t)}^t v^2/2 (computed from the sent "
        f"waves), to {rtol:g} of its peak",
        f"min stored energy {E[True].min_energy:.1e} J; max abs(stored - in "
        f"transit) {dev:.2e} J = {dev / scale:.1e} of the peak "
        f"{scale:.4f} J", bool(E[True].min_energy > -1e-9
                               and dev < rtol * scale)))
    mn = E[False].min_energy
    dev0 = float(np.max(np.abs(E[False].energy - transit[False])))
    res.claims.append(Claim(
        NAME, "without the correction passivity is lost: the stored energy "
        "goes negative (the channel gives out energy it was not given)",
        f"min stored energy {mn:.4f} J at t = "
        f"{t[np.argmin(E[False].energy)]:.2f} s (the corrected run's "
        f"quadrature error: {dev:.1e} J); max abs(stored - in transit) "
        f"{dev0:.3f} J", bool(mn < -max(1e-3, 100 * dev))))

    fig, axs = figure(1, 2, width=11, height=4, sharey=False)
    ax = axs[0]
    ax.plot(t, E[True].energy, "C0", label=r"with $\sqrt{1 - \tau'}$ "
            "correction")
    ax.plot(t, transit[True], **REF, label=r"in transit, "
            r"$\sum \int_{t-\tau}^{t} |v|^2/2$")
    ax.plot(t, E[False].energy, "C3", label="without correction")
    ax.axhline(0, **ZERO)
    ax.set_ylabel(r"stored energy $E$ [J]")
    ax.set_title("Channel energy")
    ax = axs[1]
    ax.plot(t, tau(t), "C2", label=r"$\tau(t)$")
    ax.plot(t, dtau(t), "C4", lw=0.8, label=r"$\tau'(t)$")
    ax.axhline(0, **ZERO)
    ax.set_ylabel(r"delay $\tau$ [s], rate $\tau'$")
    ax.set_title(r"Delay $\tau(t) = 0.3 + 0.2 \sin(4t + \pi/2)$, each way")
    for a in axs:
        a.set_xlabel(TIME)
        a.legend(loc="lower left" if a is axs[0] else "upper right")
    res.figures.append(save(
        fig, out, NAME, "Extension (beyond the paper): scattering channel "
        "with a time-varying delay, $b = 1$, $F_h = \\sin 4t$", fmt))
    return res
