"""Notebook display: the factored transfer form e^{-sT} G(s) of linear
delayed systems (checked numerically), the LFT summary otherwise, and the
HTML tables and DataFrames of the analysis results."""

import numpy as np
import pandas as pd
import pytest
import control as ct

import wavecontrol as wc
from wavecontrol.linear.system import LinearDelaySystem
from wavecontrol.linear.display import FactoredForm, factored_form

P = ct.tf([1.], [1., 1., 0.])
C = ct.tf([2., 1.], [1., 5.])
PTS = np.array([0.2 + 0.9j, 1.5 - 2.0j, -0.3 + 4.0j, 3.0 + 0.1j])


def _check_form(sys, form, pts=PTS):
    """The pieces (rational part, delays) reproduce sys(s), computed here
    from the pieces, not from the form's own evaluation."""
    assert isinstance(form, FactoredForm)
    G = form.rational
    assert isinstance(G, ct.TransferFunction)
    assert G.ninputs == sys.ninputs and G.noutputs == sys.noutputs
    T = form.output_delay[:, None] + form.input_delay[None, :]
    np.testing.assert_array_equal(form.io_delay, T)
    for s in pts:
        Gs = np.asarray(G(s, squeeze=False)).reshape(T.shape)
        fac = s ** (-T) if G.isdtime(strict=True) else np.exp(-s * T)
        H = np.asarray(sys(s, squeeze=False)).reshape(T.shape)
        np.testing.assert_allclose(Gs * fac, H, rtol=1e-9, atol=1e-12)


def _mimo():
    rng = np.random.default_rng(0)
    return ct.ss(-2 * np.eye(3) + 0.3 * rng.standard_normal((3, 3)),
                 rng.standard_normal((3, 2)), rng.standard_normal((2, 3)),
                 [[1., 0.], [0.5, 0.]])


# ------------------------------------------------------- factored form

def test_siso_input_delay_form_latex_and_html():
    L = LinearDelaySystem.from_lti(P, input_delay=0.5, name="L")
    form = L.factored_form()
    _check_form(L, form)
    np.testing.assert_array_equal(form.input_delay, [0.5])
    tex = L._repr_latex_()
    # python-control's own LaTeX of the rational part, times e^{-0.5 s}
    ptex = P._repr_html_()
    body = ptex[ptex.find("$$") + 2:ptex.rfind("$$")].strip()
    assert tex == "$$" + body + r"\, e^{-0.5 s}$$"
    h = L._repr_html_()
    assert "e^{-0.5 s}" in h and "<table>" in h and "exact" in h


def test_siso_output_delay_form():
    L = LinearDelaySystem.from_lti(C * P, output_delay=1.25)
    _check_form(L, L.factored_form())
    np.testing.assert_array_equal(L.factored_form().output_delay, [1.25])
    assert "e^{-1.25 s}" in L._repr_latex_()


def test_mimo_input_and_output_delays():
    M = LinearDelaySystem.from_lti(_mimo(), input_delay=[0.2, 0.0],
                                   output_delay=[0.0, 1.5])
    form = factored_form(M)
    _check_form(M, form)
    np.testing.assert_allclose(form.io_delay, [[0.2, 0.0], [1.7, 1.5]])
    tex = M._repr_latex_()
    assert r"\begin{bmatrix}" in tex
    assert "e^{-1.7 s}" in tex and "e^{-0.2 s}" in tex


def test_series_through_one_delay_is_factored():
    S = C * wc.delay(0.3) * P
    form = S.factored_form()
    _check_form(S, form)
    assert "e^{-0.3 s}" in S._repr_latex_()


def test_parallel_paths_with_the_same_delay_are_factored():
    S = P * wc.delay(0.4) + C * wc.delay(0.4)
    assert S.nchannels == 2
    _check_form(S, S.factored_form())


def test_pure_delay_and_delay_free():
    D = wc.delay(0.5)
    _check_form(D, D.factored_form())
    assert D._repr_latex_() == "$$e^{-0.5 s}$$"
    G = LinearDelaySystem(ct.ss(P), [])
    _check_form(G, G.factored_form())
    assert "e^" not in G._repr_latex_()


def test_discrete_form():
    Dd = LinearDelaySystem.from_lti(ct.tf([1.], [1., -0.5], dt=0.1),
                                    input_delay=3)
    _check_form(Dd, Dd.factored_form(), pts=np.array([1.5 + 0.5j, -2j]))
    assert "z^{-3}" in Dd._repr_latex_()


@pytest.mark.parametrize("make", [
    lambda: wc.feedback(P * wc.delay(0.5)),                      # loop
    lambda: P * wc.delay(1.0) + C * wc.delay(2.0),               # 2 delays
    lambda: P + P * wc.delay(1.0),                               # P11 != 0
    lambda: LinearDelaySystem.from_matrices(
        [[-1.]], [[1.]], [[1.]], [[1.]], [[1.]], D22=[[0.5]],
        delays=[1.]),                                            # neutral
])
def test_no_factored_form_gives_lft_summary(make):
    sys = make()
    assert sys.factored_form() is None
    tex = sys._repr_latex_()
    assert r"w_k(t) &= z_k(t - \tau_k)" in tex
    assert f"{sys.nchannels} delay channels" in tex
    h = sys._repr_html_()
    assert "LFT" in h and "delay channels" in h
    assert ("neutral" in tex) == sys.is_neutral


def test_html_escapes_names():
    L = LinearDelaySystem.from_lti(P, input_delay=0.5, name="<b>&x")
    L.update_names(inputs=["<u>"], outputs=["y&"])
    h = L._repr_html_()
    assert "<b>&x" not in h and "&lt;b&gt;&amp;x" in h
    assert "&lt;u&gt;" in h and "y&amp;" in h


# ------------------------------------------------------------- results

def _loop():
    return LinearDelaySystem.from_lti(P, input_delay=0.5, name="L")


def test_allmargins_to_pandas_and_html():
    m = wc.allmargin(_loop())
    df = m.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["kind", "value", "frequency", "unit"]
    for kind, v, w in [("gain", m.gain_margins, m.gm_frequencies),
                       ("phase", m.phase_margins, m.pm_frequencies),
                       ("delay", m.delay_margins, m.dm_frequencies)]:
        sub = df[df.kind == kind]
        np.testing.assert_array_equal(sub["value"].to_numpy(), v)
        np.testing.assert_array_equal(sub["frequency"].to_numpy(), w)
    assert len(df) == (m.gain_margins.size + m.phase_margins.size
                       + m.delay_margins.size)
    h = m._repr_html_()
    assert h.count("<tr>") == len(df) + 1 and "stable" in h


def test_characteristic_roots_to_pandas_and_html():
    r = wc.characteristic_roots(wc.feedback(_loop()), num=6)
    df = r.to_pandas()
    assert list(df.columns) == ["real", "imag", "residual", "multiplicity",
                                "structural"]
    assert len(df) == len(r)
    np.testing.assert_array_equal(df["real"].to_numpy(), r.roots.real)
    np.testing.assert_array_equal(df["imag"].to_numpy(), r.roots.imag)
    np.testing.assert_array_equal(df["residual"].to_numpy(), r.residuals)
    np.testing.assert_array_equal(df["multiplicity"].to_numpy(),
                                  r.multiplicities)
    np.testing.assert_array_equal(df["structural"].to_numpy(),
                                  r.structural)
    h = r._repr_html_()
    assert "<table>" in h and r.verdict in h


def test_structural_roots_in_table():
    # x' = -x(t - 1) + x(t - 1) ... a structural root at 0: A + B2 C2 = 0
    S = LinearDelaySystem.from_matrices([[-1.]], [[1.]], [[1.]], [[1.]],
                                        [[1.]], delays=[1.])
    r = wc.characteristic_roots(S, num=3)
    df = r.to_pandas()
    np.testing.assert_array_equal(df["structural"].to_numpy(), r.structural)
    assert df["structural"].any()


def test_delay_margin_to_pandas_and_html():
    d = wc.delay_margin(wc.feedback(_loop()))
    df = d.to_pandas()
    assert list(df.columns) == ["channel", "delay", "critical_delay",
                                "factor", "frequency"]
    np.testing.assert_array_equal(df["delay"].to_numpy(), d.delays)
    np.testing.assert_array_equal(df["critical_delay"].to_numpy(),
                                  d.critical_delays)
    assert (df["factor"] == d.factor).all()
    assert (df["frequency"] == d.frequency).all()
    h = d._repr_html_()
    assert "<table>" in h and "evidence" in h


def test_empty_margins_table():
    m = wc.allmargin(LinearDelaySystem.from_lti(ct.tf([0.1], [1., 1.]),
                                                input_delay=0.1))
    df = m.to_pandas()
    assert len(df) == (m.gain_margins.size + m.phase_margins.size
                       + m.delay_margins.size)
    assert list(df.columns) == ["kind", "value", "frequency", "unit"]
    assert isinstance(m._repr_html_(), str)


def test_autonomous_and_large_systems_show_the_lft():
    from wavecontrol.linear.system import delayss
    a = delayss([[-1.]], delayterms=[(0.5, [[-2.]])])
    assert a.factored_form() is None
    assert "0 inputs" in a._repr_latex_()
    big = LinearDelaySystem.from_lti(
        ct.ss(-np.eye(50), np.ones((50, 1)), np.ones((1, 50)), 0),
        input_delay=1.0)
    assert big.factored_form() is None        # honest: not shown, not wrong
    assert "50 states" in big._repr_latex_()
    assert "too large" in big._repr_html_()
