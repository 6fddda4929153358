"""PID tuning of delayed plants (`pid_tune`, with `PIDTuning` and
`ProcessModel`).

Two kinds of rules:

* **Model rules** on a first- or second-order-plus-dead-time model
  ``K e^{-sL} / ((T1 s + 1)(T2 s + 1))`` computed from the exact plant:
  SIMC (Skogestad 2003), AMIGO (Astrom and Hagglund 2004) and the
  Ziegler-Nichols step-response rule; the Ziegler-Nichols ultimate-cycle
  rule on the ultimate gain Ku and period Pu, found exactly at the first
  -180 deg crossover of the plant (`wavecontrol.allmargin`).
* **MIGO**: the PI controller of largest integral gain whose loop has a
  maximum sensitivity Ms at most a target (Astrom, Panagopoulos and
  Hagglund 1998), optionally with Mt too (the loop kept outside the
  circle containing the Ms and Mt circles), on the exact frequency
  response.

The model (`ProcessModel`) is read off exactly when the plant is one
(``K e^{-sL} / (T s + 1)`` or with two real lags); otherwise it is fitted,
by Skogestad's half rule when the plant is ``R(s) e^{-sL}`` with R
rational of real stable poles (and right-half-plane zeros at most), else
by matching the exact response at DC and at the phase crossover (so that
the model has the plant's Ku and Pu).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
import scipy.optimize as opt
import control as ct

from ..core.arrays import positive_float
from ..core.delaysys import feedback as wc_feedback
from .lft import _LFT, _check_kwargs
from .frequency import _features
from .channel_graph import _path_delays
from .count import count_roots
from .loop_margin import AllMargins, allmargin
from .sensitivity import Sensitivity, _linear_lft, sensitivity
from .norms import linfnorm

__all__ = ["pid_tune", "process_model", "PIDTuning", "ProcessModel"]

_RULES = ("simc", "amigo", "zn", "zn_step", "migo")
_TYPES = ("PI", "PID")
_FITS = ("auto", "half_rule", "phase_crossover")
_REAL = 1e-3            # relative imaginary part of a root taken as real


@dataclass
class ProcessModel:
    """First- or second-order-plus-dead-time model of a plant.

    ``K e^{-sL} / ((T1 s + 1)(T2 s + 1))``; ``T2 == 0`` for a first-order
    model.

    Attributes
    ----------
    K, T1, T2, L : float
        Gain, time constants and dead time (s).
    method : str
        'exact' (the plant is this model), 'half rule' (Skogestad's, on
        the plant's rational part) or 'phase crossover' (the response
        matched at omega = 0 and at the first -180 deg crossover).
    """
    K: float
    T1: float
    T2: float
    L: float
    method: str

    @property
    def T(self) -> float:
        """The first-order time constant T1."""
        return self.T1

    def __repr__(self) -> str:
        lag = f"({self.T1:.6g} s + 1)" + (
            f"({self.T2:.6g} s + 1)" if self.T2 else "")
        return (f"ProcessModel({self.K:.6g} e^(-{self.L:.6g} s) / {lag}, "
                f"{self.method})")


@dataclass(repr=False)
class PIDTuning:
    """A tuned PI or PID controller with its loop's margins.

    Attributes
    ----------
    controller : control.TransferFunction
        ``kp + ki / s`` (PI) or ``kp + ki / s + kd s / (Tf s + 1)`` (PID,
        derivative filtered, ``Tf = Td / N``).
    kp, ki, kd : float
        Parallel-form gains.
    Kp, Ti, Td : float
        Standard (ideal) form: ``Kp (1 + 1 / (Ti s) + Td s)``.
    Tf : float
        Time constant of the derivative filter (0 for PI).
    rule, type : str
        The rule and the controller type.
    model : ProcessModel or None
        The model the rule used (None for 'zn' and 'migo').
    Ku, Pu : float
        Ultimate gain and period of the plant (nan when not computed).
    margins : AllMargins
        The loop's margins (`wavecontrol.allmargin` of ``P * C``).
    sensitivity : Sensitivity
        S, T and their peaks (`wavecontrol.sensitivity` of ``P * C``).
    Ms_target, Mt_target : float or None
        MIGO's constraints.
    note : str
        Remarks on the design (e.g. no derivative action from SIMC for a
        first-order model).
    """
    controller: Any
    kp: float
    ki: float
    kd: float
    Kp: float
    Ti: float
    Td: float
    Tf: float
    rule: str
    type: str
    model: Optional[ProcessModel]
    Ku: float
    Pu: float
    margins: AllMargins
    sensitivity: Sensitivity
    Ms_target: Optional[float] = None
    Mt_target: Optional[float] = None
    note: str = ""

    @property
    def Ms(self) -> float:
        """The loop's maximum sensitivity."""
        return self.sensitivity.Ms

    @property
    def stable(self) -> Optional[bool]:
        """Whether the closed loop is stable (None: undecided)."""
        return self.sensitivity.stable

    def __repr__(self) -> str:
        m = self.margins
        lines = [f"PIDTuning({self.rule.upper()} {self.type}: kp = "
                 f"{self.kp:.6g}, ki = {self.ki:.6g}, kd = {self.kd:.6g}",
                 f"  standard form Kp = {self.Kp:.6g}, Ti = "
                 f"{self.Ti:.6g} s, Td = {self.Td:.6g} s"
                 + (f", filter Tf = {self.Tf:.4g} s" if self.Tf else "")]
        if self.model is not None:
            lines.append(f"  model {self.model!r}")
        if math.isfinite(self.Ku):
            lines.append(f"  plant Ku = {self.Ku:.6g}, Pu = {self.Pu:.6g} s")
        lines.append(f"  loop: Ms = {self.Ms:.6g}"
                     + (f" (target {self.Ms_target:g})"
                        if self.Ms_target else "")
                     + (f", Mt = {self.sensitivity.Mt:.6g} (target "
                        f"{self.Mt_target:g})" if self.Mt_target else "")
                     + f", gain margin {m.gain_margin:.4g}, phase margin "
                     f"{m.phase_margin:.4g} deg, delay margin "
                     f"{m.delay_margin:.4g} s, stable = {self.stable}")
        if self.note:
            lines.append(f"  note: {self.note}")
        return "\n".join(lines) + ")"


# ---------------------------------------------------------------------------
# the plant: checks, rational part, ultimate point, model
# ---------------------------------------------------------------------------

def _plant_lft(P, who) -> _LFT:
    lft = _linear_lft(P, "P", who)
    if lft.nu != 1 or lft.ny != 1:
        raise ValueError(f"{who}: P must be SISO, got {lft.ny} outputs x "
                         f"{lft.nu} inputs; tune one loop at a time "
                         "(select it, e.g. P[0, 0])")
    if lft.dt:
        raise ValueError(f"{who}: P is discrete-time; tune the "
                         "continuous plant and discretise the controller, "
                         "or tune the discrete loop by other means")
    return lft.fold_zero_delays()


def _rational_part(lft: _LFT):
    """(R, L) when P = R(s) e^{-sL} with R rational (a control.TransferFunction
    of a minimal realisation), else None."""
    if lft.m == 0:
        L = 0.0
    else:
        tot = _path_delays(lft)
        if tot is None or len(tot) != 1:
            return None
        L = float(tot[0])
    z = lft.with_delays(np.zeros(lft.m)).fold_zero_delays()
    if not z.n:
        return ct.tf(float(z.D11[0, 0]), 1), L
    R = ct.tf(ct.ss(z.A, z.B1, z.C1, z.D11))
    return R.minreal(tol=1e-9), L


def _ultimate(P, lft):
    """(Ku, Pu, w180) at the first -180 deg crossover above 0."""
    m = allmargin(P)
    w = m.gm_frequencies
    pos = w > 0
    if not pos.any():
        raise ValueError("the plant's phase never reaches -180 deg (no "
                         "ultimate gain); use rule='simc', 'amigo' or "
                         "'migo'")
    i = int(np.argmin(np.where(pos, w, np.inf)))
    return float(m.gain_margins[i]), 2 * math.pi / float(w[i]), float(w[i])


def _dc_gain(lft):
    g = lft.transfer(np.zeros(1))[0, 0, 0]
    if not np.isfinite(g) or abs(g.imag) > 1e-9 * abs(g):
        raise ValueError("the plant has a pole at s = 0 "
                         "(integrating): the rules need a stable plant "
                         "with finite gain")
    return float(g.real)


def _check_stable_plant(P, who):
    rc = count_roots(P, progress=False)
    if rc.verdict != "stable":
        raise ValueError(
            f"{who}: the tuning rules need a stable plant, and P is "
            f"{rc.verdict} ({rc.count} root(s) right of the axis"
            + (", a root on it" if rc.verdict == "marginal" else "")
            + "); the rules (MIGO's search too) assume a stable process; "
            "stabilise it by an inner loop first")


def _clustered(x):
    """Real roots with each cluster (relative spread < `_REAL`, a multiple
    root split by rounding) replaced by its mean, which is accurate."""
    x = np.sort(np.asarray(x, float))
    out, start = np.empty_like(x), 0
    for i in range(1, x.size + 1):
        if i == x.size or abs(x[i] - x[i - 1]) > _REAL * abs(x[i]):
            out[start:i] = x[start:i].mean()
            start = i
    return out


def _half_rule(R, L, sopdt):
    """Skogestad's half rule on R(s) e^{-sL}: None unless R has real
    stable poles, no left-half-plane zeros and no feedthrough."""
    num, den = np.asarray(R.num[0][0], float), np.asarray(R.den[0][0],
                                                           float)
    scale = max(np.max(np.abs(num)), 1e-300)
    num = num[np.argmax(np.abs(num) > 1e-10 * scale):]
    den = den[np.argmax(np.abs(den) > 1e-10 * np.max(np.abs(den))):]
    poles, zeros = np.roots(den), np.roots(num) if num.size > 1 else []
    # a k-fold real root is computed to ~ eps^(1/k): roots within 1e-3
    # (relative) of the real axis are taken as real
    if num.size >= den.size or np.any(np.abs(np.imag(poles)) > _REAL *
                                      np.abs(poles)) or \
            np.any(np.real(poles) >= 0):
        return None
    zeros = np.asarray(zeros)
    if zeros.size and (np.any(np.abs(zeros.imag) > _REAL * np.abs(zeros))
                       or np.any(zeros.real < 0)):
        return None
    K = float(np.real(np.polyval(num, 0) / np.polyval(den, 0)))
    taus = sorted((-1.0 / p for p in _clustered(poles.real)),
                  reverse=True)
    theta = L + float(np.sum(1.0 / zeros.real)) if zeros.size else L
    exact = zeros.size == 0 and len(taus) <= (2 if sopdt else 1)
    taus = taus + [0.0] * 3
    if sopdt:
        T1, T2 = taus[0], taus[1] + taus[2] / 2
        theta += taus[2] / 2 + sum(taus[3:])
    else:
        T1, T2 = taus[0] + taus[1] / 2, 0.0
        theta += taus[1] / 2 + sum(taus[2:])
    return ProcessModel(K, T1, T2, theta, "exact" if exact else "half rule")


def _phase_fit(P, lft, sopdt):
    """Model matched at DC and at the first -180 deg crossover."""
    K = _dc_gain(lft)
    if K <= 0:
        raise ValueError("the plant's DC gain is not positive; the "
                         "phase-crossover fit needs K > 0 (tune -P and "
                         "negate the controller)")
    Ku, _, w = _ultimate(P, lft)
    g = 1.0 / Ku                      # |P(j w180)|
    ratio = K / g
    if sopdt:
        if ratio <= 1:
            raise ValueError("|P| at the phase crossover is not below the "
                             "DC gain: no SOPDT model matches")
        T = math.sqrt(ratio - 1) / w
        L = (math.pi - 2 * math.atan(w * T)) / w
        return ProcessModel(K, T, T, L, "phase crossover")
    if ratio <= 1:
        raise ValueError("|P| at the phase crossover is not below the DC "
                         "gain: no FOPDT model matches")
    T = math.sqrt(ratio ** 2 - 1) / w
    L = (math.pi - math.atan(w * T)) / w
    return ProcessModel(K, T, 0.0, L, "phase crossover")


def _model(P, lft, order, fit):
    """The model of `process_model` (arguments checked)."""
    sopdt = order == 2
    if fit != "phase_crossover":
        rp = _rational_part(lft)
        model = _half_rule(rp[0], rp[1], sopdt) if rp is not None else None
        if model is not None:
            return model
        if fit == "half_rule":
            raise ValueError(
                "the half rule needs P = R(s) e^{-sL} with R strictly "
                "proper, of real stable poles and no left-half-plane zeros; "
                "use fit='phase_crossover' (or 'auto')")
    return _phase_fit(P, lft, sopdt)


def process_model(P: Any, order: int = 1, fit: str = "auto") -> ProcessModel:
    """The FOPDT (``order=1``) or SOPDT (``order=2``) model of a stable
    plant that `pid_tune` uses.

    Parameters
    ----------
    P : LinearDelaySystem, DelaySystem or python-control LTI
        Stable SISO continuous plant with positive DC gain.
    order : int, optional
        1 (first order plus dead time, default) or 2 (second order).
    fit : {'auto', 'half_rule', 'phase_crossover'}, optional
        'auto': exact when the plant is such a model, else the half rule
        when it applies (``R(s) e^{-sL}``, R of real stable poles, no
        left-half-plane zero, strictly proper), else the phase-crossover
        fit.

    Returns
    -------
    ProcessModel

    Raises
    ------
    ValueError
        A bad `order` or `fit`; a MIMO, discrete, unstable or integrating
        plant, or one with a non-positive DC gain; a plant the chosen fit
        cannot model.

    Notes
    -----
    The half rule (Skogestad 2003): with the time constants sorted, T1 +
    T2 / 2 and L + T2 / 2 + T3 + ... (first order), or T1, T2 + T3 / 2
    and L + T3 / 2 + T4 + ... (second order); each right-half-plane zero
    z adds 1 / z to the delay.  Left-half-plane zeros are not handled by
    these rules here (their approximations are not implemented): such a
    plant is fitted at the phase crossover.  The phase-crossover fit is
    ``K e^{-sL} / (T s + 1)`` (or ``/ (T s + 1)^2``) with K the exact DC
    gain and T, L matching the exact response's modulus and phase at the
    first -180 deg crossover; it fails when the plant has none.
    """
    if isinstance(order, bool) or not isinstance(order, int) or \
            order not in (1, 2):
        raise ValueError(f"process_model: order must be 1 or 2, got "
                         f"{order!r}")
    if fit not in _FITS:
        raise ValueError(f"process_model: fit must be one of {_FITS}, got "
                         f"{fit!r}")
    lft = _checked_plant(P, "process_model")
    try:
        return _model(P, lft, order, fit)
    except ValueError as err:
        raise ValueError(f"process_model: {err}") from None


def _checked_plant(P, who):
    """The plant's LFT after the checks every rule needs: SISO,
    continuous, stable, positive DC gain."""
    lft = _plant_lft(P, who)
    _check_stable_plant(P, who)
    try:
        K = _dc_gain(lft)
    except ValueError as err:
        raise ValueError(f"{who}: {err}") from None
    if K <= 0:
        raise ValueError(f"{who}: the plant's DC gain is not positive; "
                         "tune -P and negate the controller")
    return lft


# ---------------------------------------------------------------------------
# the rules
# ---------------------------------------------------------------------------

def _need_delay(model, rule, tc=None):
    if not model.L > 0 and not (rule == "simc" and tc):
        raise ValueError(
            f"pid_tune: the plant's model has no dead time (L = 0), for "
            f"which rule={rule!r} gives an infinite gain" +
            ("; give the closed-loop time constant tc" if rule == "simc"
             else "; use rule='simc' with tc, or rule='migo'"))


def _simc(model, type_, tc):
    tc = model.L if tc is None else tc
    K, T1, T2, L = model.K, model.T1, model.T2, model.L
    Kc = T1 / (K * (tc + L))
    Ti = min(T1, 4 * (tc + L))
    if type_ == "PI" or T2 == 0:
        note = "" if type_ == "PI" else ("SIMC gives no derivative action "
                                         "for a first-order model (Td = "
                                         "T2 = 0)")
        return Kc, Ti, 0.0, note
    # cascade (series) form Kc (1 + 1/(Ti s)) (1 + Td s), Td = T2 ->
    # standard form
    Td = T2
    return Kc * (1 + Td / Ti), Ti + Td, Ti * Td / (Ti + Td), ""


def _amigo(model, type_):
    K, T, L = model.K, model.T1, model.L
    if type_ == "PI":
        Kp = (0.15 + (0.35 - L * T / (L + T) ** 2) * T / L) / K
        Ti = 0.35 * L + 13 * L * T ** 2 / (T ** 2 + 12 * L * T + 7 * L ** 2)
        return Kp, Ti, 0.0
    Kp = (0.2 + 0.45 * T / L) / K
    Ti = (0.4 * L + 0.8 * T) * L / (L + 0.1 * T)
    Td = 0.5 * L * T / (0.3 * L + T)
    return Kp, Ti, Td


def _zn_step(model, type_):
    a = model.K * model.L / model.T1
    if type_ == "PI":
        return 0.9 / a, 10 * model.L / 3, 0.0
    return 1.2 / a, 2 * model.L, model.L / 2


def _zn_ultimate(Ku, Pu, type_):
    if type_ == "PI":
        return 0.45 * Ku, Pu / 1.2, 0.0
    return 0.6 * Ku, Pu / 2, Pu / 8


# ---------------------------------------------------------------------------
# MIGO: largest integral gain with the loop outside a circle (PI)
# ---------------------------------------------------------------------------

def _circle(Ms, Mt):
    """(c, r): the loop must keep ``|L(jw) - c| >= r``.  Ms alone: the
    circle around -1 of radius 1/Ms; with Mt (Astrom and Hagglund), the
    smallest circle containing the Ms and the Mt circles."""
    if Mt is None:
        return -1.0, 1.0 / Ms
    return (-(2 * Ms * Mt - Ms - Mt + 1) / (2 * Ms * (Mt - 1)),
            (Ms + Mt - 1) / (2 * Ms * (Mt - 1)))


class _Migo:
    """max ki subject to ``max_w r / |L(jw) - c| <= 1``, ``L = P (kp + ki
    / (jw))``, on a grid of the exact response (refined by the caller)."""

    _SCAN = 40              # kp values scanned before Brent

    def __init__(self, lft: _LFT, circle, w180: Optional[float]):
        self.lft, self.M = lft, 1.0
        self.c, self.r = circle
        f = _features(lft)
        top = 20 * w180 if w180 else 100 * (f.max() if f.size else 1.0)
        lo = (f.min() if f.size else top / 100) / 1000
        grid = [np.logspace(np.log10(lo), np.log10(top),
                            int(400 * np.log10(top / lo)) + 2)]
        if lft.m:
            step = 0.05 / float(lft.tau.max())
            grid.append(np.linspace(lo, top, min(int(top / step) + 2,
                                                 100_000)))
        self.w = np.zeros(0)
        self.Pw = np.zeros(0, complex)
        self.add(np.concatenate(grid))
        self.K = float(lft.transfer(np.zeros(1))[0, 0, 0].real)

    def add(self, w):
        w = np.unique(np.concatenate([self.w, np.asarray(w, float)]))
        self.w = w
        self.Pw = self.lft.transfer(1j * w)[:, 0, 0]

    def peak(self, kp, ki):
        with np.errstate(all="ignore"):
            a = self.r / np.abs(self.Pw * (kp + ki / (1j * self.w)) -
                                self.c)
        return float(np.max(np.where(np.isfinite(a), a, np.inf)))

    def _sup(self, ok, hi, what):
        """Largest x in [0, hi-ish] with ok(x) (ok(0) true), by doubling
        then bisection."""
        lo = 0.0
        for _ in range(60):
            if not ok(hi):
                break
            lo, hi = hi, 2 * hi
        else:
            raise ValueError(
                f"pid_tune: rule='migo': the Ms constraint does not bound "
                f"{what} for this plant (its phase lag is too small); give "
                "the plant its delay or lags, or use another rule")
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if ok(mid):
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-14 * hi:
                break
        return lo

    def kp_max(self):
        return self._sup(lambda kp: self.peak(kp, 0.0) <= self.M,
                         0.1 / abs(self.K), "the proportional gain")

    def ki_max(self, kp):
        if self.peak(kp, 0.0) > self.M:
            return 0.0
        return self._sup(lambda ki: self.peak(kp, ki) <= self.M,
                         max(kp, 1e-3 / abs(self.K)) * 0.01 *
                         float(self.w[self.w.size // 2]), "the integral gain")

    def solve(self):
        kmax = self.kp_max()
        kps = np.linspace(0, kmax, self._SCAN + 1)[1:]
        kis = np.array([self.ki_max(k) for k in kps])
        i = int(np.argmax(kis))
        a = kps[max(i - 1, 0)] if i > 0 else 0.0
        b = kps[min(i + 1, kps.size - 1)]
        r = opt.minimize_scalar(lambda x: -self.ki_max(a + x * (b - a)),
                                bounds=(0.0, 1.0), method="bounded",
                                options={"xatol": 1e-12})
        kp = float(a + r.x * (b - a))
        ki = self.ki_max(kp)
        if kis[i] > ki:
            kp, ki = float(kps[i]), float(kis[i])
        return kp, ki


def _migo(P, lft, Ms, Mt, timeout):
    """(kp, ki, C, sensitivity) with the loop outside the circle up to
    1e-9, checked on the exact response (`linfnorm` of ``1 / (1 + L /
    |c|)``, since ``r / |L - c| = (r / |c|) |1 / (1 + L / |c|)|``): the
    grid is refined around the exact peak until the two agree."""
    try:
        _, _, w180 = _ultimate(P, lft)
    except ValueError:
        w180 = None
    c, r = _circle(Ms, Mt)
    mg = _Migo(lft, (c, r), w180)
    for _ in range(6):
        kp, ki = mg.solve()
        C = ct.tf([kp, ki], [1, 0])
        L = P * C
        near = wc_feedback(1, L * (1 / abs(c)))
        g = linfnorm(near, timeout=timeout)
        if g.peak * r / abs(c) <= 1 + 1e-9:
            return kp, ki, C, sensitivity(L, timeout=timeout)
        w0 = g.frequency
        mg.add(np.concatenate([[w0], w0 * (1 + np.linspace(-1e-2, 1e-2,
                                                           2001))]))
    raise ValueError(
        "pid_tune: rule='migo' did not converge: the exact distance of the "
        f"loop to the circle stays {g.peak * r / abs(c):.8g} > 1 after "
        "refining the grid; the plant's response may have very sharp "
        "resonances")


# ---------------------------------------------------------------------------
# pid_tune
# ---------------------------------------------------------------------------

def _check_args(rule, type_, tc, Ms, Mt, N, fit):
    if isinstance(rule, str) and rule.upper() in _TYPES:
        raise ValueError(
            f"pid_tune: {rule!r} is a controller type, not a rule (MATLAB's "
            f"pidtune(P, '{rule.upper()}') is pid_tune(P, "
            f"type='{rule.upper()}'), or pid_tune(P, 'simc', "
            f"'{rule.upper()}'))")
    if not isinstance(rule, str) or rule.lower() not in _RULES:
        raise ValueError(f"pid_tune: rule must be one of {_RULES}, got "
                         f"{rule!r}")
    if not isinstance(type_, str) or type_.upper() not in _TYPES:
        raise ValueError(f"pid_tune: type must be 'PI' or 'PID', got "
                         f"{type_!r}")
    rule, type_ = rule.lower(), type_.upper()
    if tc is not None:
        tc = positive_float(tc, "pid_tune: tc (SIMC closed-loop time "
                            "constant, s)")
        if rule != "simc":
            raise ValueError(f"pid_tune: tc is SIMC's parameter; "
                             f"rule={rule!r} does not use it")
    Ms = positive_float(Ms, "pid_tune: Ms (target maximum sensitivity)")
    if Ms <= 1:
        raise ValueError(f"pid_tune: Ms must be > 1 (|S| >= 1 somewhere "
                         f"for any loop with a delay); got {Ms!r}")
    if Mt is not None:
        Mt = positive_float(Mt, "pid_tune: Mt (target peak of |T|)")
        if Mt <= 1:
            raise ValueError(f"pid_tune: Mt must be > 1, got {Mt!r}")
        if rule != "migo":
            raise ValueError(f"pid_tune: Mt is MIGO's constraint; "
                             f"rule={rule!r} does not use it")
    N = positive_float(N, "pid_tune: N (derivative filter ratio Td/Tf)")
    if fit not in _FITS:
        raise ValueError(f"pid_tune: fit must be one of {_FITS}, got "
                         f"{fit!r}")
    if rule == "migo" and type_ == "PID":
        raise ValueError("pid_tune: rule='migo' tunes PI controllers only; "
                         "use type='PI', or rule='amigo' for a PID")
    return rule, type_, tc, Ms, Mt, N


def _controller(Kp, Ti, Td, N):
    kp, ki, kd = Kp, Kp / Ti, Kp * Td
    if kd == 0:
        return kp, ki, 0.0, 0.0, ct.tf([kp, ki], [1, 0], name="C")
    Tf = Td / N
    return kp, ki, kd, Tf, ct.tf([kd + kp * Tf, kp + ki * Tf, ki],
                                 [Tf, 1, 0], name="C")


def pid_tune(P: Any, rule: str = "simc", type: str = "PI", *,
             tc: Optional[float] = None, Ms: float = 1.4,
             Mt: Optional[float] = None, N: float = 10.0,
             fit: str = "auto", timeout: Optional[float] = 10.0,
             **kwargs: Any) -> PIDTuning:
    """Tune a PI or PID controller for a delayed plant.

    Parameters
    ----------
    P : LinearDelaySystem, DelaySystem or python-control LTI
        SISO continuous-time plant, stable, with positive DC gain.
    rule : {'simc', 'amigo', 'zn', 'zn_step', 'migo'}, optional
        'simc': Skogestad's SIMC rule (default); 'amigo': Astrom and
        Hagglund's AMIGO; 'zn': Ziegler-Nichols ultimate cycle (Ku, Pu);
        'zn_step': Ziegler-Nichols step response; 'migo': largest integral
        gain with maximum sensitivity at most `Ms` (PI only).
    type : {'PI', 'PID'}, optional
        Controller type (default 'PI').
    tc : float, optional
        SIMC's closed-loop time constant (default: the model's dead time
        L, Skogestad's tight tuning).
    Ms : float, optional
        MIGO's bound on the maximum sensitivity (default 1.4, > 1).
    Mt : float, optional
        MIGO's bound on the peak of the complementary sensitivity (> 1):
        then the loop is kept outside the smallest circle containing the
        Ms and Mt circles, as in Astrom and Hagglund's design of AMIGO
        (default None: Ms only).
    N : float, optional
        Derivative filter ratio: ``Tf = Td / N`` (default 10).
    fit : {'auto', 'half_rule', 'phase_crossover'}, optional
        How the FOPDT/SOPDT model is obtained (see `process_model`).
    timeout : float or None, optional
        Time budget (s) of each analysis of the loop (default 10).

    Returns
    -------
    PIDTuning
        The controller (a `control.TransferFunction`), its parameters,
        the model, and the loop's margins and sensitivity peaks.

    Raises
    ------
    ValueError
        An unknown rule, type or fit; ``Ms <= 1``; a MIMO, discrete,
        unstable or integrating plant, or one with a non-positive DC
        gain; a model without dead time for a rule that needs one.

    Notes
    -----
    Formulas, with the model ``K e^{-sL} / ((T1 s + 1)(T2 s + 1))``:
    SIMC PI ``Kc = T1 / (K (tc + L))``, ``Ti = min(T1, 4 (tc + L))``; SIMC
    PID (second-order model) the same in cascade form with ``Td = T2``,
    converted to the standard form returned.  AMIGO PI ``Kp = (0.15 +
    (0.35 - L T / (L + T)^2) T / L) / K``, ``Ti = 0.35 L + 13 L T^2 /
    (T^2 + 12 L T + 7 L^2)``; AMIGO PID ``Kp = (0.2 + 0.45 T / L) / K``,
    ``Ti = (0.4 L + 0.8 T) L / (L + 0.1 T)``, ``Td = 0.5 L T / (0.3 L +
    T)``.  Ziegler-Nichols: PI ``0.45 Ku``, ``Pu / 1.2``; PID ``0.6 Ku``,
    ``Pu / 2``, ``Pu / 8``; step response with ``a = K L / T``: PI ``0.9 /
    a``, ``10 L / 3``; PID ``1.2 / a``, ``2 L``, ``L / 2``.  The rules
    assume an ideal derivative; the controller returned filters it
    (``Tf = Td / N``) and its margins and Ms are those of the filtered
    controller.  AMIGO's set-point weights are not returned (one degree
    of freedom only).  MIGO searches kp on a grid then by Brent's method,
    with ki maximal for each kp by bisection on a grid of the exact
    response refined until the exact peak (`wavecontrol.sensitivity`)
    meets the target; it assumes the feasible ki for each kp form an
    interval from 0 and the best kp is where `ki` peaks (Astrom,
    Panagopoulos and Hagglund); Mt is constrained only when given, and
    no constraint is put on the curvature of the loop.  The AMIGO rules
    were fitted conservatively to MIGO designs with ``Ms = Mt = 1.4``:
    on a plant such as ``e^{-s} / (3 s + 1)`` they give a markedly
    smaller ki than MIGO itself (0.245 against 0.368).  The model of a plant that is not FOPDT/SOPDT
    is an approximation: the tuning is then that of the model, and the
    margins returned are those of the true loop.
    """
    _check_kwargs(kwargs, "pid_tune")
    rule, type_, tc, Ms, Mt, N = _check_args(rule, type, tc, Ms, Mt, N,
                                             fit)
    if timeout is not None:
        timeout = positive_float(timeout, "pid_tune: timeout (seconds, or "
                                 "None for no limit)", allow_inf=True)
    lft = _checked_plant(P, "pid_tune")
    model, Ku, Pu, note = None, math.nan, math.nan, ""
    if rule == "migo":
        kp, ki, C, sens = _migo(P, lft, Ms, Mt, timeout)
        Kp, Ti, Td, kd, Tf = kp, kp / ki, 0.0, 0.0, 0.0
    else:
        if rule == "zn":
            try:
                Ku, Pu, _ = _ultimate(P, lft)
            except ValueError as err:
                raise ValueError(f"pid_tune: {err}") from None
            Kp, Ti, Td = _zn_ultimate(Ku, Pu, type_)
        else:
            order = 2 if (rule == "simc" and type_ == "PID") else 1
            try:
                model = _model(P, lft, order, fit)
            except ValueError as err:
                raise ValueError(f"pid_tune: {err}") from None
            _need_delay(model, rule, tc)
            if rule == "simc":
                Kp, Ti, Td, note = _simc(model, type_, tc)
            elif rule == "amigo":
                Kp, Ti, Td = _amigo(model, type_)
            else:
                Kp, Ti, Td = _zn_step(model, type_)
        kp, ki, kd, Tf, C = _controller(Kp, Ti, Td, N)
        sens = sensitivity(P * C, timeout=timeout)
    margins = allmargin(P * C, timeout=timeout)
    return PIDTuning(controller=C, kp=kp, ki=ki, kd=kd, Kp=Kp, Ti=Ti, Td=Td,
                     Tf=Tf, rule=rule, type=type_, model=model, Ku=Ku,
                     Pu=Pu, margins=margins, sensitivity=sens,
                     Ms_target=Ms if rule == "migo" else None,
                     Mt_target=Mt, note=note)
