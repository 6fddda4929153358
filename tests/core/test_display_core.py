"""Notebook display of a (nonlinear) DelaySystem: an HTML summary."""

import numpy as np
import control as ct

import wavecontrol as wc
from wavecontrol.core.delaysys import DelaySystem


def _nonlinear(name="N"):
    core = ct.nlsys(lambda t, x, u, p: -x + np.sin(u[1:2]),
                    lambda t, x, u, p: np.array([x[0], x[0] + u[0]]),
                    inputs=["r", "w"], outputs=["y", "z"], states=["q"],
                    name=name)
    return DelaySystem(core, [0.75])


def test_html_summary():
    D = _nonlinear()
    h = D._repr_html_()
    for part in ("DelaySystem", "N", "r", "y", "q", "0.75 s",
                 "NonlinearIOSystem", "<table>"):
        assert part in h
    assert D._repr_latex_() is None


def test_html_escapes_names():
    D = _nonlinear(name="<i>&")
    D.update_names(inputs=["a<b"])
    h = D._repr_html_()
    assert "<i>&" not in h and "&lt;i&gt;&amp;" in h
    assert "a&lt;b" in h


def test_many_channels_are_abbreviated():
    D = wc.delay(np.arange(1.0, 11.0), inputs=10)
    h = DelaySystem._repr_html_(D)
    assert "10 (1, 2, 3, 4, 5, 6, ... s)" in h
