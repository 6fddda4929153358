"""delayed_input_map: the derivative through the sums M @ w, read straight
from the delay lines (`StepReads.set_reduced`, `kernels.read_reduced`)."""

import numpy as np
import pytest
import scipy.sparse as sp
import control as ct

import wavecontrol as wc
from wavecontrol import DelaySystem
from wavecontrol.sim import delayed, kernels

needs_jit = pytest.mark.skipif(not kernels.available(),
                               reason="compiled reads not built")


def _plain(monkeypatch):
    """Runs after this read w in full (the reduced reads switched off)."""
    monkeypatch.setattr(delayed.StepReads, "set_reduced",
                        lambda self, M: False)


def _counted(monkeypatch):
    calls = []
    orig = kernels.read_reduced

    def count(*a, **k):
        calls.append(1)
        return orig(*a, **k)
    monkeypatch.setattr(kernels, "read_reduced", count)
    return calls


def _triangle(rhs_scale=1.0, declare=True, maps=True):
    """Three scalar states, x_i' = -x_i + sum of gains times the delayed
    states of the other two (six channels, in a shuffled order): its core
    reads w only through M @ w."""
    src = np.array([1, 2, 0, 2, 0, 1])
    dst = np.array([0, 0, 1, 1, 2, 2])
    gains = np.array([0.7, -0.4, 0.9, 0.3, -0.6, 0.5])
    perm = np.array([3, 0, 5, 1, 4, 2])     # channel k is link perm[k]
    M = sp.csr_matrix((gains[perm], (dst[perm], np.arange(6))),
                      shape=(3, 6))
    M.sort_indices()

    def upd(t, x, w, params):
        return -x + M @ w

    def out(t, x, w, params):
        return np.concatenate([x, x[src[perm]]])
    core = ct.nlsys(upd, out, states=3, inputs=6, outputs=9, name="tri")
    E = sp.csr_matrix((np.ones(6), (np.arange(6), src[perm])), shape=(6, 3))
    kw = dict(entry_map=E, state_output_map=np.eye(3)) if maps else {}
    red = (M, lambda t, x, u, v: -x + rhs_scale * v) if declare else None
    delays = np.array([0.31, 0.52, 0.44, 0.67, 0.38, 0.59])
    return DelaySystem(core, delays, delayed_input_map=red, **kw), M


@needs_jit
def test_declared_sums_give_the_same_run_to_the_bit(monkeypatch):
    sys, _ = _triangle()
    T = np.linspace(0, 6, 61)
    x0 = [1.0, -0.5, 0.25]
    calls = _counted(monkeypatch)
    got = wc.simulate(sys, T, 0, x0)
    assert calls and got.success
    undeclared, _ = _triangle(declare=False)
    want = wc.simulate(undeclared, T, 0, x0)
    np.testing.assert_array_equal(got.states, want.states)
    # and the run itself against a tight run that lands on its
    # breakpoints
    ref = wc.simulate(undeclared, T, 0, x0, rtol=1e-11, atol=1e-13)
    assert np.abs(got.states - ref.states).max() < 1e-5


@needs_jit
def test_without_the_state_maps_the_declaration_is_checked_not_used(
        monkeypatch):
    sys, _ = _triangle(maps=False)
    calls = _counted(monkeypatch)
    got = wc.simulate(sys, np.linspace(0, 3, 31), 0, [1.0, 0.0, 0.0])
    assert got.success and not calls
    bad, _ = _triangle(rhs_scale=2.0, maps=False)
    with pytest.raises(ValueError, match="delayed_input_map declares"):
        wc.simulate(bad, [0, 1], 0, [1.0, 0.0, 0.0])


def test_a_wrong_declaration_is_caught_at_t0():
    # wrong at w itself, and wrong only away from w (zero history: the
    # first check passes, the perturbed one does not)
    bad, _ = _triangle(rhs_scale=2.0)
    with pytest.raises(ValueError, match="state 0's derivative"):
        wc.simulate(bad, [0, 1], 0, [1.0, -0.5, 0.25])
    with pytest.raises(ValueError, match="delayed_input_map declares"):
        wc.simulate(bad, [0, 1], 0, [0.0, 0.0, 0.0])
    sys, M = _triangle()
    shape = DelaySystem(sys.core, sys.delays, entry_map=sys.entry_map,
                        delayed_input_map=(M, lambda t, x, u, v: v[:2]))
    with pytest.raises(ValueError, match="delayed_input_map declares"):
        wc.simulate(shape, [0, 1], 0, [1.0, -0.5, 0.25])


@pytest.mark.parametrize("value, err, match", [
    (5, TypeError, "must be a pair"),
    ((np.eye(6),), TypeError, "must be a pair"),
    ((np.eye(6), 3.0), TypeError, "rhs must be callable"),
    ((np.ones((3, 5)), lambda t, x, u, v: v), ValueError,
     r"needs \(nv, 6\)"),
    ((np.full((3, 6), np.inf), lambda t, x, u, v: v), ValueError,
     "not finite"),
    ((np.array([["a"] * 6]), lambda t, x, u, v: v), TypeError,
     "M must be a numeric"),
])
def test_bad_declarations_are_refused(value, err, match):
    sys, _ = _triangle()
    with pytest.raises(err, match=match):
        DelaySystem(sys.core, sys.delays, delayed_input_map=value)


def test_the_declaration_is_read_only_and_carried_by_with_delays():
    sys, M = _triangle()
    Md, rhs = sys.delayed_input_map
    assert sp.issparse(Md) and (Md != M).nnz == 0
    # int64 indices are taken as int32 (the compiled reads' form); the
    # user's matrix is not changed
    wide = M.copy()
    wide.indices = wide.indices.astype(np.int64)
    wide.indptr = wide.indptr.astype(np.int64)
    got = DelaySystem(sys.core, sys.delays, delayed_input_map=(
        wide, rhs)).delayed_input_map[0]
    assert got.indices.dtype == np.int32 and (got != M).nnz == 0
    assert wide.indices.dtype == np.int64
    assert kernels.reads_each_once(got, 6) == kernels.available()
    assert sys.with_delays(sys.delays * 2).delayed_input_map is \
        sys.delayed_input_map
    assert _triangle(declare=False)[0].delayed_input_map is None


@needs_jit
@pytest.mark.parametrize("graph, kw", [
    ("lattice", {}),
    # a history that jumps at t0 (second-level kink sub-steps)
    ("lattice", dict(history=0.0)),
    ("ring", dict(gain=[0.5, 2.0])),
])
def test_networks_run_the_same_with_and_without_the_reduced_reads(
        graph, kw, monkeypatch):
    edges = wc.lattice_graph(6, 6) if graph == "lattice" else \
        wc.ring_graph(30)
    gain = kw.pop("gain", 1.0)
    n = 36 if graph == "lattice" else 30
    if isinstance(gain, list):
        gain = np.random.default_rng(2).uniform(*gain, 2 * len(edges))
    net = wc.consensus_network(edges, gain=gain,
                               delays=("uniform", 0.3, 0.7, 5))
    x0 = np.random.default_rng(1).uniform(-1, 1, n)
    T = np.linspace(0, 5, 51)
    calls = _counted(monkeypatch)
    got = net.simulate(T, x0, path="vectorised", **kw)
    assert calls and got.success
    monkeypatch.undo()
    _plain(monkeypatch)
    want = net.simulate(T, x0, path="vectorised", **kw)
    np.testing.assert_array_equal(got.outputs, want.outputs)
    ref = net.simulate(T, x0, path="block", rtol=1e-10, atol=1e-12, **kw)
    assert np.abs(got.outputs - ref.outputs).max() < 2e-5


def test_sub_step_values_recompute_the_rows_they_feed():
    # ReducedValues: the derivative with some channels' values replaced
    # equals the full rhs of w with those values (sums of the replaced
    # rows in stored order); rows reading two blocks' channels do not fit
    from wavecontrol.sim.kinks import ReducedValues, _rhs_with
    sys, M = _triangle()
    rng = np.random.default_rng(7)
    w = rng.standard_normal(6)
    x = rng.standard_normal(3)

    def full(t, x_, w_):
        return -x_ + M @ w_
    red = ReducedValues(M, lambda t, x_, v: -x_ + v)
    blocks = np.empty(6, dtype=int)                  # the receivers
    blocks[M.indices] = np.repeat(np.arange(3), np.diff(M.indptr))
    assert red.fits(blocks)
    assert not red.fits(np.arange(6) % 2)
    chans = np.flatnonzero(blocks != 1)
    values = rng.standard_normal(chans.size)
    states = np.array([0, 2])
    v = M @ w
    v0 = v.copy()
    got = red(0.0, x, v, chans, values, states)
    want = _rhs_with(full, 0.0, x, w.copy(), chans, values, states)
    np.testing.assert_allclose(got, want, rtol=1e-15, atol=1e-15)
    np.testing.assert_array_equal(v, v0)         # restored
    # a round whose channels leave out some of a fed row's channels
    # (what `fits` rules out) is refused, and v is left as it was
    with pytest.raises(RuntimeError, match="blocks not re-integrated"):
        red(0.0, x, v, chans[1:], values[1:], states)
    np.testing.assert_array_equal(v, v0)
