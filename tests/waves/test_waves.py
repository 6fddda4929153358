"""Wave transforms: each block solves the paper's defining equations."""

import numpy as np
import pytest
import control as ct

from wavecontrol.waves.transforms import (REFLECTING_FORMS, WAVE_FORMS, feedback_wave,
                               negative_wave, original_wave, scattering_wave,
                               tau_wave)

RNG = np.random.default_rng(7)
G = RNG.standard_normal((3, 2))          # n = 3 coupling outputs, p = 2
X = RNG.standard_normal(3)
U = RNG.standard_normal(2)               # received wave


def apply(block, x, u):
    y = np.asarray(block.D) @ np.concatenate([x, u])
    p = u.size
    return y[:p], y[p:]                  # tau, v


@pytest.mark.parametrize("factory,sent", [
    (original_wave, lambda q, k, tau: q - k * tau),
    (feedback_wave, lambda q, k, tau: q),
    (tau_wave, lambda q, k, tau: -k * tau),
    (negative_wave, lambda q, k, tau: k * tau),
])
def test_k_forms_satisfy_the_paper_definitions(factory, sent):
    k = 0.37
    tau, v = apply(factory(G, k), X, U)
    q = G.T @ X
    # received wave u = G^T x + k tau, for every simplified form
    np.testing.assert_allclose(U, q + k * tau, atol=1e-14)
    np.testing.assert_allclose(v, sent(q, k, tau), atol=1e-14)


def test_original_default_gain_is_the_papers_k_equal_one():
    tau, v = apply(original_wave(G), X, U)
    q = G.T @ X
    np.testing.assert_allclose(U, q + tau, atol=1e-14)
    np.testing.assert_allclose(v, q - tau, atol=1e-14)


def test_scattering_definition_and_power():
    b = 2.5
    tau, v = apply(scattering_wave(G, b), X, U)
    xdot = G.T @ X
    np.testing.assert_allclose(U, (b * xdot + tau) / np.sqrt(2 * b),
                               atol=1e-14)
    np.testing.assert_allclose(v, (b * xdot - tau) / np.sqrt(2 * b),
                               atol=1e-14)
    # power from the channel into the node = xdot . F = (u^2 - v^2) / 2
    assert np.isclose(xdot @ tau, (U @ U - v @ v) / 2, atol=1e-13)


def test_scattering_is_original_with_rescaled_g_and_k():
    b = 3.0
    a = scattering_wave(G, b).D
    o = original_wave(np.sqrt(b / 2) * G, 1 / np.sqrt(2 * b)).D
    np.testing.assert_allclose(a, o, atol=1e-13)


def test_reflecting_forms_are_those_whose_sent_wave_contains_the_received():
    p = G.shape[1]
    for form, factory in WAVE_FORMS.items():
        gain = 1.5
        D = np.asarray(factory(G, gain).D)
        dv_du = D[p:, G.shape[0]:]
        assert (np.any(dv_du != 0)) == (form in REFLECTING_FORMS), form
    assert set(WAVE_FORMS) == {"original", "feedback", "tau", "negative",
                               "scattering"}


def test_blocks_are_static_statespace_with_labels():
    blk = tau_wave(G, 0.2, name="side1")
    assert isinstance(blk, ct.StateSpace) and blk.nstates == 0
    assert blk.name == "side1"
    assert blk.input_labels == ["x[0]", "x[1]", "x[2]", "u[0]", "u[1]"]
    assert blk.output_labels == ["tau[0]", "tau[1]", "v[0]", "v[1]"]
    blk = feedback_wave(1.0, 2.0, inputs=["q", "w"], outputs=["F", "s"])
    assert blk.input_labels == ["q", "w"] and blk.output_labels == ["F", "s"]
    assert blk.D.shape == (2, 2)
    # a 1-D G is one column
    assert negative_wave([1.0, 2.0], 1.0).ninputs == 3
    assert tau_wave(G, 0.2, dt=0.1).dt == 0.1


def test_docstrings_state_equations_and_conventions():
    for f in WAVE_FORMS.values():
        doc = f.__doc__
        assert "Parameters" in doc and "Returns" in doc and "Notes" in doc
        assert "tau" in doc and "u21" in doc or "sqrt(2b)" in doc


# -- error paths ----------------------------------------------------------
@pytest.mark.parametrize("factory", list(WAVE_FORMS.values()))
@pytest.mark.parametrize("bad,err,match", [
    ("abc", TypeError, "G must be a real matrix"),
    (None, TypeError, "G must be a real matrix"),
    (np.ones((2, 2, 2)), ValueError, "must be a matrix"),
    (np.zeros((0, 2)), ValueError, "must not be empty"),
    ([[1.0, np.nan]], ValueError, "finite"),
    ([[1 + 1j]], TypeError, "real"),
])
def test_bad_G_is_rejected(factory, bad, err, match):
    with pytest.raises(err, match=match):
        factory(bad, 1.0)


@pytest.mark.parametrize("factory", list(WAVE_FORMS.values()))
@pytest.mark.parametrize("bad,err,match", [
    (0.0, ValueError, "> 0"),
    (-1.0, ValueError, "> 0"),
    (np.inf, ValueError, "finite"),
    (np.nan, ValueError, "finite"),
    ("1", TypeError, "real number"),
    (True, TypeError, "real number"),
    ([1.0, 2.0], TypeError, "scalar"),
])
def test_bad_gain_is_rejected(factory, bad, err, match):
    with pytest.raises(err, match=match):
        factory(G, bad)


def test_bad_labels_are_rejected():
    with pytest.raises(ValueError, match="needs 5 names"):
        tau_wave(G, 1.0, inputs=["a", "b"])
    with pytest.raises(ValueError, match="unique"):
        tau_wave(1.0, 1.0, outputs=["a", "a"])
    with pytest.raises(TypeError, match="list of"):
        tau_wave(1.0, 1.0, inputs=[1, 2])


def test_gain_error_names_the_parameter():
    with pytest.raises(ValueError, match="wave impedance"):
        scattering_wave(G, -2.0)
    with pytest.raises(ValueError, match="k_ij"):
        tau_wave(G, -2.0)
