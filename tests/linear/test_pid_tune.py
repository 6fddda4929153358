"""PID tuning of delayed plants against published tables (Skogestad 2003
SIMC robustness margins, his half-rule example), the rules' formulas
evaluated by hand, the closed-form ultimate point of a first-order plus
dead-time plant, and MIGO's optimality (constraint active, ki maximal)."""

import math

import numpy as np
import pytest
import scipy.optimize as opt
import control as ct

import wavecontrol as wc

s = wc.tf("s")


def fopdt(K, T, L):
    return K * wc.exp(-L * s) / (T * s + 1)


# ---------------------------------------------------------------------------
# SIMC: Skogestad, J. Process Control 13 (2003), Table 3 (tc = theta)
# ---------------------------------------------------------------------------

def test_simc_pi_on_first_order_delay_reproduces_skogestads_margins():
    # e^{-s}/(s+1), tc = theta = 1: Kc = 1/(1*2) = 0.5, Ti = min(1, 8) = 1;
    # published: GM 3.14, PM 61.4 deg, Ms 1.59, delay margin/theta 2.14
    r = wc.pid_tune(fopdt(1, 1, 1), "simc")
    assert (r.Kp, r.Ti, r.Td) == pytest.approx((0.5, 1.0, 0.0), rel=1e-12)
    assert r.model.method == "exact"
    assert round(r.margins.gain_margin, 2) == 3.14
    assert round(r.margins.phase_margin, 1) == 61.4
    assert round(r.Ms, 2) == 1.59
    assert round(r.margins.delay_margin, 2) == 2.14
    assert r.stable is True


@pytest.mark.slow
def test_simc_pi_near_integrating_reproduces_skogestads_margins():
    # k' e^{-s}/s (here T = 1e5, K = 1e5): Kc = 0.5, Ti = 4 (tc + theta) = 8;
    # published for integrating processes: GM 2.96, PM 46.9, Ms 1.70,
    # delay margin/theta 1.59
    r = wc.pid_tune(fopdt(1e5, 1e5, 1.0), "simc")
    assert (r.Kp, r.Ti) == pytest.approx((0.5, 8.0), rel=1e-12)
    assert round(r.margins.gain_margin, 2) == 2.96
    assert round(r.margins.phase_margin, 1) == 46.9
    assert round(r.Ms, 2) == 1.70
    assert round(r.margins.delay_margin, 2) == 1.59


def test_half_rule_example_of_skogestad():
    # g0 = 1/((s+1)(0.2s+1)(0.04s+1)(0.008s+1)); half rule:
    # FOPDT T = 1 + 0.2/2 = 1.1, theta = 0.1 + 0.04 + 0.008 = 0.148;
    # SOPDT T1 = 1, T2 = 0.2 + 0.04/2 = 0.22, theta = 0.02 + 0.008 = 0.028
    den = np.polymul(np.polymul([1, 1], [0.2, 1]),
                     np.polymul([0.04, 1], [0.008, 1]))
    P = ct.tf(1, den)
    m1, m2 = wc.process_model(P, 1), wc.process_model(P, 2)
    assert m1.method == m2.method == "half rule"
    assert (m1.K, m1.T1, m1.T2, m1.L) == pytest.approx((1, 1.1, 0, 0.148),
                                                       abs=1e-9)
    assert (m2.K, m2.T1, m2.T2, m2.L) == pytest.approx((1, 1, 0.22, 0.028),
                                                       abs=1e-9)
    # SIMC PI: Kc = 1.1/(2*0.148), Ti = min(1.1, 8*0.148) = 1.1
    r = wc.pid_tune(P, "simc", "PI")
    assert (r.Kp, r.Ti) == pytest.approx((1.1 / 0.296, 1.1), rel=1e-9)
    # SIMC PID (cascade): Kc = 1/(2*0.028), Ti = min(1, 0.224) = 0.224,
    # Td = 0.22; standard form Kc (1 + Td/Ti), Ti + Td, Ti Td/(Ti + Td)
    Kc, Ti, Td = 1 / 0.056, 0.224, 0.22
    r = wc.pid_tune(P, "simc", "PID")
    assert (r.Kp, r.Ti, r.Td) == pytest.approx(
        (Kc * (1 + Td / Ti), Ti + Td, Ti * Td / (Ti + Td)), rel=1e-9)
    assert r.Tf == pytest.approx(r.Td / 10)


def test_half_rule_moves_a_right_half_plane_zero_into_the_delay():
    # (-0.3 s + 1) e^{-0.5 s} / ((2 s + 1)(s + 1)): T = 2 + 1/2,
    # theta = 0.5 + 1/2 + 0.3
    P = ct.tf([-0.3, 1], [2, 1]) * ct.tf(1, [1, 1]) * wc.exp(-0.5 * s)
    m = wc.process_model(P)
    assert (m.K, m.T1, m.L) == pytest.approx((1, 2.5, 1.3), rel=1e-9)


def test_half_rule_on_repeated_lags():
    # e^{-s}/(s+1)^4 (a fourfold pole): T = 1 + 1/2, theta = 1 + 1/2 + 2;
    # second order: T1 = 1, T2 = 1.5, theta = 1 + 1/2 + 1
    P = ct.tf(1, [1, 1]) ** 4 * wc.exp(-s)
    m1, m2 = wc.process_model(P, 1), wc.process_model(P, 2)
    assert m1.method == "half rule"
    assert (m1.T1, m1.L) == pytest.approx((1.5, 3.5), rel=1e-6)
    assert (m2.T1, m2.T2, m2.L) == pytest.approx((1, 1.5, 2.5), rel=1e-6)


def test_simc_tc_sets_the_closed_loop_time_constant():
    r = wc.pid_tune(fopdt(2, 3, 0.5), "simc", tc=1.5)
    assert (r.Kp, r.Ti) == pytest.approx((3 / (2 * 2.0), 3.0), rel=1e-12)


# ---------------------------------------------------------------------------
# AMIGO (Astrom and Hagglund 2004) and Ziegler-Nichols
# ---------------------------------------------------------------------------

def test_amigo_by_hand_on_unit_plant():
    # K = T = L = 1: PI Kp = 0.15 + (0.35 - 1/4) = 0.25, Ti = 0.35 +
    # 13/20 = 1; PID Kp = 0.2 + 0.45, Ti = 1.2/1.1, Td = 0.5/1.3
    r = wc.pid_tune(fopdt(1, 1, 1), "amigo", "PI")
    assert (r.Kp, r.Ti) == pytest.approx((0.25, 1.0), rel=1e-12)
    r = wc.pid_tune(fopdt(1, 1, 1), "amigo", "PID")
    assert (r.Kp, r.Ti, r.Td) == pytest.approx((0.65, 1.2 / 1.1, 0.5 / 1.3),
                                               rel=1e-12)


def test_amigo_pi_lag_dominant():
    # K = 2, T = 10, L = 1: Kp = (0.15 + (0.35 - 10/121) 10)/2,
    # Ti = 0.35 + 1300/(100 + 120 + 7)
    r = wc.pid_tune(fopdt(2, 10, 1), "amigo")
    assert r.Kp == pytest.approx((0.15 + (0.35 - 10 / 121) * 10) / 2,
                                 rel=1e-12)
    assert r.Ti == pytest.approx(0.35 + 1300 / 227, rel=1e-12)
    assert r.ki == pytest.approx(r.Kp / r.Ti, rel=1e-12)


@pytest.mark.parametrize("K,T,L", [(1, 1, 1), (2.5, 4, 0.3), (0.5, 0.2, 2)])
def test_ultimate_point_against_the_closed_form(K, T, L):
    # w180: atan(w T) + w L = pi;  Ku = sqrt(1 + (w T)^2) / K
    w = opt.brentq(lambda x: math.atan(x * T) + x * L - math.pi, 1e-9,
                   math.pi / L, xtol=1e-15)
    Ku = math.sqrt(1 + (w * T) ** 2) / K
    Pu = 2 * math.pi / w
    r = wc.pid_tune(fopdt(K, T, L), "zn", "PI")
    assert (r.Ku, r.Pu) == pytest.approx((Ku, Pu), rel=1e-9)
    assert (r.Kp, r.Ti) == pytest.approx((0.45 * Ku, Pu / 1.2), rel=1e-9)
    r = wc.pid_tune(fopdt(K, T, L), "zn", "PID")
    assert (r.Kp, r.Ti, r.Td) == pytest.approx((0.6 * Ku, Pu / 2, Pu / 8),
                                               rel=1e-9)


def test_zn_step_rule():
    # a = K L / T = 0.5: PI 0.9/a, 10 L/3; PID 1.2/a, 2 L, L/2
    r = wc.pid_tune(fopdt(2, 4, 1), "zn_step", "PI")
    assert (r.Kp, r.Ti) == pytest.approx((1.8, 10 / 3), rel=1e-12)
    r = wc.pid_tune(fopdt(2, 4, 1), "zn_step", "PID")
    assert (r.Kp, r.Ti, r.Td) == pytest.approx((2.4, 2.0, 0.5), rel=1e-12)


def test_phase_crossover_fit_keeps_the_ultimate_point():
    # a plant whose delay sits inside a loop is no R e^{-sL}: the model is
    # matched at DC and at w180, so it has the plant's Ku and Pu
    inner = wc.feedback(ct.tf(1, [1, 1]), 0.3 * wc.exp(-0.4 * s))
    P = inner * ct.tf(1, [0.5, 1]) * wc.exp(-0.6 * s)
    m = wc.process_model(P)
    assert m.method == "phase crossover"
    r = wc.pid_tune(P, "zn")
    mr = wc.pid_tune(fopdt(m.K, m.T1, m.L), "zn")
    assert (mr.Ku, mr.Pu) == pytest.approx((r.Ku, r.Pu), rel=1e-8)
    assert m.K == pytest.approx(1 / 1.3, rel=1e-12)


def test_controller_is_the_parallel_pid_with_filter():
    r = wc.pid_tune(fopdt(1, 2, 0.5), "amigo", "PID", N=8)
    w = np.array([0.1, 1.0, 10.0])
    jw = 1j * w
    ref = r.kp + r.ki / jw + r.kd * jw / (r.Tf * jw + 1)
    np.testing.assert_allclose(r.controller(jw), ref, rtol=1e-12)
    assert r.Tf == pytest.approx(r.Td / 8)
    assert r.kd == pytest.approx(r.Kp * r.Td)
    # margins and Ms are those of the loop with this controller
    m = wc.allmargin(fopdt(1, 2, 0.5) * r.controller)
    assert r.margins.gain_margin == pytest.approx(m.gain_margin)
    assert r.Ms == pytest.approx(
        wc.sensitivity(fopdt(1, 2, 0.5) * r.controller).Ms)
    assert "AMIGO PID" in repr(r)


# ---------------------------------------------------------------------------
# MIGO: maximise ki subject to Ms <= target
# ---------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("P,target", [(fopdt(1, 1, 1), 1.4),
                                      (fopdt(2, 5, 0.5), 1.6)])
def test_migo_constraint_active_and_ki_maximal(P, target):
    r = wc.pid_tune(P, "migo", Ms=target)
    sens = r.sensitivity
    assert sens.stable is True
    # the constraint holds (the exact bracket's upper end) and is active
    assert sens.Ms_norm.upper <= target * (1 + 1e-6)
    assert sens.Ms >= target * (1 - 1e-6)

    def ms(kp, ki):
        return wc.linfnorm(wc.feedback(1, P * ct.tf([kp, ki], [1, 0]))).peak
    # a slightly larger ki violates it ...
    assert ms(r.kp, r.ki * (1 + 1e-4)) > target
    # ... and so does the same ki with another kp: no kp allows more ki
    assert ms(r.kp * 1.01, r.ki) > target
    assert ms(r.kp * 0.99, r.ki) > target
    assert r.Ms_target == target and "target" in repr(r)


def _brute_force_migo(T, L, c, r, kps):
    """max over the kp grid of the largest ki keeping P (kp + ki/(jw))
    outside the circle (c, r) on a dense grid, by bisection in ki."""
    w = np.linspace(1e-4, 20, 50_001)
    P = np.exp(-1j * w * L) / (1j * w * T + 1)
    best = (0.0, 0.0)
    for kp in kps:
        lo, hi = 0.0, 4.0
        for _ in range(45):
            ki = 0.5 * (lo + hi)
            if np.min(np.abs(P * (kp + ki / (1j * w)) - c)) >= r:
                lo = ki
            else:
                hi = ki
        best = max(best, (lo, kp))
    return best


@pytest.mark.slow
def test_migo_with_ms_and_mt_against_a_brute_force_search():
    # Astrom and Hagglund's combined circle for Ms = Mt = M: centre
    # -(2M^2 - 2M + 1)/(2M(M - 1)), radius (2M - 1)/(2M(M - 1))
    M, T, L = 1.4, 3.0, 1.0
    c = -(2 * M * M - 2 * M + 1) / (2 * M * (M - 1))
    rad = (2 * M - 1) / (2 * M * (M - 1))
    res = wc.pid_tune(fopdt(1, T, L), "migo", Ms=M, Mt=M)
    ki_ref, _ = _brute_force_migo(T, L, c, rad,
                                  res.kp * np.linspace(0.95, 1.05, 41))
    assert res.ki >= ki_ref * (1 - 1e-6)         # ours is the maximum
    assert res.ki <= ki_ref * (1 + 1e-2)         # up to the kp grid step
    assert res.Ms <= M * (1 + 1e-6) and res.sensitivity.Mt <= M * (1 + 1e-6)
    assert res.Mt_target == M and "Mt =" in repr(res)


def test_migo_is_refused_when_ms_does_not_bound_ki():
    # 1/(s+1) without delay: ki = kp gives L = kp/s, Ms = 1 for any kp
    with pytest.raises(ValueError, match="does not bound"):
        wc.pid_tune(ct.tf(1, [1, 1]), "migo")


# ---------------------------------------------------------------------------
# error paths
# ---------------------------------------------------------------------------

def test_error_paths():
    P = fopdt(1, 1, 1)
    mimo = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]])
    with pytest.raises(ValueError, match="SISO"):
        wc.pid_tune(mimo)
    with pytest.raises(ValueError, match="discrete"):
        wc.pid_tune(ct.tf([1], [1, -0.5], 0.1))
    with pytest.raises(ValueError, match="rule must be"):
        wc.pid_tune(P, "lambda")
    with pytest.raises(ValueError, match=r"controller type.*type='PI'"):
        wc.pid_tune(P, "pi")        # MATLAB's pidtune(P, 'PI') order
    with pytest.raises(ValueError, match="type must be"):
        wc.pid_tune(P, "simc", "PD")
    with pytest.raises(ValueError, match="Ms must be > 1"):
        wc.pid_tune(P, "migo", Ms=1.0)
    with pytest.raises(ValueError, match="Mt must be > 1"):
        wc.pid_tune(P, "migo", Mt=0.9)
    with pytest.raises(ValueError, match="Mt is MIGO's"):
        wc.pid_tune(P, "simc", Mt=1.4)
    with pytest.raises(ValueError, match="PI controllers only"):
        wc.pid_tune(P, "migo", "PID")
    with pytest.raises(ValueError, match="need a stable plant"):
        wc.pid_tune(wc.exp(-s) / (s - 1), "amigo")
    with pytest.raises(ValueError, match="stable plant"):
        wc.pid_tune(wc.exp(-s) / s, "simc")
    with pytest.raises(ValueError, match="DC gain is not positive"):
        wc.pid_tune(-1 * P, "simc")
    with pytest.raises(ValueError, match="no dead time"):
        wc.pid_tune(ct.tf(1, [1, 1]), "amigo")
    with pytest.raises(ValueError, match="tc"):
        wc.pid_tune(ct.tf(1, [1, 1]), "simc")
    with pytest.raises(ValueError, match="does not use it"):
        wc.pid_tune(P, "amigo", tc=1.0)
    with pytest.raises(ValueError, match="fit must be"):
        wc.pid_tune(P, fit="least_squares")
    with pytest.raises(ValueError, match="half rule needs"):
        wc.pid_tune(ct.tf([1, 3], [1, 3, 2]) * wc.exp(-s), fit="half_rule")
    with pytest.raises(ValueError, match="never reaches -180"):
        wc.pid_tune(ct.tf(1, [1, 1]), "zn")
    with pytest.raises(TypeError, match="N"):
        wc.pid_tune(P, N="ten")
    with pytest.raises(TypeError, match="unexpected keyword"):
        wc.pid_tune(P, Kp=1)
    with pytest.raises(ValueError, match="order"):
        wc.process_model(P, 3)


def test_bad_timeouts_orders_and_improper_plants_are_named():
    P = fopdt(1, 1, 1)
    # (the timeout was refused by an inner linfnorm, under its name)
    with pytest.raises(ValueError, match="pid_tune: timeout"):
        wc.pid_tune(P, timeout=0)
    with pytest.raises(ValueError, match="order must be 1 or 2, got True"):
        wc.process_model(P, True)
    with pytest.raises(ValueError, match=r"P \(.*\) has no state-space form"
                       ".*give a proper transfer function"):
        wc.pid_tune(ct.tf([1, 1], [1]))


def test_process_model_error_paths():
    with pytest.raises(ValueError, match="process_model: fit must be"):
        wc.process_model(fopdt(1, 1, 1), fit="lsq")
    with pytest.raises(ValueError, match="process_model: .*stable plant"):
        wc.process_model(wc.exp(-s) / (s - 1))
    with pytest.raises(ValueError, match="process_model: P must be SISO"):
        wc.process_model(ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0]],
                               [[0.0, 0.0]]))
    with pytest.raises(ValueError, match="process_model: the half rule"):
        wc.process_model(ct.tf([1, 3], [1, 3, 2]) * wc.exp(-s),
                         fit="half_rule")
