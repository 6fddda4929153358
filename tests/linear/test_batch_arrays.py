"""Tests of the array forms behind the batch margins and responses: each
against the one-at-a-time function it replaces (`numpy.unwrap`,
`scipy.linalg.matrix_balance`, `_path_delays_from`, `_near_one`,
`numpy.argmin` per row, python-control's constructor) or a closed form
(the verdict of the loop k e^{-sT}/s), bit for bit where the same
operations run."""

import pickle

import numpy as np
import pytest
import scipy.linalg as sla

import wavecontrol as wc
from wavecontrol.linear.batch import (batch_allmargin, batch_frequency_response,
                                      batch_stability_margins)
from wavecontrol.linear.batch_margins import (_choices, _first_min,
                                              _near_one_flat)
from wavecontrol.linear.loop_margin import _python_control_choice
from wavecontrol.linear.channel_graph import (_path_delays_from,
                                              _path_delays_stack)
from wavecontrol.linear.crossover import (_delay_factor_L, _near_one,
                                         _sign_cells, _unwrap)
from wavecontrol.linear.delay_free import _balancing
from wavecontrol.linear.loop_verdict import _crossing_counts, _delay_counts

s = wc.tf("s")


def _bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and \
        a.tobytes() == b.tobytes()


# ------------------------------------------------------------ elementwise

def test_unwrap_is_numpy_unwrap_bit_for_bit():
    rng = np.random.default_rng(3)
    for trial in range(120):
        shape = [(4, 200), (1, 7), (3, 1), (150,), (2, 0), (5, 40)][trial % 6]
        x = np.cumsum(rng.normal(scale=[0.1, 1, 3, 10][trial % 4],
                                 size=shape), axis=-1)
        a = np.angle(np.exp(1j * x)) if trial % 3 else x
        flat = a.reshape(-1)
        if trial % 5 == 0 and flat.size > 3:
            flat[rng.integers(0, flat.size, 3)] = [np.nan, np.inf, -0.0]
        if trial % 7 == 0 and flat.size > 2:
            flat[1] = flat[0] + np.pi          # a step of exactly pi
            flat[2] = flat[1] - np.pi
        with np.errstate(invalid="ignore"):
            assert _bits(_unwrap(a), np.unwrap(a)), trial


def test_sign_cells_by_their_definition():
    """A cell (i, i + 1) holds a sign change between finite ends, a zero
    at i counted in cell i - 1 when that one already changes sign."""
    rng = np.random.default_rng(9)
    for trial in range(200):
        v = rng.integers(-2, 3, size=[(7,), (3, 9), (2, 1), (1, 30)][
            trial % 4]).astype(float)
        v[rng.random(v.shape) < 0.1] = np.nan
        v[rng.random(v.shape) < 0.05] = -np.inf
        ref = np.zeros(v.shape[:-1] + (v.shape[-1] - 1,), dtype=bool)
        for idx in np.ndindex(ref.shape):
            *row, i = idx
            x = v[tuple(row)]
            ref[idx] = np.isfinite(x[i]) and np.isfinite(x[i + 1]) and \
                np.sign(x[i]) != np.sign(x[i + 1]) and not (
                    x[i] == 0 and i > 0 and np.sign(x[i - 1]) != 0)
        with np.errstate(invalid="ignore"):
            got = _sign_cells(v)
        assert got.shape == ref.shape and np.array_equal(got, ref), trial


def test_delay_factor_is_the_remainder_form():
    rng = np.random.default_rng(4)
    R = rng.normal(size=500) + 1j * rng.normal(size=500)
    w = np.concatenate([[0.0], 10 ** rng.uniform(-3, 4, 499)])
    T = rng.uniform(0.01, 5, 500)
    x = np.remainder(w * T, 2 * np.pi)              # the definition
    ref = R * (np.cos(x) - 1j * np.sin(x))
    ref[0] = R[0]
    out = _delay_factor_L(R, w, T)
    assert _bits(out.real, ref.real) and _bits(out.imag, ref.imag)
    # negative frequencies (the remainder itself): e^{-j w T} all the same
    out = _delay_factor_L(R, -w, T)
    np.testing.assert_allclose(out[1:], R[1:] * np.exp(1j * w[1:] * T[1:]),
                               rtol=1e-9)


def test_balancing_is_matrix_balance():
    rng = np.random.default_rng(5)
    A = rng.normal(size=(30, 4, 4))
    A[::3] *= 10.0 ** rng.integers(-8, 8, size=(10, 4, 1))   # bad scaling
    A[4, 1, 2] = np.inf                                       # left alone
    A[7] = 0.0
    sc = _balancing(A)
    for p in range(A.shape[0]):
        if np.all(np.isfinite(A[p])):
            ref = sla.matrix_balance(A[p], permute=False, separate=True)[1][0]
        else:
            ref = np.ones(4)
        assert _bits(sc[p], ref)
    assert _balancing(np.zeros((0, 3, 3))).shape == (0, 3)
    assert _bits(_balancing(np.zeros((2, 0, 0))), np.ones((2, 0)))


# -------------------------------------------------------------- structure

def _random_graph(rng, m):
    G = np.zeros((m + 1, m + 1), dtype=bool)
    kind = rng.integers(0, 4)
    order = rng.permutation(m)
    if kind == 0:                        # a chain u -> channels -> y
        G[order[0], m] = True
        for a, b in zip(order[:-1], order[1:]):
            G[b, a] = True
        G[m, order[-1]] = True
    else:                                # random edges (paths, cycles)
        G[:, :] = rng.random((m + 1, m + 1)) < [0.5, 0.3, 0.15][kind - 1]
    return G


def test_path_delays_of_a_stack_are_those_of_each():
    rng = np.random.default_rng(6)
    for m in (1, 2, 3, 4):
        Gs = np.stack([_random_graph(rng, m) for _ in range(60)])
        Gs = np.concatenate([Gs, Gs[:20]])        # repeated graphs
        tau = rng.uniform(0, 2, size=(Gs.shape[0], m))
        tau[::5, 0] = 0.0
        got = _path_delays_stack(Gs, tau)
        for k in range(Gs.shape[0]):
            ref = _path_delays_from(Gs[k], tau[k])
            assert (got[k] is None) == (ref is None), (m, k)
            if ref is not None:
                assert _bits(np.array(got[k], float), np.array(ref, float))
    assert _path_delays_stack(np.zeros((0, 2, 2), bool), np.zeros((0, 1))) \
        == []


# ---------------------------------------------------------- choices, ties

def test_first_min_is_argmin_per_member():
    rng = np.random.default_rng(7)
    rows = np.sort(rng.integers(0, 40, 400))
    key = rng.integers(0, 5, 400).astype(float)       # many ties
    key2 = rng.normal(size=400)
    got = _first_min(rows, 45, key)
    got2 = _first_min(rows, 45, key, key2)
    for p in range(45):
        idx = np.flatnonzero(rows == p)
        if not idx.size:
            assert got[p] == -1 and got2[p] == -1
            continue
        assert got[p] == idx[np.argmin(key[idx])]
        best = idx[key[idx] == key[idx].min()]
        assert got2[p] == best[np.argmin(key2[best])]


class _Members:
    def __init__(self, P):
        self.P = P


def test_near_one_of_all_members_is_that_of_each():
    rng = np.random.default_rng(8)
    P = 30
    sizes = rng.integers(0, 12, P)
    rows = np.repeat(np.arange(P), sizes)
    w = np.concatenate([np.sort(np.concatenate([[0.0] if k % 4 == 0 else [],
                                                rng.uniform(0.1, 50, n)]))
                        [:n] for k, n in enumerate(sizes)])
    mag = 10 ** rng.uniform(-1, 1, w.size)
    mag[rows % 3 == 0] = rng.choice([2.0, 0.5, 4.0, 0.25],
                                    (rows % 3 == 0).sum())   # equal |log|R||
    Rw = mag * np.exp(1j * rng.uniform(-np.pi, np.pi, w.size))
    near, own = _near_one_flat(_Members(P), rows, w, Rw)
    assert own                                # some members tie at the cut
    for p in range(P):
        sel = rows == p
        ref = _near_one(w[sel][w[sel] > 0], Rw[sel][w[sel] > 0])
        got = own[p] if p in own else list(w[near[rows[near] == p]])
        assert sorted(got) == sorted(ref), p


class _Margins:
    """The flat margins `_choices` reads, made up for P members."""

    def __init__(self, rng, P):
        npc, ngc = rng.integers(0, 5, P), rng.integers(0, 4, P)
        self.pc_rows = np.repeat(np.arange(P), npc)
        self.gc_rows = np.repeat(np.arange(P), ngc)
        self.gm = rng.choice([0.5, 2.0, 1.5, np.inf, 0.8], npc.sum())
        self.pm = rng.choice([-30.0, 30.0, 45.0, np.nan, 10.0], ngc.sum())
        w = rng.uniform(0.1, 10, npc.sum() + ngc.sum())
        self.wpc = [w[:npc.sum()][self.pc_rows == p] for p in range(P)]
        self.wgc = [w[npc.sum():][self.gc_rows == p] for p in range(P)]


def test_choices_of_all_members_are_python_controls_choice():
    rng = np.random.default_rng(10)
    P = 60
    fb = _Margins(rng, P)
    n = rng.integers(0, 5, P)
    rows = np.repeat(np.arange(P), n)
    c_w = rng.choice([0.0, 1.0, 2.0, 3.0], rows.size)     # ties in w
    c_v = rng.choice([0.5, 0.7, np.inf], rows.size)       # and in |1 + L|
    got = _choices(fb, P, (rows, c_w, c_v))
    for p in range(P):
        cs = sorted(zip(c_w[rows == p].tolist(), c_v[rows == p].tolist()))
        ref = _python_control_choice(
            fb.gm[fb.pc_rows == p], fb.pm[fb.gc_rows == p],
            np.array([c[1] for c in cs]), fb.wpc[p], fb.wgc[p],
            np.array([c[0] for c in cs]))
        assert _bits(np.array(got[p]), np.array(ref)), p
    # a member whose only gain margin is 0 (python-control's all-nan
    # choice) fails as the single call fails
    with pytest.raises(ValueError):
        _python_control_choice(np.zeros(1), np.zeros(0), np.zeros(0),
                               np.ones(1), np.zeros(0), np.zeros(0))
    fb.gm[:] = 0.0
    with pytest.raises(ValueError):
        _choices(fb, P, (rows, c_w, c_v))


# ---------------------------------------------------------------- verdicts

def test_delay_argument_of_many_loops_against_the_closed_form():
    """k e^{-sT}/s: one gain crossover at k, stable iff k T < pi/2, then
    2 roots more right of the axis per 2 pi of k T; critical at k T = pi/2
    (marginal)."""
    kT = np.array([0.3, 1.2, 1.5, 1.65, 3.0, 5.0, 8.5, 14.0, 20.0])
    T = np.array([0.1, 0.1, 0.2, 0.1, 0.05, 0.1, 0.1, 0.5, 0.1])
    loops = [(x / t) * wc.exp(-t * s) / s for x, t in zip(kT, T)] + \
        [5 * np.pi * wc.exp(-0.1 * s) / s]            # critical: k T = pi/2
    am = batch_allmargin(loops)
    # more than 10 -180 deg crossovers in the band: left to allmargin
    assert set(am.fallback) <= {6, 7, 8}
    for i, x in enumerate(kT):
        n = 0 if x < np.pi / 2 else 2 * int(np.ceil((x - np.pi / 2)
                                                    / (2 * np.pi)))
        assert am[i].n_unstable == n and am[i].stable == (n == 0), i
        assert am[i].stability_method.startswith("delay argument")
    assert am[-1].stable is False and am[-1].n_unstable is None
    assert "critical delay" in am[-1].reason
    for m, loop in zip(am, loops):
        one = wc.allmargin(loop)
        assert (m.stable, m.n_unstable, m.reason, m.stability_method) == \
            (one.stable, one.n_unstable, one.reason, one.stability_method)


def test_crossing_counts_statuses():
    """Tangent (equal or non-finite |R| either side), critical and plain
    crossings, and the first that stops a member's count."""
    r = np.array([[2.0, 0.5], [1.0, 1.0], [np.inf, 0.5], [0.5, 2.0],
                  [2.0, 0.5]])
    Rc = np.exp(1j * np.array([-np.pi / 2, 0.3, 0.3, -np.pi / 2, np.nan]))
    T = np.array([1.0, 1.0, 1.0, 10.0, 1.0])
    wc_ = np.array([np.pi / 2, 1.0, 1.0, 1.0, 1.0])
    k, status = _crossing_counts(r, Rc, T, wc_)
    assert status.tolist() == [2, 1, 1, 0, 1]
    # x = (10 - pi/2) / (2 pi) = 1.34...: two crossings of a pair to the
    # left (|R| increases)
    assert k[3] == -2 * 2
    v = _delay_counts(np.array([10.0, 2.0]), np.array([0, 1]),
                      np.array([1.0, 1.0]), r[[3, 0]], Rc[[0, 0]],
                      np.array([0.0, 0.0]),
                      np.array([[1.0 + 0j], [-1.0 + 0j]]),
                      np.array([True, True]))
    assert v[0] is None                       # Z < 0: a crossover missed
    assert v[1].stable is False and v[1].n_unstable == 2


# -------------------------------------------------------- result objects

def test_batch_response_objects_are_those_of_single_calls():
    G2 = wc.ss([[-1.0, 0.0], [0.0, -2.0]], [[1.0, 0.0], [0.0, 1.0]],
               [[1.0, 1.0], [0.0, 1.0]], 0, inputs=["f", "g"],
               outputs=["a", "b"])
    loops = [2 / (s + 1) * wc.exp(-s), 3 / (s + 2) * wc.exp(-2 * s),
             G2 * wc.delay(0.3, inputs=2), 1 / (s + 3) * wc.exp(-0.5 * s),
             G2 * wc.delay([0.1, 0.2], inputs=2)]
    fr = batch_frequency_response(loops)
    for f, loop in zip(fr, loops):
        one = wc.frequency_response(loop, fr[0].omega)
        a, b = vars(f), vars(one)
        assert set(a) == set(b)
        for key in a:
            if isinstance(a[key], np.ndarray):
                assert _bits(a[key], b[key]) and \
                    a[key].flags.c_contiguous == b[key].flags.c_contiguous
            else:
                assert a[key] == b[key] and type(a[key]) is type(b[key])
    # each its own arrays and signal maps
    fr[0].input_index["x"] = 5
    fr[0].frdata[...] = 0
    assert "x" not in fr[1].input_index and np.all(fr[1].frdata != 0)
    assert fr[2].output_labels == ["a", "b"] == fr[4].output_labels


def test_margin_results_pickle_and_plot_the_loop():
    loops = [k * wc.exp(-0.5 * s) / (s + 1) for k in (0.5, 1.5, 3.0)]
    am = batch_allmargin(loops)
    for m, loop in zip(am, loops):
        back = pickle.loads(pickle.dumps(m))
        r = back._response() if callable(back._response) else back._response
        one = wc.allmargin(loop)._response()
        assert _bits(r.frdata, one.frdata) and _bits(r.omega, one.omega)


# ------------------------------------------------------- mixed populations

def _mixed(n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        z, wn, L = rng.uniform(0.02, 0.9), rng.uniform(0.3, 5), \
            rng.uniform(0.05, 3)
        K = rng.uniform(0.1, 20)
        out += [K * wn ** 2 / (s ** 2 + 2 * z * wn * s + wn ** 2)
                * wc.exp(-L * s),
                K / (s * (s + wn)) * wc.exp(-L * s),
                K * (s - 1) / ((s + wn) * (s + 2)) * wc.exp(-L * s),
                K / (s - 0.2 * wn) * wc.exp(-L * s)]
    return out


@pytest.mark.parametrize("seed", [11, 12])
def test_mixed_members_equal_single_calls_bit_for_bit(seed):
    loops = _mixed(6, seed)
    am = batch_allmargin(loops)
    sm = batch_stability_margins(loops)
    fields = ("gain_margins", "gm_frequencies", "phase_margins",
              "pm_frequencies", "delay_margins", "dm_frequencies",
              "omega_limits")
    for i, loop in enumerate(loops):
        one = wc.allmargin(loop)
        for f in fields:
            assert _bits(getattr(am[i], f), getattr(one, f)), (i, f)
        assert (am[i].stable, am[i].n_unstable, am[i].reason,
                am[i].n_gain_margins) == (one.stable, one.n_unstable,
                                          one.reason, one.n_gain_margins)
        assert _bits(np.array(sm[i]), np.array(wc.stability_margins(loop)))
