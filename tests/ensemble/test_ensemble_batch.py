"""sweep(build, points, batch=...) against the plain sweep of the same
analysis point by point (the reference), and its refusals."""

import numpy as np
import pytest

import wavecontrol as wc

T = np.linspace(0, 30, 301)
TIGHT = dict(rtol=1e-8, atol=1e-11)


def build(K, T, L):
    tc = L
    Kc = T / (K * (tc + L))
    Ti = min(T, 4 * (tc + L))
    return wc.feedback(wc.tf(K, [T, 1]) * wc.delay(L)
                       * wc.tf([Kc * Ti, Kc], [Ti, 0]), 1)


def info_point(K, T, L):
    return wc.step_info(build(K, T, L), globals()["T"])


def final_point(K, T, L):
    r = wc.simulate(build(K, T, L), globals()["T"], 1.0, **TIGHT)
    return {"final_y[0]": float(r.y[0, -1]), "mid": float(r.y[0, 100])}


def mid_analysis(ens):
    R = ens.simulate(T, 1.0, **TIGHT)
    return [{"final_y[0]": float(r.y[0, -1]), "mid": float(r.y[0, 100])}
            for r in R]


POINTS = {"K": [0.7, 1.6], "T": [3.0, 7.0], "L": [0.4, 1.1]}


def test_batched_final_values_equal_the_plain_sweep():
    plain = wc.sweep(final_point, POINTS, backend="serial")
    batched = wc.sweep(build, POINTS, backend="serial", batch=3,
                       analysis=mid_analysis)
    assert list(batched.columns) == list(plain.columns)
    assert batched.error.isna().all()
    np.testing.assert_array_equal(batched[["K", "T", "L"]],
                                  plain[["K", "T", "L"]])
    for c in ("final_y[0]", "mid"):
        np.testing.assert_allclose(batched[c], plain[c], rtol=0, atol=1e-6)
    named = wc.sweep(build, POINTS, backend="serial", batch=5,
                     analysis="final_value",
                     analysis_options=dict(timepts=T, inputs=1.0, **TIGHT))
    np.testing.assert_allclose(named["final_y[0]"], plain["final_y[0]"],
                               rtol=0, atol=1e-6)


def test_batched_step_info_equals_the_plain_sweep():
    plain = wc.sweep(info_point, POINTS, backend="serial")
    batched = wc.sweep(build, POINTS, backend="serial", batch=3,
                       analysis="step_info",
                       analysis_options={"timepts": T})
    assert list(batched.columns) == list(plain.columns)
    for c in ("Peak", "SteadyStateValue"):
        np.testing.assert_allclose(batched[c], plain[c], rtol=0, atol=1e-6)
    # the crossing times (interpolated between samples, slopes down to
    # ~1e-2 at the settling band), the vertex of the parabola through the
    # top samples, and the overshoot in percent move by up to 1e-4 for the
    # responses' 1e-6 (the integration tolerance of either run)
    for c in ("RiseTime", "SettlingTime", "PeakTime", "Overshoot"):
        np.testing.assert_allclose(batched[c], plain[c], rtol=0, atol=1e-4)


@pytest.mark.slow
def test_batched_callable_analysis_on_local_processes():
    plain = wc.sweep(final_point, POINTS, backend="serial")
    batched = wc.sweep(build, POINTS, batch=True, analysis=mid_analysis,
                       n_workers=2)
    for c in ("final_y[0]", "mid"):
        np.testing.assert_allclose(batched[c], plain[c], rtol=0, atol=1e-6)


def test_a_failing_chunk_fails_its_points_only():
    pts = [dict(K=1.0, T=3.0, L=0.5), dict(K=1.0, T=3.0, L=-1.0),
           dict(K=1.2, T=3.0, L=0.5)]
    df = wc.sweep(build, pts, backend="serial", batch=2,
                  analysis="final_value",
                  analysis_options={"timepts": T, "inputs": 1.0})
    assert df.error[:2].str.contains("delay").all()
    assert df.error.isna()[2]
    ref = wc.simulate(build(**pts[2]), T, 1.0).y[0, -1]
    assert df["final_y[0]"][2] == pytest.approx(ref, abs=1e-6)


def test_error_paths_of_the_batched_sweep():
    with pytest.raises(ValueError, match="batch must be"):
        wc.sweep(build, POINTS, batch=0, analysis="step_info")
    with pytest.raises(ValueError, match="batch must be"):
        wc.sweep(build, POINTS, batch=2.5, analysis="step_info")
    with pytest.raises(TypeError, match="batch needs analysis"):
        wc.sweep(build, POINTS, batch=2)
    with pytest.raises(ValueError, match="unknown analysis 'bode'"):
        wc.sweep(build, POINTS, batch=2, analysis="bode")
    with pytest.raises(TypeError, match="analysis must be a name"):
        wc.sweep(build, POINTS, batch=2, analysis=3)
    with pytest.raises(ValueError, match="analysis is used with batch"):
        wc.sweep(build, POINTS, analysis="step_info")
    with pytest.raises(TypeError, match="analysis_options must be a dict"):
        wc.sweep(build, POINTS, batch=2, analysis="step_info",
                 analysis_options=[1])
    # typos are refused before any chunk runs (not one error per chunk)
    with pytest.raises(TypeError, match=r"analysis_options has the unknown "
                       r"name\(s\) \['SettlingTimeTreshold'\]; analysis="
                       "'step_info' takes .*'SettlingTimeThreshold'"):
        wc.sweep(build, POINTS, batch=2, analysis="step_info",
                 analysis_options={"SettlingTimeTreshold": 0.05})
    with pytest.raises(TypeError, match=r"\['omega'\]; analysis="
                       "'stability_margins' takes"):
        wc.sweep(build, POINTS, batch=2, analysis="stability_margins",
                 analysis_options={"omega": [1.0]})
    with pytest.raises(TypeError, match=r"ensemble_options has the unknown "
                       r"name\(s\) \['chunks'\]; ensemble takes \['chunk'"):
        wc.sweep(build, POINTS, batch=2, analysis="step_info",
                 ensemble_options={"chunks": 1})
    # and bad values of ensemble_options (the same error in every row)
    with pytest.raises(ValueError, match=r"ensemble_options\['chunk'\] must "
                       "be >= 1"):
        wc.sweep(build, POINTS, batch=2, analysis="step_info",
                 ensemble_options={"chunk": 0})
    with pytest.raises(TypeError, match="linear must be True, False or "
                       "None; got 'yes'"):
        wc.sweep(build, POINTS, batch=2, analysis="step_info",
                 ensemble_options={"linear": "yes"})
    with pytest.raises(ValueError, match="'final_value' needs "
                       "analysis_options=.'timepts'"):
        wc.sweep(build, POINTS, batch=2, analysis="final_value")
    # an analysis returning the wrong shape fails the chunks, saying why
    df = wc.sweep(build, POINTS, backend="serial", batch=4,
                  analysis=lambda ens: [{}])
    assert df.error.str.contains("one dict per member").all()
    with pytest.raises(ValueError, match="clash"):
        wc.sweep(build, POINTS, backend="serial", batch=4,
                 analysis=lambda ens: [{"K": 1}] * len(ens))
