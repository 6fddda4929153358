"""Ensembles against their members' own runs (the independent reference:
each member simulated alone by `wc.simulate`), and their refusals."""

import numpy as np
import control as ct
import pytest

import wavecontrol as wc

T60 = np.linspace(0, 60, 301)


def fopdt_pi(K, T, L):
    """FOPDT plant K e^{-Ls}/(Ts+1) under a SIMC-tuned PI (tc = L)."""
    tc = L
    Kc = T / (K * (tc + L))
    Ti = min(T, 4 * (tc + L))
    P = wc.tf(K, [T, 1]) * wc.delay(L)
    C = wc.tf([Kc * Ti, Kc], [Ti, 0])
    return wc.feedback(P * C, 1)


def sopdt_pi(K, T, L):
    """A second-order plant with a dead time under the same kind of PI:
    other state and channel counts, same signals."""
    P = wc.tf(K, [T * T / 4, T, 1]) * wc.delay(L)
    C = wc.tf([0.4 * T, 0.4], [T, 0]) * (1 / K)
    return wc.feedback(P * C, 1)


def random_points(n, seed):
    rng = np.random.default_rng(seed)
    return [dict(K=rng.uniform(0.5, 2), T=rng.uniform(1, 10),
                 L=rng.uniform(0.1, 2)) for _ in range(n)]


TIGHT = dict(rtol=1e-8, atol=1e-11)


def test_random_fopdt_pi_members_agree_with_their_own_runs():
    pts = random_points(7, seed=3)
    ens = wc.ensemble(fopdt_pi, pts, chunk=4)
    assert ens.kind == "linear" and ens.points == pts
    R = ens.simulate(T60, 1.0, **TIGHT)
    assert isinstance(R, ct.TimeResponseList) and len(R) == 7
    for m, r in zip(ens.members, R):
        ref = wc.simulate(m, T60, 1.0, **TIGHT)
        assert np.max(np.abs(np.asarray(r.y) - ref.y)) < 1e-6
        assert np.max(np.abs(np.asarray(r.x) - ref.x)) < 1e-6
        assert r.output_labels == ref.output_labels


def test_default_tolerance_is_as_accurate_as_the_single_runs():
    # the exact responses from tight single runs: the ensemble, whose
    # shared step is never longer than a member needs, is within the
    # single runs' own error of them
    pts = random_points(5, seed=11)
    R = wc.ensemble(fopdt_pi, pts).simulate(T60, 1.0)
    for p, r in zip(pts, R):
        m = fopdt_pi(**p)
        exact = wc.simulate(m, T60, 1.0, rtol=1e-11, atol=1e-14).y
        own = np.max(np.abs(wc.simulate(m, T60, 1.0).y - exact))
        # (to rounding of the error itself: 1.2037023e-6 against the
        # single run's 1.2037019e-6 for member 1 with numpy 2.4.6)
        assert np.max(np.abs(r.y - exact)) <= max(own * (1 + 1e-5), 1e-6)


def test_members_of_other_sizes_stack_block_diagonally():
    members = [fopdt_pi(1.0, 4.0, 0.5), sopdt_pi(1.5, 3.0, 0.8),
               fopdt_pi(0.7, 8.0, 1.7)]
    R = wc.ensemble(members).simulate(T60, 1.0, **TIGHT)
    for m, r in zip(members, R):
        ref = wc.simulate(m, T60, 1.0, **TIGHT)
        assert np.max(np.abs(r.y - ref.y)) < 1e-6
        assert r.x.shape == ref.x.shape


def nonlinear(a, tau):
    """x' = -x(t - tau) + a sin(x(t - 2 tau)) + u, a broadcasting nlsys
    (params a), output x."""
    core = ct.nlsys(lambda t, x, u, p: -u[1] + p["a"] * np.sin(u[2]) + u[0],
                    lambda t, x, u, p: np.stack([x[0], x[0], x[0]]),
                    states=1, inputs=3, outputs=3, params={"a": a},
                    name="nl")
    return wc.DelaySystem(core, [tau, 2 * tau])


@pytest.mark.parametrize("vectorised", [False, True])
def test_nonlinear_members_agree_with_their_own_runs(vectorised):
    pts = [dict(a=a, tau=tau) for a, tau in ((0.5, 1.0), (0.8, 0.7),
                                             (0.2, 1.3))]
    ens = wc.ensemble(nonlinear, pts, vectorised=vectorised)
    assert ens.kind == ("vectorised" if vectorised else "loop")
    T = np.linspace(0, 20, 201)
    R = ens.simulate(T, 0.3, history=1.0, **TIGHT)
    for m, r in zip(ens.members, R):
        ref = wc.simulate(m, T, 0.3, history=1.0, **TIGHT)
        assert np.max(np.abs(r.y - ref.y)) < 1e-6


def test_per_member_initial_states():
    pts = [dict(a=0.5, tau=1.0), dict(a=0.5, tau=0.6)]
    ens = wc.ensemble(nonlinear, pts)
    T = np.linspace(0, 10, 101)
    R = ens.simulate(T, 0.0, history=[1.0, -2.0], **TIGHT)
    for m, r, h in zip(ens.members, R, (1.0, -2.0)):
        ref = wc.simulate(m, T, 0.0, history=h, **TIGHT)
        assert np.max(np.abs(r.y - ref.y)) < 1e-6


def affine_nlsys(k):
    """A linear first-order loop written as an nlsys: linear=True
    linearises it (exactly)."""
    core = ct.nlsys(lambda t, x, u, p: -k * x + u[1] + u[0],
                    lambda t, x, u, p: np.concatenate([x, 0.5 * x]),
                    states=1, inputs=2, outputs=2, name="aff")
    return wc.DelaySystem(core, [0.4 + 0.2 * k])


def test_linear_true_linearises_affine_cores_exactly():
    members = [affine_nlsys(k) for k in (0.5, 1.0, 2.0)]
    ens = wc.ensemble(members, linear=True)
    assert ens.kind == "linear"
    R = ens.simulate(T60[:101], 1.0, **TIGHT)
    for m, r in zip(members, R):
        ref = wc.simulate(m, T60[:101], 1.0, **TIGHT)
        assert np.max(np.abs(r.y - ref.y)) < 1e-6


def test_sampled_lossy_channel_members_one_law_each():
    # packet-loss Monte Carlo: one realisation per member (own seed)
    def lossy(seed):
        law = wc.sampled(0.05, delay=0.2, loss=0.3, on_loss="zero",
                         seed=seed)
        return wc.feedback(wc.tf(1, [1, 1]) * wc.delay(law), 0.8)
    members = [lossy(s) for s in (1, 2, 3)]
    T = np.linspace(0, 5, 101)
    R = wc.ensemble(members).simulate(T, 1.0, **TIGHT)
    ys = []
    for m, r in zip(members, R):
        ref = wc.simulate(m, T, 1.0, **TIGHT)
        assert np.max(np.abs(r.y - ref.y)) < 1e-6
        ys.append(r.y)
    assert np.max(np.abs(ys[0] - ys[1])) > 1e-3     # other realisations


def test_step_response_and_step_info_per_member():
    pts = random_points(3, seed=5)
    ens = wc.ensemble(fopdt_pi, pts)
    T = np.linspace(0, 40, 401)
    R = ens.step_response(T, **TIGHT)
    for m, r in zip(ens.members, R):
        ref = wc.step_response(m, T, **TIGHT)
        assert np.max(np.abs(np.asarray(r.y).reshape(-1)
                             - np.asarray(ref.y).reshape(-1))) < 1e-6
    S = ens.step_info(T)
    for m, s in zip(ens.members, S):
        ref = wc.step_info(m, T)
        for key in ("RiseTime", "SettlingTime", "PeakTime"):
            assert abs(s[key] - ref[key]) < 1e-9    # the same samples
        assert abs(s["Peak"] - ref["Peak"]) < 1e-5
        assert s["SteadyStateValue"] == pytest.approx(1.0)  # DC gain 1


def test_builder_with_a_dict_of_axes_and_to_pandas_columns():
    ens = wc.ensemble(fopdt_pi, {"K": [0.8, 1.2], "T": [5.0], "L": [0.5,
                                                                  1.0]})
    assert len(ens) == 4 and ens.points[3] == dict(K=1.2, T=5.0, L=1.0)
    R = ens.simulate(np.linspace(0, 10, 11), 1.0)
    df = R.to_pandas()
    assert list(df.columns[:4]) == ["member", "K", "T", "L"]
    assert "y[0]" in df.columns and "time" in df.columns
    assert len(df) == 4 * 11
    assert df[df.member == 3]["L"].unique().tolist() == [1.0]
    y3 = df[df.member == 3]["y[0]"].to_numpy()
    np.testing.assert_array_equal(y3, R[3].y[0])
    tab = ens.step_info(table=True)
    assert list(tab.columns[:4]) == ["member", "K", "T", "L"]
    assert len(tab) == 4


def test_characteristic_roots_and_delay_margin_per_member():
    members = [fopdt_pi(1.0, 4.0, 0.5), fopdt_pi(1.5, 3.0, 0.8)]
    ens = wc.ensemble(members)
    dm = ens.delay_margin()
    dm_serial = ens.delay_margin(backend="serial")
    for m, a, b in zip(members, dm, dm_serial):
        ref = wc.delay_margin(m)
        assert a.factor == pytest.approx(ref.factor, rel=1e-9)
        assert b.factor == pytest.approx(ref.factor, rel=1e-9)
    roots = ens.characteristic_roots(num=3)
    for m, r in zip(members, roots):
        ref = wc.characteristic_roots(m, num=3)
        np.testing.assert_allclose(np.sort_complex(r.roots),
                                   np.sort_complex(ref.roots), rtol=1e-8)


def test_frequency_methods_delegate_to_the_batch_module():
    batch = pytest.importorskip("wavecontrol.linear.batch")
    members = [fopdt_pi(1.0, 4.0, 0.5), fopdt_pi(1.5, 3.0, 0.8)]
    ens = wc.ensemble(members)
    w = np.logspace(-2, 1, 20)
    got = ens.frequency_response(w)
    ref = batch.batch_frequency_response(list(members), w)
    for a, b in zip(got, ref):
        np.testing.assert_allclose(np.asarray(a.complex),
                                   np.asarray(b.complex))
    assert len(ens.stability_margins()) == 2
    assert len(ens.allmargin()) == 2


# -- refusals ----------------------------------------------------------------
def test_members_of_another_structure_are_refused_naming_the_first():
    a = fopdt_pi(1.0, 4.0, 0.5)
    two_inputs = wc.append(a, a)
    with pytest.raises(ValueError, match=r"member 2 .* number of inputs"):
        wc.ensemble([a, a, two_inputs, a])
    renamed = fopdt_pi(1.0, 4.0, 0.5)
    renamed.update_names(inputs=["r"])
    with pytest.raises(ValueError, match=r"member 1 .* input names"):
        wc.ensemble([a, renamed])


def test_error_paths_of_ensemble():
    a = fopdt_pi(1.0, 4.0, 0.5)
    with pytest.raises(TypeError, match="list of systems"):
        wc.ensemble(a)
    with pytest.raises(ValueError, match="empty"):
        wc.ensemble([])
    with pytest.raises(TypeError, match="member 1 is a str"):
        wc.ensemble([a, "b"])
    with pytest.raises(TypeError, match="builder needs points"):
        wc.ensemble(fopdt_pi)
    with pytest.raises(ValueError, match=r"build\(\*\*points\[1\]\)"):
        wc.ensemble(fopdt_pi, [dict(K=1, T=2, L=0.5), dict(K=1, T=2,
                                                          L=-1.0)])
    with pytest.raises(ValueError, match="2 dicts"):
        wc.ensemble([a, a], points=[{}])
    with pytest.raises(TypeError, match="points must be a list"):
        wc.ensemble([a, a], points={"K": [1, 2]})
    with pytest.raises(TypeError, match="linear must be"):
        wc.ensemble([a], linear="yes")
    with pytest.raises(ValueError, match="not both"):
        wc.ensemble([a], linear=True, vectorised=True)
    with pytest.raises(ValueError, match="chunk"):
        wc.ensemble([a], chunk=0)


def test_refused_declarations():
    with pytest.raises(ValueError, match="vectorised=True needs members "
                       "whose cores are one"):
        wc.ensemble([fopdt_pi(1, 2, 0.5)], linear=False, vectorised=True)
    other = ct.nlsys(lambda t, x, u, p: -x + u[0] - u[1],
                     lambda t, x, u, p: np.stack([x[0], x[0], x[0]]),
                     states=1, inputs=3, outputs=3, params={"a": 0.5},
                     name="nl")
    with pytest.raises(ValueError, match="member 1 .* other update"):
        wc.ensemble([nonlinear(0.5, 1.0), wc.DelaySystem(other, [1, 2])],
                    vectorised=True)
    loopy = ct.nlsys(lambda t, x, u, p: [-float(x[0]) + float(u[1])],
                     lambda t, x, u, p: [x[0], x[0]], states=1, inputs=2,
                     outputs=2, params={"a": 1.0}, name="loopy")
    with pytest.raises(ValueError, match="do not broadcast"):
        wc.ensemble([wc.DelaySystem(loopy, [1.0])] * 2, vectorised=True)
    cubic = ct.nlsys(lambda t, x, u, p: -x ** 3 + u[1] + u[0],
                     lambda t, x, u, p: np.concatenate([x, x]), states=1,
                     inputs=2, outputs=2, name="cubic")
    with pytest.raises(ValueError, match="member 0 .* not affine"):
        wc.ensemble([wc.DelaySystem(cubic, [0.5])], linear=True)


def test_error_paths_of_the_responses():
    ens = wc.ensemble([fopdt_pi(1.0, 4.0, 0.5), sopdt_pi(1.0, 4.0, 0.5)])
    T = np.linspace(0, 5, 11)
    with pytest.raises(TypeError, match="params is not supported"):
        ens.simulate(T, params={"a": 1})
    with pytest.raises(TypeError, match="callable is not supported"):
        ens.simulate(T, history=lambda t: 0.0)
    with pytest.raises(ValueError, match="initial_state has 3 values"):
        ens.simulate(T, initial_state=[0.0, 1.0, 2.0])  # member 0 has 2
    with pytest.raises(TypeError, match="input_indices is not supported"):
        ens.step_response(T, input_indices=0)
    with pytest.raises(TypeError, match="final_output is not supported"):
        ens.step_info(T, final_output=1.0)
    with pytest.raises(TypeError, match="table must be"):
        ens.step_info(T, table="yes")
    with pytest.raises(ValueError, match="backend must be"):
        ens.delay_margin(backend="threads")
    with pytest.raises(ValueError, match="timepts"):
        ens.simulate([0.0])


def test_bad_members_points_and_states_are_named():
    a = fopdt_pi(1, 2, 0.5)
    with pytest.raises(ValueError, match=r"member 1 .* no state-space form"
                       ".*non-proper.*give proper"):
        wc.ensemble([wc.tf(1, [1, 1]), wc.tf([1, 1, 1], [1, 1])])
    with pytest.raises(TypeError, match=r"points\[1\] must be a dict"):
        wc.ensemble([a, a], points=[{}, "K=1"])
    ens = wc.ensemble([a, fopdt_pi(1.5, 3, 1.0)])
    T = np.linspace(0, 10, 11)
    with pytest.raises(TypeError, match="initial_state must be real"):
        ens.simulate(T, 1.0, initial_state="a")
    with pytest.raises(TypeError, match=r"initial_state\[1\] must be real"):
        ens.simulate(T, 1.0, initial_state=[0.0, "a"])
    # (numpy's broadcasting error before)
    with pytest.raises(ValueError, match=r"initial_state\[0\] has shape "
                       r"\(3,\); give a scalar or one value per state of "
                       r"that member \(2\)"):
        ens.simulate(T, 1.0, initial_state=[[0.1, 0.2, 0.3], 0.0])
    with pytest.raises(TypeError, match="history must be real"):
        ens.simulate(T, 1.0, history="a", steps="shared")
    with pytest.raises(TypeError, match="initial_state or X0.*not both"):
        ens.step_response(T, initial_state=1.0, X0=2.0)


def test_per_member_analyses_refuse_unknown_keywords_on_every_backend():
    ens = wc.ensemble([fopdt_pi(1, 2, 0.5), fopdt_pi(1.5, 3, 1.0)])
    for backend in (None, "serial"):
        with pytest.raises(TypeError, match=r"delay_margin: unknown keyword "
                           r"argument\(s\) \['tool'\].*'timeout'"):
            ens.delay_margin(backend=backend, tool=1)
        with pytest.raises(TypeError, match=r"characteristic_roots: unknown"
                           r".*\['regoin'\]"):
            ens.characteristic_roots(backend=backend, regoin=1)
    # the checked keywords still reach the members (against a single call)
    got = ens.delay_margin(backend="serial", scale_max=5.0)[1].factor
    assert got == pytest.approx(wc.delay_margin(ens.members[1],
                                                scale_max=5.0).factor)


def test_step_info_of_mimo_members_with_a_zero_dc_gain():
    """Decoupled MIMO members (zero off-diagonal DC gains) against the
    closed form (the ensemble passed the zeros on as a final_output,
    which step_info refuses): y = (1 - e^{-p t}) / p on the diagonal, so
    the 10-90 % rise time is ln 9 / p; off the diagonal as the single
    call (zero responses)."""
    members = [ct.ss([[-a, 0], [0, -2 * a]], np.eye(2), np.eye(2), 0)
               for a in (1.0, 2.0)]
    infos = wc.ensemble(members).step_info()
    for a, m, info in zip((1.0, 2.0), members, infos):
        ref = wc.step_info(m)
        for i, p in enumerate((a, 2 * a)):
            assert info[i][i]["RiseTime"] == pytest.approx(np.log(9) / p,
                                                           rel=1e-3)
            assert info[i][i]["SteadyStateValue"] == pytest.approx(1 / p)
            off = info[i][1 - i]
            assert off.keys() == ref[i][1 - i].keys()
            for k, v in off.items():
                assert v == pytest.approx(ref[i][1 - i][k], nan_ok=True,
                                          abs=1e-12)


def test_simulate_takes_python_controls_aliases_as_the_members_do():
    """T=, U=, X0= (a list per member too) as timepts, inputs,
    initial_state: against each member's own simulate (T= was refused as
    'timepts is missing', a per-member X0 reached the stacked system)."""
    members = [fopdt_pi(1, 2, 0.5), fopdt_pi(1.5, 3, 1.0)]
    ens = wc.ensemble(members)
    T = np.linspace(0, 20, 101)
    x0 = [[0.5, 0.1], [0.2, 0.0]]
    R = ens.simulate(T=T, U=1.0, X0=x0, **TIGHT)
    for m, r, x in zip(members, R, x0):
        ref = wc.simulate(m, T, 1.0, initial_state=x, **TIGHT)
        np.testing.assert_allclose(np.asarray(r.y), np.asarray(ref.y),
                                   atol=1e-6)
    with pytest.raises(TypeError, match="Ensemble.simulate: initial_state "
                       "given twice"):
        ens.simulate(T, 1.0, initial_state=0.1, X0=0.2)
