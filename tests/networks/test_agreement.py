"""Agreement metrics against hand-computed values."""

import numpy as np
import pytest
import control as ct

from wavecontrol.networks.agreement import (Agreement, agreement, agreement_error,
                                   time_to_agreement, agreement_value)

T = np.linspace(0, 10, 11)
# three nodes, x_i = c + a_i e^{-t}
A = np.array([1.0, -2.0, 0.5])
Y = 3.0 + A[:, None] * np.exp(-T)


def resp(Y=Y, T=T, labels=None):
    labels = labels or [f"x{i + 1}" for i in range(Y.shape[0])]
    return ct.TimeResponseData(T, Y, output_labels=labels, issiso=False)


def test_agreement_error_is_spread():
    e = agreement_error(resp())
    np.testing.assert_allclose(e[0], 3.0 * np.exp(-T))
    e2 = agreement_error(resp(), outputs=["x1", "x3"])
    np.testing.assert_allclose(e2[0], 0.5 * np.exp(-T))
    np.testing.assert_allclose(agreement_error((T, Y), outputs=[0, 1])[0],
                               3.0 * np.exp(-T))


def test_reference_error():
    e = agreement_error(resp(), reference=3.0)
    np.testing.assert_allclose(e[0], 2.0 * np.exp(-T))
    e = agreement_error(resp(), reference=lambda t: 3.0)
    np.testing.assert_allclose(e[0], 2.0 * np.exp(-T))
    e = agreement_error(resp(), reference=np.full(T.size, 3.0))
    np.testing.assert_allclose(e[0], 2.0 * np.exp(-T))


def test_time_to_agreement_first_time_it_stays_below():
    # 3 e^{-t} <= 0.01 from t = ln 300 = 5.70 -> first grid time 6
    assert time_to_agreement(resp(), 0.01) == 6.0
    assert time_to_agreement(resp(), 10.0) == 0.0
    assert time_to_agreement(resp(), 1e-9) == np.inf
    # dips below and comes back: the later time counts
    y = np.array([[0.0] * 11, [1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0.0]])
    assert time_to_agreement(resp(y), 0.5) == 4.0


def test_agreement_value_and_summary():
    v, s = agreement_value(resp())
    np.testing.assert_allclose(v, 3.0 + A.mean() * np.exp(-10))
    np.testing.assert_allclose(s, 3.0 * np.exp(-10))
    a = agreement(resp(), tol=0.01)
    assert isinstance(a, Agreement) and a.reached
    assert a.time_to_agreement == 6.0
    assert "reached at t = 6" in repr(a)
    assert not agreement(resp(), tol=1e-9).reached
    assert "NOT reached" in repr(agreement(resp(), tol=1e-9))
    ax = a.plot()
    assert ax.get_yscale() == "log"


def test_vector_components():
    # two nodes, m = 2: node-major outputs
    y = np.vstack([np.ones(11), 2 * np.ones(11), 3 * np.ones(11),
                   2 * np.ones(11)])
    e = agreement_error(resp(y), m=2)
    assert e.shape == (2, 11)
    np.testing.assert_allclose(e[:, 0], [2.0, 0.0])
    v, s = agreement_value(resp(y), m=2)
    np.testing.assert_allclose(v, [2.0, 2.0])
    e = agreement_error(resp(y), m=2, reference=[2.0, 2.0])
    np.testing.assert_allclose(e[:, 0], [1.0, 0.0])


def test_errors():
    with pytest.raises(ValueError, match="grouped"):
        agreement_error(resp(), m=2)
    with pytest.raises(ValueError, match="positive integer"):
        agreement_error(resp(), m=0)
    with pytest.raises(ValueError, match="unknown output"):
        agreement_error(resp(), outputs=["y9"])
    with pytest.raises(ValueError, match="out of range"):
        agreement_error(resp(), outputs=[5])
    with pytest.raises(TypeError, match="labels or indices"):
        agreement_error(resp(), outputs=[1.5])
    with pytest.raises(TypeError, match="TimeResponseData"):
        agreement_error(Y)
    with pytest.raises(ValueError, match="does not match"):
        agreement_error((T[:5], Y))
    with pytest.raises(ValueError, match="reference must be"):
        agreement_error(resp(), reference=[1.0, 2.0])
    with pytest.raises(ValueError, match="finite"):
        agreement_error(resp(), reference=np.nan)
    for f in (time_to_agreement, agreement):
        with pytest.raises(ValueError, match="tol"):
            f(resp(), tol=-1.0)
    with pytest.raises(ValueError, match="2-D"):
        agreement_value((T, np.zeros((2, 2, 11))))
