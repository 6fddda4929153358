"""python-control's own functions on a delayed system: exact where
python-control evaluates the system through its own methods, a clear
refusal naming the wavecontrol call where it cannot take it."""

import matplotlib
import numpy as np
import pytest
import control as ct

import wavecontrol as wc

matplotlib.use("Agg")


def _loop():
    s = wc.tf("s")
    return np.exp(-0.5 * s) / ((s + 1) * (s + 2))


def _exact(w):
    s = 1j * np.asarray(w)
    return np.exp(-0.5 * s) / ((s + 1) * (s + 2))


def test_frequency_response_and_evalfr_are_exact():
    L = _loop()
    r = ct.frequency_response(L)                 # python-control's default
    np.testing.assert_allclose(r.frdata[0, 0], _exact(r.omega), rtol=1e-13)
    r = ct.frequency_response(L, [0.1, 1.0, 7.0])
    np.testing.assert_allclose(r.frdata[0, 0], _exact([0.1, 1.0, 7.0]),
                               rtol=1e-13)
    assert ct.evalfr(L, 2j) == pytest.approx(complex(_exact(2.0)),
                                             rel=1e-13)


@pytest.mark.parametrize("plot,name", [(ct.bode_plot, "bode_plot"),
                                       (ct.nichols_plot, "nichols_plot"),
                                       (ct.nyquist_plot, "nyquist_plot")])
def test_plots_refuse_the_system_and_take_its_exact_response(plot, name):
    L = _loop()
    with pytest.raises(TypeError, match=f"ct.{name}\\(wavecontrol."
                                        "frequency_response"):
        plot(L)
    w = np.logspace(-2, 2, 200)
    F = wc.frequency_response(L, w)
    plot(F)                                         # the way it names
    np.testing.assert_allclose(F.frdata[0, 0], _exact(w), rtol=1e-13)


def test_poles_and_zeros_refuse_naming_characteristic_roots():
    L = _loop()
    with pytest.raises(NotImplementedError, match="characteristic_roots"):
        ct.poles(L)
    with pytest.raises(NotImplementedError, match="frequency_response"):
        ct.zeros(L)
