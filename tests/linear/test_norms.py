"""H-infinity / L-infinity norms of delayed systems against independent
references: the Hamiltonian bisection on delay-free systems (written
here; python-control's linfnorm needs slycot), closed forms with delays,
and a dense grid refined by scipy on systems with several channels."""

import math

import numpy as np
import pytest
import scipy.optimize as opt
import control as ct

import wavecontrol as wc


# ---------------------------------------------------------------------------
# references
# ---------------------------------------------------------------------------

def hamiltonian_hinf(sys, tol=1e-12):
    """||G||_inf of a stable delay-free continuous system by bisection on
    the imaginary eigenvalues of the Hamiltonian (Boyd-Balakrishnan)."""
    A, B, C, D = (np.asarray(m, float) for m in ct.ssdata(ct.ss(sys)))
    sd = np.linalg.svd(D, compute_uv=False)[0] if D.size else 0.0
    w = np.logspace(-3, 3, 2000)
    G = np.array([C @ np.linalg.solve(1j * x * np.eye(A.shape[0]) - A, B)
                  + D for x in w])
    lo = max(sd, np.linalg.svd(G, compute_uv=False)[:, 0].max())
    hi = 2 * lo + 1

    def above(g):            # True if ||G|| < g
        R = g ** 2 * np.eye(D.shape[1]) - D.T @ D
        Ri = np.linalg.inv(R)
        Ah = A + B @ Ri @ D.T @ C
        H = np.block([[Ah, B @ Ri @ B.T],
                      [-C.T @ (np.eye(D.shape[0]) + D @ Ri @ D.T) @ C,
                       -Ah.T]])
        ev = np.linalg.eigvals(H)
        return not np.any(np.abs(ev.real) < 1e-9 * max(1, np.abs(ev).max()))
    while not above(hi):
        hi *= 2
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        if above(mid):
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def dense_peak(sys, wmax, n=200_001, dt=0):
    """Peak of sigma_max over a dense grid, refined by bounded scipy
    minimisation around the best point (evaluating sys(s) directly)."""
    def f(w):
        s = np.exp(1j * w * dt) if dt else 1j * w
        G = np.asarray(sys(s, squeeze=False)).reshape(sys.noutputs,
                                                      sys.ninputs)
        return np.linalg.svd(G, compute_uv=False)[0]
    w = np.linspace(0, wmax, n)
    s = np.exp(1j * w * dt) if dt else 1j * w
    G = np.asarray(sys(s, squeeze=False))            # (ny, nu, n)
    sv = np.linalg.svd(np.moveaxis(G, -1, 0), compute_uv=False)[:, 0]
    i = int(np.argmax(sv))
    a, b = w[max(i - 1, 0)], w[min(i + 1, n - 1)]
    r = opt.minimize_scalar(lambda x: -f(a + x * (b - a)), bounds=(0, 1),
                            method="bounded", options={"xatol": 1e-13})
    return max(-r.fun, sv[i])


def closed_loop_peak(k):
    """max |1 / (1 + k e^{-jw} / (1 + jw))|: with g(w) = |1 + jw + k
    e^{-jw}|^2 / (1 + w^2) = 1 + (k^2 + 2k (cos w - w sin w)) / (1 + w^2),
    the peak is 1 / sqrt(min g); g' = 0 reduces to (2 sin w + w cos w)
    (1 + w^2) + w (k + 2 cos w - 2 w sin w) = 0, solved by Brent in the
    first interval where it changes sign above the origin."""
    def h(w):
        return (2 * np.sin(w) + w * np.cos(w)) * (1 + w ** 2) + \
            w * (k + 2 * np.cos(w) - 2 * w * np.sin(w))

    def g(w):
        return 1 + (k ** 2 + 2 * k * (np.cos(w) - w * np.sin(w))) / \
            (1 + w ** 2)
    grid = np.linspace(1e-3, 12, 12001)
    vals = h(grid)
    cands = [opt.brentq(h, grid[i], grid[i + 1], xtol=1e-15)
             for i in np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))]
    wstar = min(cands, key=g)
    return 1 / math.sqrt(g(wstar)), wstar


# ---------------------------------------------------------------------------
# delay-free systems: the Hamiltonian bisection
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("sys", [
    ct.tf([1], [1, 0.2, 1]),
    ct.tf([1, 2], [1, 0.01, 4]),
    ct.tf([2, 1], [1, 3, 2]),
    ct.tf([1, 0.5, 3], [1, 2, 2]),            # biproper
    ct.ss([[-1, 2], [-3, -0.5]], [[1, 0], [0, 1]], [[1, 1], [0, 2]],
          [[0.1, 0], [0, 0]]),                # MIMO
])
def test_delay_free_against_the_hamiltonian_bisection(sys):
    ref = hamiltonian_hinf(sys)
    res = wc.linfnorm(sys)
    assert res.complete
    assert res.peak == pytest.approx(ref, rel=1e-8)
    assert res.lower <= ref * (1 + 1e-10) and res.upper >= ref * (1 - 1e-10)
    assert res.upper <= res.lower * (1 + 1e-8) + 1e-15
    h = wc.hinfnorm(sys)
    assert h.stable is True and h.peak == pytest.approx(ref, rel=1e-8)


def test_resonance_with_delay_has_the_closed_form_peak():
    # |e^{-s} / (s^2 + 2 z s + 1)| peaks at w = sqrt(1 - 2 z^2) with
    # 1 / (2 z sqrt(1 - z^2)), whatever the delay
    s = wc.tf("s")
    z = 0.01
    res = wc.hinfnorm(wc.exp(-s) / (s ** 2 + 2 * z * s + 1))
    assert res.peak == pytest.approx(1 / (2 * z * math.sqrt(1 - z * z)),
                                     rel=1e-8)
    assert res.frequency == pytest.approx(math.sqrt(1 - 2 * z * z),
                                          rel=1e-6)
    assert res.complete and res.upper >= res.peak


# ---------------------------------------------------------------------------
# delayed systems: closed forms
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("T", [0.1, 2.0, 10.0])
def test_delayed_first_order_peaks_at_zero(T):
    s = wc.tf("s")
    gpeak, fpeak = wc.linfnorm(wc.exp(-T * s) / (s + 1))
    assert gpeak == pytest.approx(1.0, rel=1e-12)
    assert fpeak == 0.0


@pytest.mark.parametrize("k", [0.5, 0.8, 1.5])
def test_sensitivity_of_a_delay_loop_against_the_stationarity_equation(k):
    s = wc.tf("s")
    S = wc.feedback(1, k * wc.exp(-s) / (s + 1))
    ref, wref = closed_loop_peak(k)
    res = wc.hinfnorm(S)
    assert res.stable is True and res.complete
    assert res.peak == pytest.approx(ref, rel=1e-8)
    assert res.frequency == pytest.approx(wref, rel=1e-5)
    assert res.lower <= ref * (1 + 1e-12) <= res.upper * (1 + 1e-12)


def test_unstable_system_linf_finite_hinf_infinite():
    # |1 / (jw - 1)| = 1 / sqrt(1 + w^2): L-infinity 1 at w = 0
    P = wc.tf(1, [1, -1], input_delay=0.5)
    g, w = wc.linfnorm(P)
    assert g == pytest.approx(1.0, rel=1e-12) and w == 0.0
    h = wc.hinfnorm(P)
    assert h.peak == math.inf and h.stable is False and h.lower == math.inf
    assert "unstable" in repr(h)


def test_root_on_the_axis_gives_infinity():
    assert wc.linfnorm(ct.tf([1], [1, 0])).peak == math.inf
    assert wc.hinfnorm(ct.tf([1], [1, 0])).peak == math.inf


def test_static_gain_is_its_largest_singular_value():
    D = np.array([[1.0, 2.0], [3.0, 4.0]])
    res = wc.linfnorm(ct.ss([], [], [], D))
    assert res.peak == pytest.approx(np.linalg.svd(D, compute_uv=False)[0],
                                     rel=1e-14)


def test_mimo_with_delays_against_a_dense_grid():
    # two channels with different delays inside a 2x2 plant
    sys = wc.delayss([[-1.0, 0.5], [0.0, -2.0]], [[1, 0], [0, 1]],
                     [[1, 0], [1, 1]], None,
                     [(0.7, [[-0.5, 0], [0, 0]]), (1.3, [[0, 0], [0.8, 0]])])
    assert wc.is_stable(sys)
    res = wc.hinfnorm(sys)
    # beyond w = 200 the response is below 1e-2 (strictly proper core)
    ref = dense_peak(sys, 60.0, n=60_001)
    assert res.complete
    assert res.peak == pytest.approx(ref, rel=1e-8)
    assert res.lower <= ref * (1 + 1e-10) <= res.upper * (1 + 1e-10)


def test_discrete_system_against_a_dense_grid():
    dt = 0.1
    sys = ct.tf([0.2, 0.1], [1, -1.2, 0.5], dt)
    res = wc.linfnorm(sys)
    ref = dense_peak(wc.LinearDelaySystem.from_lti(sys), math.pi / dt,
                     dt=dt)
    assert res.complete and res.peak == pytest.approx(ref, rel=1e-8)
    assert res.dt == dt and res.tail_bound == 0.0


def test_neutral_system_against_a_dense_grid():
    # a channel fed by its own delayed value (D22 = 0.5) and by the input
    sys = wc.LinearDelaySystem.from_matrices(
        [[-2.0]], [[1.0]], [[0.5]], [[1.0]], [[1.0]], [[0.2]], [[0.4]],
        [[0.6]], [[0.5]], delays=[1.0])
    res = wc.hinfnorm(sys)
    ref = dense_peak(sys, 200.0, n=200_001)
    assert res.stable is True and res.complete
    assert res.peak == pytest.approx(ref, rel=1e-8)
    assert res.lower <= ref * (1 + 1e-10) <= res.upper * (1 + 1e-10)
    # above the band the tail bound holds: the high-frequency supremum of
    # |0.2 + 0.24 / (e^{jw} - 0.5)| is 0.68 (at e^{jw} = 1)
    assert 0.68 <= res.tail_bound <= res.upper


# ---------------------------------------------------------------------------
# budgets and results
# ---------------------------------------------------------------------------

def test_budget_gives_an_honest_incomplete_bracket():
    s = wc.tf("s")
    S = wc.feedback(1, 1.5 * wc.exp(-s) / (s + 1))
    ref, _ = closed_loop_peak(1.5)
    res = wc.linfnorm(S, max_points=100)
    assert not res.complete and "max_points" in res.reason
    assert res.lower <= ref * (1 + 1e-12) <= res.upper
    assert "INCOMPLETE" in repr(res)


def test_result_unpacks_and_reads_like_python_control():
    s = wc.tf("s")
    res = wc.linfnorm(wc.exp(-s) / (s ** 2 + 0.2 * s + 1))
    g, w = res
    assert (g, w) == (res[0], res[1]) and len(res) == 2
    assert "L-infinity norm" in repr(res) and "bracket" in repr(res)


# ---------------------------------------------------------------------------
# error paths
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("func", [wc.linfnorm, wc.hinfnorm])
def test_bad_arguments_are_refused(func):
    G = ct.tf([1], [1, 1])
    with pytest.raises(ValueError, match="tol"):
        func(G, tol=2.0)
    with pytest.raises(ValueError, match="tol"):
        func(G, tol=1e-20)
    with pytest.raises(TypeError, match="tol"):
        func(G, tol="small")
    with pytest.raises(ValueError, match="max_points"):
        func(G, max_points=10)
    with pytest.raises(ValueError, match="timeout"):
        func(G, timeout=-1)
    with pytest.raises(ValueError, match=r"sys \(.*\) has no state-space "
                       "form.*non-proper"):
        func(ct.tf([1, 1], [1]))
    with pytest.raises(TypeError, match="unexpected keyword"):
        func(G, omega=[1, 2])
    with pytest.raises(TypeError, match="frequency response data"):
        func(ct.frd([1, 2], [1, 2]))
    nl = ct.nlsys(lambda t, x, u, p: -x + u, lambda t, x, u, p: x,
                  states=1, inputs=1, outputs=1)
    with pytest.raises(ValueError, match="xeq"):
        func(nl)


def test_undecided_stability_is_said_not_guessed(monkeypatch):
    # a count that did not finish: the H-infinity norm is not claimed,
    # the L-infinity norm is its lower bound
    import wavecontrol.linear.norms as norms

    def unfinished(*args, **kwargs):
        return wc.RootCount(count=None, complete=False,
                            reason="the time budget ran out")
    monkeypatch.setattr(norms, "count_roots", unfinished)
    s = wc.tf("s")
    res = wc.hinfnorm(wc.exp(-s) / (s + 1))
    assert res.stable is None and math.isnan(res.peak)
    assert res.lower == pytest.approx(1.0) and res.upper == math.inf
    assert not res.complete and "undecided" in res.reason


@pytest.mark.parametrize("case", ["delayed", "mimo", "discrete", "neutral"])
def test_the_cell_bound_holds_on_dense_samples(case):
    # the rigorous part of the bracket: for random cells, sigma_max(G) at
    # 201 points of each cell (evaluated by sys(s), another code path)
    # never exceeds the cell's bound
    from wavecontrol.linear.lft import _lft_data
    from wavecontrol.linear.norms import _Axis, _balanced
    s = wc.tf("s")
    dt = 0
    if case == "delayed":
        sys = wc.feedback(1, 1.5 * wc.exp(-s) / (s + 1))
    elif case == "mimo":
        sys = wc.delayss([[-1.0, 0.5], [0.0, -2.0]], [[1, 0], [0, 1]],
                         [[1, 0], [1, 1]], None,
                         [(0.7, [[-0.5, 0], [0, 0]]),
                          (1.3, [[0, 0], [0.8, 0]])])
    elif case == "discrete":
        dt = 0.1
        sys = wc.LinearDelaySystem.from_matrices(
            [[0.5]], [[1.0]], [[0.3]], [[1.0]], [[1.0]], None, None, None,
            None, delays=[3], dt=dt)
    else:
        sys = wc.LinearDelaySystem.from_matrices(
            [[-2.0]], [[1.0]], [[0.5]], [[1.0]], [[1.0]], [[0.2]], [[0.4]],
            [[0.6]], [[0.5]], delays=[1.0])
    ax = _Axis(_balanced(_lft_data(sys)))
    rng = np.random.default_rng(3)
    top = math.pi / dt if dt else 20.0
    c = rng.uniform(0, top, 60)
    r = 10.0 ** rng.uniform(-3, -0.5, 60)
    U = ax.bound(*ax.eval(c)[1:], r)
    for ci, ri, Ui in zip(c, r, U):
        w = np.linspace(ci - ri, ci + ri, 201)
        pts = np.exp(1j * w * dt) if dt else 1j * w
        G = np.moveaxis(np.asarray(sys(pts, squeeze=False)), -1, 0)
        sv = np.linalg.svd(G, compute_uv=False)[:, 0].max()
        assert sv <= Ui * (1 + 1e-12), (ci, ri, sv, Ui)


def test_pure_delay_and_all_pass_have_unit_modulus():
    s = wc.tf("s")
    res = wc.linfnorm(wc.delay(1.0))
    assert res.peak == pytest.approx(1.0, rel=1e-14) and res.complete
    # |(jw - 1)/(jw + 1)| = 1 at every frequency: the peak is found, but
    # the tail above the band cannot be closed; said, not claimed
    ap = wc.linfnorm((s - 1) / (s + 1) * wc.exp(-2 * s))
    assert ap.peak == pytest.approx(1.0, rel=1e-14)
    assert ap.lower <= 1.0 + 1e-14 <= ap.upper
    assert not ap.complete and "all-pass" in ap.reason
