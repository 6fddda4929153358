"""Tests for wavecontrol.sim.stage_kernels: the compiled Dormand-Prince stage
arithmetic against numpy and against exact sums, dopri runs on both paths
against closed-form solutions, the choice of path, and the extension's
argument errors."""

import math
import os
from fractions import Fraction
import subprocess
import sys

import control as ct
import numpy as np
import pytest
from scipy.linalg import expm

import wavecontrol as wc
from dde_references import exact_minus_delayed
from wavecontrol.sim import dopri, stage_kernels
from wavecontrol.sim.dopri import DormandPrince54 as DP
from wavecontrol.sim.stage_kernels import CompiledStages, NumpyStages

needs_compiled = pytest.mark.skipif(not stage_kernels.available(),
                                    reason="the _stages extension is not "
                                    "built")

# sizes around the compiled loops' block of 512 states
SIZES = [1, 3, 511, 512, 513, 1500]


def _stages(nx, seed=0):
    rng = np.random.default_rng(seed + nx)
    K = rng.standard_normal((7, nx)) * 10.0 ** rng.uniform(-3, 3, (7, 1))
    x = rng.standard_normal(nx)
    return K, x, rng


def _exact_rows(coeffs, K):
    """sum_s coeffs[s] K[s, j] in exact rational arithmetic, rounded once."""
    cs = [Fraction(c) for c in coeffs]
    return np.array([float(sum(c * Fraction(k) for c, k in zip(cs, col)))
                     for col in K[:len(cs)].T.tolist()])


def _bound(coeffs, K, h=1.0, x=None):
    """A few ulps of the sum's terms: 1e-14 of their magnitudes."""
    s = abs(h) * np.abs(coeffs[:, None] * K[:len(coeffs)]).sum(axis=0)
    return 1e-14 * (s if x is None else s + np.abs(x))


# ---------------------------------------------------------------------------
# the arithmetic: compiled against numpy and against exactly rounded sums
# ---------------------------------------------------------------------------
@needs_compiled
@pytest.mark.parametrize("nx", SIZES)
def test_combine_agrees_with_numpy_and_the_exact_sums(nx):
    K, x, _ = _stages(nx)
    cs, ns = CompiledStages(), NumpyStages()
    h = 0.037
    rows = [DP.A[i, :i] for i in range(1, 6)] + [DP.B, DP.A[5]]
    for coeffs in rows:
        Ki = K[:len(coeffs)]
        for xx in (x, None):
            got, ref = cs.combine(xx, h, coeffs, K), ns.combine(xx, h, coeffs,
                                                                Ki)
            exact = h * _exact_rows(coeffs, K) + (0.0 if xx is None else xx)
            bound = _bound(coeffs, K, h, xx)
            assert got.shape == (nx,) and got.dtype == np.float64
            assert np.all(np.abs(got - ref) <= bound)
            assert np.all(np.abs(got - exact) <= bound)


@needs_compiled
def test_combine_adds_in_the_documented_order_bit_for_bit():
    """Per state: first product, the others added in row order, times h,
    plus x (numpy's elementwise operations make the same roundings)."""
    K, x, _ = _stages(700)
    h = 0.1 + 1e-9
    for coeffs in (DP.B, DP.A[4, :4]):
        s = coeffs[0] * K[0]
        for r in range(1, len(coeffs)):
            s = s + coeffs[r] * K[r]
        expect = x + h * s
        np.testing.assert_array_equal(
            CompiledStages().combine(x, h, coeffs, K), expect)


@needs_compiled
@pytest.mark.parametrize("nx", SIZES)
def test_dense_agrees_with_numpy_and_the_exact_sums(nx):
    K, _, _ = _stages(nx, seed=1)
    h = 0.21
    got = CompiledStages().dense(h, DP.P, K)
    ref = NumpyStages().dense(h, DP.P, K)
    assert got.shape == (nx, 4) and got.flags.c_contiguous
    hP = h * DP.P
    for c in range(4):
        exact = _exact_rows(hP[:, c], K)
        bound = _bound(hP[:, c], K)
        assert np.all(np.abs(got[:, c] - ref[:, c]) <= bound)
        assert np.all(np.abs(got[:, c] - exact) <= bound)


@needs_compiled
@pytest.mark.parametrize("nx", SIZES)
@pytest.mark.parametrize("per_state", [False, True])
def test_error_estimate_agrees_with_numpy_and_the_exact_sums(nx, per_state):
    K, x, rng = _stages(nx, seed=2)
    x_new = x + 0.01 * rng.standard_normal(nx)
    if per_state:
        atol, rtol = rng.uniform(1e-10, 1e-8, nx), rng.uniform(1e-7, 1e-5, nx)
    else:
        atol, rtol = np.array([1e-9]), np.array([1e-6])
    h = 0.05
    got = CompiledStages().error(h, DP.E, K, x, x_new, atol, rtol)
    ref = NumpyStages().error(h, DP.E, K, x, x_new, atol, rtol)
    scale = atol + rtol * np.maximum(np.abs(x), np.abs(x_new))
    exact = h * _exact_rows(DP.E, K) / scale
    bound = _bound(DP.E, K, h) / scale
    assert np.all(np.abs(got - ref) <= bound)
    assert np.all(np.abs(got - exact) <= bound)


@needs_compiled
def test_error_estimate_is_nan_where_a_state_is_nan_as_in_numpy():
    K, x, _ = _stages(5, seed=3)
    x_new = x.copy()
    x[1], x_new[3] = np.nan, np.nan
    K[1, 4] = np.inf            # an inf stage (its weight is 0: nan)
    args = (0.1, DP.E, K, x, x_new, np.array([1e-9]), np.array([1e-6]))
    got = CompiledStages().error(*args)
    with np.errstate(invalid="ignore"):
        ref = NumpyStages().error(*args)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(ref))
    assert np.isnan(got[[1, 3, 4]]).all() and np.isfinite(got[[0, 2]]).all()


@needs_compiled
@pytest.mark.parametrize("nx", [1, 1000, 4099])
def test_distance2_agrees_with_numpy_and_the_exact_sum(nx):
    _, a, rng = _stages(nx, seed=4)
    b = a + rng.standard_normal(nx)
    got, ref = CompiledStages().distance2(a, b), NumpyStages().distance2(a, b)
    exact = float(sum((Fraction(u) - Fraction(v)) ** 2
                      for u, v in zip(a.tolist(), b.tolist())))
    assert isinstance(got, float)
    assert abs(got - ref) <= 1e-14 * exact * max(1, math.log2(nx))
    assert abs(got - exact) <= 1e-14 * exact * max(1, math.log2(nx))


# ---------------------------------------------------------------------------
# the choice of path
# ---------------------------------------------------------------------------
@needs_compiled
def test_the_threshold_chooses_the_path(monkeypatch):
    assert stage_kernels.arithmetic(1).compiled          # every size
    monkeypatch.setattr(stage_kernels, "MIN_STATES", 10)
    assert not stage_kernels.arithmetic(9).compiled
    assert stage_kernels.arithmetic(10).compiled


def test_without_the_extension_the_arithmetic_is_numpy(monkeypatch):
    monkeypatch.setitem(stage_kernels._state, "loaded", True)
    monkeypatch.setitem(stage_kernels._state, "module", None)
    monkeypatch.setitem(stage_kernels._state, "why", "no module")
    assert not stage_kernels.available()
    assert isinstance(stage_kernels.arithmetic(10 ** 6), NumpyStages)
    with pytest.raises(RuntimeError, match=r"not available \(no module\)"):
        CompiledStages()


@pytest.mark.slow
def test_the_compiled_arithmetic_can_be_switched_off():
    env = dict(os.environ, WAVECONTROL_NO_COMPILED="1")
    out = subprocess.run(
        [sys.executable, "-c", "from wavecontrol.sim import stage_kernels as "
         "s; print(s.available(), s.arithmetic(10 ** 5).compiled)"],
        capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == ["False", "False"]


# ---------------------------------------------------------------------------
# dopri runs on both paths against exact solutions
# ---------------------------------------------------------------------------
@pytest.fixture(params=["compiled", "numpy"])
def path(request, monkeypatch):
    """Runs of this test on the compiled and on the numpy arithmetic; the
    arithmetic each method got is in the list returned."""
    if request.param == "compiled" and not stage_kernels.available():
        pytest.skip("the _stages extension is not built")
    if request.param == "numpy":
        monkeypatch.setattr(stage_kernels, "MIN_STATES", 10 ** 9)
    got = []

    def spy(nx):
        a = stage_kernels.arithmetic(nx)
        got.append(a.compiled)
        return a
    monkeypatch.setattr(dopri, "arithmetic", spy)
    return request.param, got


def _minus_delayed(tau):
    core = ct.nlsys(lambda t, x, u, p: -u[0:1], lambda t, x, u, p: x,
                    inputs=["w"], outputs=["z"], states=["x"])
    return wc.DelaySystem(core, [tau])


@pytest.mark.parametrize("tau", [1.0, 0.05])
def test_dopri_matches_the_method_of_steps_on_both_paths(path, tau):
    """x' = -x(t - tau), x = 1 for t <= 0, on [0, 3] (tau = 0.05: delays
    shorter than the steps, the stages' reads iterated)."""
    T = np.linspace(0, 3, 61)
    r = wc.simulate(_minus_delayed(tau), T, history=1.0, method="dopri5",
                    rtol=1e-9, atol=1e-12)
    assert r.success
    assert path[1] and all(c == (path[0] == "compiled") for c in path[1])
    np.testing.assert_allclose(r.states[0], exact_minus_delayed(T, tau),
                               rtol=0, atol=1e-7)


def test_dopri_matches_expm_on_a_linear_system_on_both_paths(path):
    """x' = A x, 600 states (more than a block of the compiled loops) in
    damped rotations of several speeds; x(t) = expm(A t) x0."""
    n = 300
    rng = np.random.default_rng(5)
    w, d = rng.uniform(0.5, 3.0, n), rng.uniform(0.1, 1.0, n)
    A = np.zeros((2 * n, 2 * n))
    for i in range(n):
        A[2 * i:2 * i + 2, 2 * i:2 * i + 2] = [[-d[i], w[i]], [-w[i], -d[i]]]
    x0 = rng.standard_normal(2 * n)
    S = ct.ss(A, np.zeros((2 * n, 1)), np.eye(2 * n), 0)
    T = np.linspace(0, 2, 5)
    r = wc.simulate(S, T, initial_state=x0, method="dopri5", rtol=1e-8,
                    atol=1e-10)
    assert r.success and path[1] and path[1][0] == (path[0] == "compiled")
    exact = np.stack([expm(A * t) @ x0 for t in T], axis=1)
    np.testing.assert_allclose(r.states, exact, rtol=0, atol=1e-6)


@needs_compiled
def test_dopri_paths_agree_to_rounding(monkeypatch):
    """The same run on both paths: the same steps, states equal to
    rounding (their sums round differently in the last bits)."""
    T = np.linspace(0, 3, 61)
    runs = []
    for floor in (1, 10 ** 9):
        monkeypatch.setattr(stage_kernels, "MIN_STATES", floor)
        runs.append(wc.simulate(_minus_delayed(0.3), T, history=1.0,
                                method="dopri5").states[0])
    np.testing.assert_allclose(runs[0], runs[1], rtol=1e-12, atol=1e-14)


# ---------------------------------------------------------------------------
# argument errors of the extension
# ---------------------------------------------------------------------------
@needs_compiled
def test_wrong_types_are_refused():
    m = stage_kernels._state["module"]
    K, x = np.zeros((7, 4)), np.zeros(4)
    out, c = np.empty(4), DP.B
    with pytest.raises(TypeError, match="5 arguments expected, got 4"):
        m.combine(out, x, 0.1, c)
    with pytest.raises(TypeError, match="h must be a real number"):
        m.combine(out, x, "h", c, K)
    with pytest.raises(TypeError, match="x must be a 1-d array of float64"):
        m.combine(out, x.astype(np.float32), 0.1, c, K)
    with pytest.raises(TypeError, match="out must be a C-contiguous "
                       "writable float64 array"):
        m.combine(np.zeros(8)[::2], x, 0.1, c, K)
    ro = np.empty(4)
    ro.flags.writeable = False
    with pytest.raises(TypeError, match="out must be a C-contiguous "
                       "writable"):
        m.combine(ro, x, 0.1, c, K)
    with pytest.raises(TypeError, match="K must be a 2-d array of float64"):
        m.combine(out, x, 0.1, c, K.ravel())
    with pytest.raises(TypeError, match="K must be a 2-d array of float64"):
        m.combine(out, x, 0.1, c, K.astype(np.int64))
    with pytest.raises(TypeError, match="Qh must be a C-contiguous"):
        m.dense(np.empty((8, 4))[::2], 0.1, DP.P, K)
    with pytest.raises(TypeError, match="rtol must be a C-contiguous "
                       "float64 array"):
        m.error(out, 0.1, DP.E, K, x, x, np.array([1e-9]), 1e-6)
    with pytest.raises(TypeError, match="b must be a C-contiguous"):
        m.distance2(x, [0.0] * 4)
    with pytest.raises(TypeError, match="2 arguments expected, got 1"):
        m.distance2(x)


@needs_compiled
def test_wrong_shapes_are_refused():
    m = stage_kernels._state["module"]
    K, x = np.zeros((7, 4)), np.zeros(4)
    out = np.empty(4)
    with pytest.raises(ValueError, match="x has 3 states, out 4"):
        m.combine(out, x[:3], 0.1, DP.B, K)
    with pytest.raises(ValueError, match="coeffs is empty"):
        m.combine(out, x, 0.1, DP.B[:0], K)
    with pytest.raises(ValueError, match=r"K must have at least 6 rows of 4 "
                       r"states; got \(5, 4\)"):
        m.combine(out, x, 0.1, DP.B, K[:5])
    with pytest.raises(ValueError, match=r"got \(7, 3\)"):
        m.combine(out, x, 0.1, DP.B, np.zeros((7, 3)))
    with pytest.raises(ValueError, match=r"Qh must be \(states, 4\)"):
        m.dense(np.empty((4, 3)), 0.1, DP.P, K)
    with pytest.raises(ValueError, match="1 to 16 stages"):
        m.dense(np.empty((4, 4)), 0.1, np.zeros((17, 4)), np.zeros((17, 4)))
    with pytest.raises(ValueError, match=r"K must be \(7, 4\), a row per row "
                       r"of P"):
        m.dense(np.empty((4, 4)), 0.1, DP.P, K[:6])
    tol = np.array([1e-9])
    with pytest.raises(ValueError, match="x and x_new must have 4 states"):
        m.error(out, 0.1, DP.E, K, x, x[:2], tol, tol)
    with pytest.raises(TypeError, match="atol must be a 1-d array of float64"):
        m.error(out, 0.1, DP.E, K, x, x, np.ones((1, 1)), tol)
    with pytest.raises(ValueError, match="E is empty"):
        m.error(out, 0.1, DP.E[:0], K, x, x, tol, tol)
    with pytest.raises(ValueError, match="atol must have 1 or 4 values; "
                       "got 2"):
        m.error(out, 0.1, DP.E, K, x, x, np.ones(2), tol)
    with pytest.raises(ValueError, match="rtol must have 1 or 4 values"):
        m.error(out, 0.1, DP.E, K, x, x, tol, np.ones(0))
    with pytest.raises(ValueError, match="K must have at least 7 rows"):
        m.error(out, 0.1, DP.E, K[:6], x, x, tol, tol)
    with pytest.raises(ValueError, match="differ in length"):
        m.distance2(x, x[:3])


@needs_compiled
def test_the_wrappers_pass_the_errors_on():
    cs = CompiledStages()
    with pytest.raises(TypeError, match="x must be a 1-d array of float64"):
        cs.combine(np.zeros(4, dtype=int), 0.1, DP.B, np.zeros((7, 4)))
    with pytest.raises(ValueError, match="K must be"):
        cs.dense(0.1, DP.P, np.zeros((6, 4)))
