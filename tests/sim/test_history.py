"""ChannelHistory: piecewise quartics read vectorised, three ways alike."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wavecontrol.sim import kernels
from wavecontrol.sim.history import ChannelHistory


def _filled(nd=300, npieces=60, seed=0):
    rng = np.random.default_rng(seed)
    h = ChannelHistory(nd, 4, capacity=8, keep=np.inf)
    edges = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.1,
                                                          npieces))])
    for j in range(npieces):
        h.append(edges[j], edges[j + 1], rng.standard_normal((nd, 5)))
    return h, edges, rng


def _direct(h, edges, s, k):
    """Evaluate channel k at time s from the stored pieces, by hand."""
    j = min(max(np.searchsorted(edges, s, side="right") - 1, 0),
            len(edges) - 2)
    th = np.clip((s - edges[j]) / (edges[j + 1] - edges[j]), 0, 1)
    return np.polyval(h._coef[j, k][::-1], th)


def test_lookup_matches_direct_evaluation():
    h, edges, rng = _filled()
    s = rng.uniform(0, edges[-1], (7, h.nchannels))
    v = h(s)
    for r in range(7):
        for k in range(0, h.nchannels, 37):
            assert v[r, k] == pytest.approx(_direct(h, edges, s[r, k], k),
                                            rel=1e-12, abs=1e-12)


def test_cursor_and_sorted_reads_agree_with_binary_search():
    h, edges, rng = _filled()
    nd = h.nchannels
    tau = rng.uniform(0.05, 1.0, nd)
    t, hstep = 2.5, 0.08
    c = np.array([0.2, 0.3, 0.8, 8 / 9, 1.0])
    s = (t + c[:, None] * hstep) - tau
    start = h.cursor(t - tau)
    ref = h(s)
    np.testing.assert_allclose(h(s, s, start=start), ref, rtol=0, atol=0)
    np.testing.assert_allclose(h.read_sorted(s, s, start), ref, rtol=1e-14,
                               atol=1e-14)
    # a channel subset through the general path
    k = np.arange(0, nd, 5)
    np.testing.assert_allclose(h(s[:, k], s[:, k], start=start[k], chans=k),
                               ref[:, k], rtol=0, atol=0)


def test_side_of_a_breakpoint_is_chosen_by_the_index_time():
    h = ChannelHistory(1, 4)
    h.append(0.0, 1.0, np.array([[1.0, 0, 0, 0, 0]]))     # 1 on [0, 1]
    h.append(1.0, 2.0, np.array([[5.0, 0, 0, 0, 0]]))     # 5 on [1, 2]
    s = np.array([[1.0]])
    assert h(s, s - 1e-9)[0, 0] == 1.0
    assert h(s, s + 1e-9)[0, 0] == 5.0


def test_old_pieces_are_dropped_but_the_window_is_kept():
    h = ChannelHistory(2, 4, capacity=4, keep=0.35)
    for j in range(40):
        h.append(0.1 * j, 0.1 * (j + 1), np.full((2, 5), float(j)) *
                 np.array([1, 0, 0, 0, 0]))
    assert h.npieces < 40                     # pruned
    s = np.full((1, 2), 3.7)                  # inside the kept window
    np.testing.assert_allclose(h(s), [[37.0, 37.0]])
    with pytest.raises(RuntimeError, match="contiguous"):
        h.append(5.0, 6.0, np.zeros((2, 5)))


@pytest.mark.parametrize("with_sub", [False, True])
def test_a_store_that_grows_keeps_only_the_window(with_sub):
    # 8 pieces fill the store of 8: one (of the 8 // 4 needed to shift) is
    # older than the window, so the store doubles and takes the other 7;
    # every value in the window reads as appended (piece j is the constant
    # 10 j + k for channel k; its sub-pieces, on channel 1, 100 + 10 j + i)
    h = ChannelHistory(3, 4, capacity=8, keep=0.4)
    edges = np.array([0.0, 0.1, 0.2, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55,
                      0.6])

    def const(v):
        c = np.zeros((np.size(v), 5))
        c[:, 0] = v
        return c
    for j in range(9):
        t0, t1 = edges[j], edges[j + 1]
        tm = 0.5 * (t0 + t1)
        sub = ([1, 1], [t0, tm], [tm, t1], const([100 + 10 * j,
                                                  101 + 10 * j])) \
            if with_sub else None
        h.append(t0, t1, const(10.0 * j + np.arange(3)), sub=sub)
    assert h._coef.shape[0] == 16
    assert h.npieces == 8 and h.t_start == 0.1 and h.shifted == 1
    for j in range(1, 9):
        t0, t1 = edges[j], edges[j + 1]
        s = np.full((2, 3), t0 + 0.25 * (t1 - t0))
        s[1] = t0 + 0.75 * (t1 - t0)
        want = np.array([10.0 * j + np.arange(3)] * 2)
        if with_sub:
            want[:, 1] = [100 + 10 * j, 101 + 10 * j]
        np.testing.assert_array_equal(h(s), want)
        cur = np.zeros(3, dtype=np.int64)
        np.testing.assert_array_equal(h(s, start=cur), want)


needs_jit = pytest.mark.skipif(not kernels.available(),
                               reason="compiled reads not built")


@pytest.fixture(params=["numpy", "compiled"])
def reads(request, monkeypatch):
    """Histories made in the test read in numpy, or compiled (skipped if
    the extension is not built)."""
    if request.param == "numpy":
        monkeypatch.setattr(kernels, "MIN_CHANNELS", 10 ** 9)
    elif not kernels.available():
        pytest.skip("compiled reads not built")
    return request.param


@needs_jit
@pytest.mark.parametrize("rows", ["stages", "unsorted", "one", "outside"])
def test_compiled_reads_are_bit_identical_to_numpy(rows):
    h, edges, rng = _filled(nd=500, npieces=80, seed=3)
    nd = h.nchannels
    tau = rng.uniform(0.05, 1.0, nd)
    t, hstep = 2.5, 0.08
    c = {"stages": np.array([0.2, 0.3, 0.8, 8 / 9, 1.0]),
         "unsorted": np.array([0.2, 0.3, 0.8, 8 / 9, 1.0, 0.25, 0.5,
                               0.75, 0.625]),
         "one": np.array([0.0]),
         # past the last piece and before the first: clipped like numpy
         "outside": np.array([0.0, 40.0])}[rows]
    rows_t = t + c * hstep
    if rows == "outside":
        rows_t = np.array([-3.0, edges[-1] + 2.0])
        tau = np.zeros(nd)
    shifts = (0.5 - c) * 1e-9 * hstep
    start = np.zeros(nd, dtype=np.int64) if rows == "outside" else \
        h.cursor(t - tau)
    s = rows_t[:, None] - tau
    ref = h(s, s + shifts[:, None], start=start.copy())
    out = np.empty_like(ref)
    kernels.read_rows(h._tb, h._n, h._coef, h._chan, tau, rows_t, shifts,
                      start, out, h._sub())
    np.testing.assert_array_equal(out, ref)
    # and the cursor walk
    cur = h.cursor(t - 0.4 - tau)
    want = h.advance(cur, t - tau)
    kernels.advance(h._tb, h._n, cur, t, tau)
    np.testing.assert_array_equal(cur, want)


@needs_jit
@pytest.mark.parametrize("n", [3, 300])
def test_simulations_are_the_same_with_compiled_and_numpy_reads(
        monkeypatch, n):
    # a ring of n nodes: 2n channels (n = 3: no cursors in numpy), with
    # kink sub-steps (delays 0.3-0.7 s inside [0, 2])
    import wavecontrol as wc
    net = wc.consensus_network(wc.ring_graph(n),
                               delays=("uniform", 0.3, 0.7, 4))
    x0 = np.random.default_rng(2).uniform(-1, 1, n)
    T = np.linspace(0, 2, 21)
    assert ChannelHistory(2 * n, 4).compiled
    fast = net.simulate(T, x0, path="vectorised").outputs
    monkeypatch.setattr(kernels, "MIN_CHANNELS", 10 ** 9)
    assert not ChannelHistory(2 * n, 4).compiled
    slow = net.simulate(T, x0, path="vectorised").outputs
    np.testing.assert_array_equal(fast, slow)


def test_outputs_read_after_old_pieces_are_dropped(monkeypatch):
    # y = x(t - 1) read at the output times after the step's append has
    # dropped old pieces (80 s forced at 3 rad/s: over 200 dropped).  Two
    # bugs did show here: pieces were dropped behind the step's end, not
    # its start, so an output inside the step could find its piece gone
    # (0.015 off at one sample); and the step-end cursors left by the stage
    # read were not shifted like the others (stale, caught by the C read)
    import control as ct
    import wavecontrol as wc
    core = ct.nlsys(lambda t, x, u, p: -u[0:1] + np.sin(3 * t),
                    lambda t, x, u, p: np.array([u[0], x[0]]),
                    inputs=["w"], outputs=["y", "z"], states=1)
    sys = wc.DelaySystem(core, [1.0])
    T = np.linspace(0, 80, 801)
    dropped = [0]
    make_room = ChannelHistory._make_room

    def spy(self, t_now):
        make_room(self, t_now)
        dropped[0] = max(dropped[0], self.shifted)

    monkeypatch.setattr(ChannelHistory, "_make_room", spy)
    runs = []
    for compiled in ([True, False] if kernels.available() else [False]):
        if not compiled:
            monkeypatch.setattr(kernels, "MIN_CHANNELS", 10 ** 9)
        r = wc.simulate(sys, T, 0, [1.0])
        assert r.success and dropped[0] > 200
        # y(t) = x(t - 1), x on the grid 10 samples earlier
        np.testing.assert_allclose(r.outputs[0, 10:], r.states[0, :-10],
                                   rtol=0, atol=1e-6)
        runs.append(r.outputs)
    np.testing.assert_array_equal(runs[0], runs[-1])


def test_shared_rows_read_like_duplicated_channels(reads):
    nd = 40
    rng = np.random.default_rng(5)
    shared = np.arange(nd) - (np.arange(nd) % 3)       # triples share a row
    full = ChannelHistory(nd, 4, capacity=4)
    rows = ChannelHistory(nd, 4, capacity=4, shared=shared)
    assert rows.compiled == full.compiled == (reads == "compiled")
    assert rows.nrows == len(range(0, nd, 3))
    edges = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.1, 30))])
    for j in range(30):
        c = rng.standard_normal((nd, 5))[shared]         # consistent pieces
        full.append(edges[j], edges[j + 1], c)
        rows.append(edges[j], edges[j + 1], c if j % 2 else
                    c[rows.representatives])
    tau = rng.uniform(0.05, 1.0, nd)
    t, hstep = 2.0, 0.05
    c = np.array([0.2, 0.3, 0.8, 8 / 9, 1.0])
    rows_t, shifts = t + c * hstep, (0.5 - c) * 1e-9 * hstep
    got = rows.read_rows(rows_t, shifts, tau, rows.cursor(t - tau))
    want = full.read_rows(rows_t, shifts, tau, full.cursor(t - tau))
    np.testing.assert_array_equal(got, want)
    s = rng.uniform(0, edges[-1], (3, nd))
    np.testing.assert_array_equal(rows(s), full(s))
    bad = rng.standard_normal((nd, 5))
    with pytest.raises(ValueError, match="shares its entry"):
        rows.append(edges[-1], edges[-1] + 0.1, bad)


@pytest.mark.slow
def test_compiled_reads_can_be_switched_off():
    import os
    import subprocess
    import sys
    env = dict(os.environ, WAVECONTROL_NO_COMPILED="1")
    out = subprocess.run(
        [sys.executable, "-c", "from wavecontrol.sim import kernels, history; "
         "print(kernels.available(), "
         "history.ChannelHistory(5000, 4).compiled)"],
        capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_shared_rows_with_no_channels():
    h = ChannelHistory(0, 4, shared=np.zeros(0, dtype=int))
    assert h.nrows == 0 and h.unshared(np.zeros(0)) is None


@needs_jit
def test_threaded_reads_equal_one_thread(monkeypatch):
    h, edges, rng = _filled(nd=3000, npieces=40, seed=7)
    tau = rng.uniform(0.05, 1.0, h.nchannels)
    t, hstep = 2.0, 0.05
    c = np.array([0.2, 0.3, 0.8, 8 / 9, 1.0])
    args = (h._tb, h._n, h._coef, h._chan, tau, t + c * hstep,
            (0.5 - c) * 1e-9 * hstep, h.cursor(t - tau))
    monkeypatch.setattr(kernels, "MIN_CHANNELS_THREADED", 100)
    outs = []
    # as many threads as the usable cores (more would be capped, warning)
    for nt in ("1", str(max(2, kernels._cores()))):
        monkeypatch.setenv("WAVECONTROL_THREADS", nt)
        out = np.empty((5, h.nchannels))
        kernels.read_rows(*args, out, h._sub())
        outs.append(out)
    np.testing.assert_array_equal(outs[0], outs[1])
    monkeypatch.setenv("WAVECONTROL_THREADS", "two")
    with pytest.raises(ValueError, match="WAVECONTROL_THREADS"):
        kernels.read_rows(*args, np.empty((5, h.nchannels)), h._sub())


def test_sub_pieces_replace_their_rows_piece_in_every_read(reads):
    # rows 3 and 7 split the piece [1, 2] at 1.25 / (1.5, 1.6): reads there
    # must follow the sub-pieces' own polynomials (checked by hand), the
    # other rows their piece; and pruning old pieces keeps them
    nd = 40
    rng = np.random.default_rng(11)
    h = ChannelHistory(nd, 4, capacity=4, keep=2.5)
    assert h.compiled == (reads == "compiled")
    whole = rng.standard_normal((nd, 5))
    before = rng.standard_normal((nd, 5))
    h.append(0.0, 1.0, before)
    subs = [(3, 1.0, 1.25), (3, 1.25, 2.0), (7, 1.0, 1.5), (7, 1.5, 1.6),
            (7, 1.6, 2.0)]
    sc = rng.standard_normal((len(subs), 5))
    h.append(1.0, 2.0, whole, sub=(
        [r for r, _, _ in subs], [a for _, a, _ in subs],
        [b for _, _, b in subs], sc))
    assert h.nsub == 5

    def want(k, s):
        for e, (r, a, b) in enumerate(subs):
            if r == k and a <= s <= b:
                return np.polyval(sc[e][::-1], (s - a) / (b - a))
        return np.polyval((whole if s >= 1 else before)[k][::-1], s % 1.0)

    t = np.array([1.1, 1.3, 1.55, 1.62, 1.9])       # stage-like rows
    shifts = np.zeros(t.size)
    for rnd in range(2):
        tau = np.zeros(nd)
        if rnd == 0:
            tau[::2] = 0.15           # even channels straddle two pieces
        got_rows = h.read_rows(t, shifts, tau, h.cursor(t[0] - tau))
        got_call = h(t[:, None] - tau)
        for k in (0, 3, 6, 7, nd - 1):
            ref = [want(k, s) for s in t - tau[k]]
            np.testing.assert_allclose(got_rows[:, k], ref, rtol=1e-13,
                                       atol=1e-13)
            np.testing.assert_allclose(got_call[:, k], ref, rtol=1e-13,
                                       atol=1e-13)
        np.testing.assert_array_equal(got_rows, got_call)
        # per-channel times for a subset of channels (sub-steps' reads)
        chans = np.arange(1, nd, 2)
        S = t[:, None] + rng.uniform(-0.05, 0.05, chans.size)
        got_at = h.read_at(S, S, chans, h.cursor(S[0]))
        np.testing.assert_array_equal(got_at, h(S, chans=chans))
        for j in (1, 3, 7 // 2):
            np.testing.assert_allclose(
                got_at[:, j], [want(chans[j], v) for v in S[:, j]],
                rtol=1e-13, atol=1e-13)
        if rnd == 0:
            # fill the store: the first piece goes, the split one stays
            for j in range(2, 5):
                h.append(float(j), j + 1.0, rng.standard_normal((nd, 5)))
            assert h.shifted == 1 and h.nsub == 5 and h.t_start == 1.0


@needs_jit
def test_compiled_read_of_no_rows():
    h, edges, rng = _filled(nd=50, npieces=5, seed=3)
    assert h.compiled
    tau = rng.uniform(0.0, 0.1, h.nchannels)
    got = h.read_rows(np.empty(0), np.empty(0), tau, h.cursor(0.2 - tau))
    assert got.shape == (0, h.nchannels)


def test_the_compiled_reads_are_built_where_a_c_compiler_is():
    import shutil
    import sysconfig
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if shutil.which(cc) is None:
        pytest.skip(f"no C compiler ({cc}): the extension is optional")
    import wavecontrol
    try:
        import wavecontrol.sim._reads            # noqa: F401  (built at install)
    except ImportError:
        pytest.fail(
            f"wavecontrol was imported from {wavecontrol.__path__[0]}, "
            f"which has no compiled reads: run the tests against the "
            f"installed package (`pytest`, not `python -m pytest`, which "
            f"puts a checkout's source tree first), or install the checkout "
            f"in place (`pip install -e .`)")


@needs_jit
def test_compiled_reads_reject_bad_arrays():
    h, edges, rng = _filled(nd=50, npieces=5, seed=2)
    nd = h.nchannels
    tau = rng.uniform(0.0, 0.1, nd)
    rows_t, shifts = np.array([0.3, 0.35]), np.zeros(2)

    def read(**kw):
        a = dict(tb=h._tb, n=h._n, coef=h._coef, rows=h._chan, tau=tau,
                 rows_t=rows_t, shifts=shifts, cur=h.cursor(0.3 - tau),
                 out=np.empty((2, nd)))
        a.update(kw)
        kernels.read_rows(*a.values(), h._sub())

    read()
    with pytest.raises(TypeError, match="rows must be a 1-d array of int64"):
        read(rows=h._chan.astype(np.int32))
    with pytest.raises(TypeError, match="out must be a C-contiguous "
                                        "writable"):
        read(out=np.empty((nd, 2)).T)
    with pytest.raises(ValueError, match="tau, cur, nxt and the columns"):
        read(tau=tau[:-1])
    with pytest.raises(ValueError, match="one entry per row of out"):
        read(rows_t=np.array([0.3]), shifts=np.zeros(1))
    with pytest.raises(ValueError, match="shorter than n pieces"):
        read(n=h._n + 50)
    bad = h.cursor(0.3 - tau)
    bad[7] = h._n
    with pytest.raises(ValueError, match="cursor or sub-piece index lies "
                                         "outside the history"):
        read(cur=bad)
    badrows = h._chan.copy()
    badrows[3] = h.nrows
    with pytest.raises(ValueError, match="row, cursor"):
        read(rows=badrows)
    # a sub-piece index past the sub-pieces
    sptr, sfirst, skey, sta, stb, scoef = h._sub()
    sptr = np.arange(sptr.size, dtype=np.int64)         # one per piece
    sfirst = np.full((h._n, h.nrows), 99, dtype=np.int64)
    one = (sptr, sfirst, np.zeros(h._n, dtype=np.int64), np.zeros(h._n),
           np.ones(h._n), np.zeros((h._n, 5)))
    with pytest.raises(ValueError, match="sub-piece index"):
        kernels.read_rows(h._tb, h._n, h._coef, h._chan, tau,
                          rows_t[::-1].copy(),
                          shifts, h.cursor(0.3 - tau), np.empty((2, nd)),
                          one)
    # sptr says a piece has sub-pieces, but there are none (ns = 0)
    none = (sptr, np.empty((0, 0), dtype=np.int64),
            np.empty(0, dtype=np.int64), np.empty(0), np.empty(0),
            np.empty((0, 5)))
    with pytest.raises(ValueError, match="sub-piece index"):
        kernels.read_rows(h._tb, h._n, h._coef, h._chan, tau,
                          rows_t[::-1].copy(), shifts, h.cursor(0.3 - tau),
                          np.empty((2, nd)), none)
    with pytest.raises(ValueError, match="cursor lies outside the history"):
        kernels.advance(h._tb, h._n, bad, 0.3, tau)
    with pytest.raises(TypeError, match="advance: cur must be a 1-d array "
                                        "of int64"):
        kernels.advance(h._tb, h._n, bad.astype(np.int32), 0.3, tau)
    with pytest.raises(TypeError, match="n must be a whole number"):
        kernels.advance(h._tb, 2.5, bad, 0.3, tau)
    with pytest.raises(TypeError, match="20 or 22 arguments expected"):
        kernels._state["read"](h._tb)
    # the chunked form (threads sharing a counter)
    a = (h._tb, h._n, h._coef, h._chan, tau, rows_t, shifts, None, None,
         h.cursor(0.3 - tau), np.empty(nd, dtype=np.int64),
         np.empty((2, nd)), 0, nd, *h._sub())
    with pytest.raises(ValueError, match="chunk must be >= 1"):
        kernels._state["read"](*a, np.zeros(1, dtype=np.int64), 0)
    with pytest.raises(ValueError, match="counter must start at >= 0"):
        kernels._state["read"](*a, np.full(1, -5, dtype=np.int64), 7)
    ro = np.zeros(1, dtype=np.int64)
    ro.setflags(write=False)
    with pytest.raises(TypeError, match="counter must be a C-contiguous "
                                        "writable"):
        kernels._state["read"](*a, ro, 7)
    # one caller taking every chunk of 7 reads what the plain form reads
    counter = np.zeros(1, dtype=np.int64)
    kernels._state["read"](*a, counter, 7)
    plain = np.empty((2, nd))
    kernels._state["read"](*a[:11], plain, *a[12:])
    np.testing.assert_array_equal(a[11], plain)
    assert counter[0] >= nd


@needs_jit
@pytest.mark.parametrize("where", ["cursor", "row"])
def test_a_bad_index_ahead_leaves_the_channels_before_it_read(where):
    # the loop fetches the coefficients of channels ahead of the one it
    # reads: an index far outside the history a few channels on is refused
    # when that channel is reached, and every channel before it holds the
    # value the numpy read gives
    h, edges, rng = _filled(nd=64, npieces=30, seed=5)
    nd = h.nchannels
    tau = rng.uniform(0.1, 0.5, nd)
    rows_t = 1.2 + np.array([0.2, 0.3, 0.8, 8 / 9, 1.0]) * 0.05
    shifts = np.zeros(5)
    cur = h.cursor(rows_t[0] - tau)
    rows = h._chan.copy()
    bad = 40
    if where == "cursor":
        cur[bad] = 2 ** 40
    else:
        rows[bad] = -2 ** 40
    out = np.full((5, nd), np.nan)
    with pytest.raises(ValueError, match="lies outside the history"):
        kernels.read_rows(h._tb, h._n, h._coef, rows, tau, rows_t, shifts,
                          cur, out, h._sub())
    s = rows_t[:, None] - tau[:bad]
    want = h(s, s, start=h.cursor(rows_t[0] - tau[:bad]),
             chans=np.arange(bad))
    np.testing.assert_array_equal(out[:, :bad], want)
    # (the channels from the bad one on are not read)
    assert np.isnan(out[:, bad:]).all()


@pytest.mark.slow
def test_a_missing_extension_warns_once_for_large_histories(monkeypatch):
    import subprocess
    import sys
    import warnings
    # in a fresh process with the extension made unimportable
    code = ("import sys, warnings; sys.modules['wavecontrol.sim._reads'] = None; "
            "from wavecontrol.sim import kernels, history; "
            "warnings.simplefilter('always'); "
            "with_ws = []\n"
            "for nd in (100, 3000, 3000):\n"
            "    with warnings.catch_warnings(record=True) as ws:\n"
            "        h = history.ChannelHistory(nd, 4)\n"
            "    with_ws.append(len(ws))\n"
            "print(kernels.available(), h.compiled, with_ws, "
            "ws and str(ws[0].message) or '')")
    import os
    env = {k: v for k, v in os.environ.items()
           if k != "WAVECONTROL_NO_COMPILED"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True,
                         text=True, check=True, env=env).stdout
    # one warning: for the large history only, and only the first time
    assert out.startswith("False False [0, 1, 0]"), out
    # switched off on purpose: no warning
    monkeypatch.setitem(kernels._state, "loaded", True)
    monkeypatch.setitem(kernels._state, "read", None)
    monkeypatch.setitem(kernels._state, "why", None)
    monkeypatch.setitem(kernels._state, "warned", False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not ChannelHistory(5000, 4).compiled
    # missing: the message names the cause and the fix
    monkeypatch.setitem(kernels._state, "why", "no module named _reads")
    with pytest.warns(kernels.CompiledReadsMissing,
                      match=r"missing \(no module named _reads\).*5000 "
                            r"channels.*C compiler.*WAVECONTROL_NO_COMPILED"):
        ChannelHistory(5000, 4)


@needs_jit
@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(1, 40), st.integers(1, 12), st.integers(1, 7),
       st.booleans(), st.integers(0, 2 ** 32 - 1))
def test_compiled_reads_equal_numpy_on_random_histories(nd, npieces, m,
                                                        ordered, seed):
    # random pieces (some with sub-pieces on random rows), delays, stage
    # rows in or out of order, per-channel times: the C loop and the numpy
    # reads agree bit for bit, and so do their cursors
    _compare_compiled_and_numpy_reads(nd, npieces, m, ordered, seed)


@needs_jit
@pytest.mark.parametrize("m", [8, 9, 13])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compiled_ordered_reads_of_many_rows_equal_numpy(m, seed):
    # more ordered rows than the loop keeps in registers (8): the same
    # values and cursors as the numpy reads, on many channels so that
    # every path (one piece, one boundary, sub-pieces) is taken
    _compare_compiled_and_numpy_reads(300, 10, m, True, seed)


def _compare_compiled_and_numpy_reads(nd, npieces, m, ordered, seed):
    rng = np.random.default_rng(seed)
    h = ChannelHistory(nd, 4, capacity=4, keep=np.inf)
    edges = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.3,
                                                          npieces))])
    for j in range(npieces):
        t0, t1 = edges[j], edges[j + 1]
        sub = None
        split = np.flatnonzero(rng.random(nd) < 0.3)
        if rng.random() < 0.5 and split.size:
            rows, ta, tb = [], [], []
            for q in split:
                cuts = np.sort(rng.uniform(t0, t1, rng.integers(1, 4)))
                pts = np.concatenate([[t0], cuts, [t1]])
                rows += [q] * (pts.size - 1)
                ta += list(pts[:-1])
                tb += list(pts[1:])
            sub = (rows, ta, tb, rng.standard_normal((len(rows), 5)))
        h.append(t0, t1, rng.standard_normal((nd, 5)), sub=sub)
    assert h.compiled
    tau = rng.uniform(0.0, edges[-1], nd)
    tau[rng.random(nd) < 0.2] = 0.0
    t = rng.uniform(0.0, edges[-1] * 1.1)
    hstep = rng.uniform(0.001, 0.5)
    c = np.sort(rng.random(m)) if ordered else rng.random(m)
    rows_t = t + c * hstep
    shifts = (0.5 - c) * 1e-9 * hstep
    start = h.cursor(rows_t.min() - tau + shifts.min() - 1e-12)
    s = rows_t[:, None] - tau
    want = h(s, s + shifts[:, None], start=start.copy())
    got = np.empty_like(want)
    nxt = np.empty(nd, dtype=np.int64)
    kernels.read_rows(h._tb, h._n, h._coef, h._chan, tau, rows_t, shifts,
                      start.copy(), got, h._sub(), nxt=nxt)
    np.testing.assert_array_equal(got, want)
    if ordered:
        # the cursors left: each channel's piece of the last row
        np.testing.assert_array_equal(
            nxt, h.advance(start.copy(), rows_t[-1] - tau + shifts[-1]))
    # per-channel times for a subset of the channels
    chans = np.flatnonzero(rng.random(nd) < 0.6)
    if chans.size:
        S = rng.uniform(-0.1, edges[-1] + 0.1, (m, chans.size))
        cur = h.cursor(S.min(axis=0))
        np.testing.assert_array_equal(h.read_at(S, S, chans, cur),
                                      h(S, S, chans=chans))


# ------------------------------------------------------------------------
# the initial history is called only where a channel reads it
# ------------------------------------------------------------------------
import control as ct          # noqa: E402

import wavecontrol as wc      # noqa: E402


class _Recorded:
    """phi(t) = f(t) on [lo, hi] only (an error elsewhere), recording the
    times it is called at."""

    def __init__(self, f, lo, hi):
        self.f, self.lo, self.hi, self.calls = f, lo, hi, []

    def __call__(self, t):
        self.calls.append(t)
        if not self.lo <= t <= self.hi:
            raise ValueError(f"history called at t = {t!r}, outside "
                             f"[{self.lo}, {self.hi}]")
        return self.f(t)


def _integrator(rhs=lambda t, x, w, p: -w):
    return ct.nlsys(rhs, lambda t, x, w, p: x, inputs=1, outputs=1,
                    states=1)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_ddetst_b1_history_defined_only_where_read(rtol):
    # DDETST B1 (Neves 1975): y'(t) = 1 - y(exp(1 - 1/t)), t >= 0.1, with
    # y = log t on (0, 0.1]; exact solution log t.  The read time
    # exp(1 - 1/t) increases from exp(-9) at t = 0.1, so log is called on
    # [exp(-9), 0.1] only, though max_delay reaches below 0 (the delay
    # t - exp(1 - 1/t) is at most 0.2036 on [0.1, 0.8]; it vanishes at
    # t = 1, where the run stops short)
    phi = _Recorded(np.log, 0.0, 0.1)
    law = wc.varying_delay(lambda t: t - np.exp(1 - 1 / t), max_delay=0.21)
    S = wc.DelaySystem(_integrator(lambda t, x, w, p: 1 - w), [law])
    T = np.linspace(0.1, 0.8, 15)
    r = wc.simulate(S, T, history=phi, rtol=rtol, atol=rtol * 1e-2)
    assert r.success, r.message
    np.testing.assert_allclose(r.states[0], np.log(T), rtol=0,
                               atol=10 * rtol)
    assert min(phi.calls) == pytest.approx(np.exp(-9), rel=1e-12)
    assert max(phi.calls) == 0.1


def test_constant_delays_call_the_history_on_t0_minus_the_largest_only():
    # x' = -w0 - w1, delays 1 and 0.5, phi(t) = 1 + t on [-1, 0] only (an
    # error a rounding error below): on [0, 0.5] w0 = t, w1 = t + 0.5, so
    # x = 1 - t^2 - t/2 and x(0.5) = 0.5
    phi = _Recorded(lambda t: 1.0 + t, -1.0, 0.0)
    core = ct.nlsys(lambda t, x, w, p: -w[0:1] - w[1:2],
                    lambda t, x, w, p: np.concatenate([x, x, x]),
                    inputs=2, outputs=3, states=1)
    S = wc.DelaySystem(core, [1.0, 0.5])
    r = wc.simulate(S, [0.0, 0.25, 0.5], history=phi, rtol=1e-10,
                    atol=1e-12)
    assert r.success, r.message
    np.testing.assert_allclose(r.states[0], [1.0, 1 - 0.0625 - 0.125, 0.5],
                               atol=1e-9)
    assert min(phi.calls) == -1.0


def test_switched_delay_history_covers_its_earliest_read():
    # delay 0.5 on [0, 2), 3 from 2 on: the reads t - 0.5 start at -0.5,
    # and at t = 2 jump back to -1: the history is called on [-1, 0]; on
    # [0, 0.5] w = phi(t - 0.5) = t + 0.5 so x = 1 - t/2 - t^2/2
    phi = _Recorded(lambda t: 1.0 + t, -1.0, 0.0)
    law = wc.piecewise_delay([0.0, 2.0], [0.5, 3.0])
    S = wc.DelaySystem(_integrator(), [law])
    r = wc.simulate(S, [0.0, 0.5, 2.5], history=phi, rtol=1e-10, atol=1e-12)
    assert r.success, r.message
    assert r.states[0, 1] == pytest.approx(0.625, abs=1e-9)
    assert min(phi.calls) == -1.0


def test_sampled_link_history_covers_the_packet_held_at_t0():
    # packets every 0.1 s, delay 0.25: at t0 = 0 the newest arrived is the
    # one sent at -0.3 (arrived at -0.05); then those sent at -0.2, -0.1
    # arrive at 0.05 and 0.15.  x' = -w with phi = 1 + t on [-0.3, 0]:
    # x(0.05) = 1 - 0.05 * 0.7, x(0.15) = x(0.05) - 0.1 * 0.8, x(0.25) =
    # x(0.15) - 0.1 * 0.9
    phi = _Recorded(lambda t: 1.0 + t, -0.3 - 1e-15, 0.0)
    S = wc.DelaySystem(_integrator(), [wc.sampled(0.1, delay=0.25, seed=1)])
    r = wc.simulate(S, [0.0, 0.05, 0.15, 0.25], history=phi, rtol=1e-10,
                    atol=1e-12)
    assert r.success, r.message
    x1 = 1 - 0.05 * 0.7
    x2 = x1 - 0.1 * 0.8
    np.testing.assert_allclose(r.states[0], [1.0, x1, x2, x2 - 0.1 * 0.9],
                               atol=1e-9)
    assert min(phi.calls) == pytest.approx(-0.3, abs=1e-12)


def test_channel_history_callable_called_only_where_read():
    # channel_history psi(t) on [-0.5, 0] only, delay 0.5: x' = -w, w =
    # psi(t - 0.5) = 2 on [0, 0.5], so x(0.5) = x0 - 1
    psi = _Recorded(lambda t: 2.0, -0.5, 0.0)
    S = wc.DelaySystem(_integrator(), [0.5])
    r = wc.simulate(S, [0.0, 0.5], initial_state=3.0, channel_history=psi)
    assert r.states[0, 1] == pytest.approx(2.0, abs=1e-9)
    assert min(psi.calls) == -0.5


def test_stage_reader_reads_as_read_rows(reads):
    # the one-call compiled read of the steps' stages: the numpy read's
    # values bit for bit and read_rows' cursors of the last row, with no
    # sub-pieces, with some, and after the store grew
    nd = 7
    rng = np.random.default_rng(5)
    h = ChannelHistory(nd, 4, capacity=2, keep=np.inf)
    tau = rng.uniform(0.05, 0.4, nd)
    read = h.stage_reader(tau)
    if reads == "numpy":
        assert read is None
        return
    c = np.array([0.2, 0.3, 0.8, 8 / 9, 1.0])
    edges = [0.0]
    for j in range(12):
        edges.append(edges[-1] + rng.uniform(0.05, 0.2))
        sub = None
        if j == 6:                    # channel 2's piece split in two
            mid = 0.5 * (edges[-2] + edges[-1])
            sub = ([2, 2], [edges[-2], mid], [mid, edges[-1]],
                   rng.standard_normal((2, 5)))
        h.append(edges[-2], edges[-1], rng.standard_normal((nd, 5)), sub=sub)
        t = edges[-1] - 0.1
        rows_t = t + c * 0.08
        shifts = (0.5 - c) * 1e-9 * 0.08
        start = h.cursor(t - tau)
        nxt = np.empty(nd, dtype=np.int64)
        got = read(rows_t, shifts, start.copy(), nxt)
        s = rows_t[:, None] - tau
        np.testing.assert_array_equal(got, h(s, s + shifts[:, None],
                                             start=start.copy()))
        want_nxt = np.empty(nd, dtype=np.int64)
        h.read_rows(rows_t, shifts, tau, start.copy(), want_nxt)
        np.testing.assert_array_equal(nxt, want_nxt)
    assert h.nsub == 2


def _csr(n, ncols, nnz, seed):
    import scipy.sparse as sp
    rng = np.random.default_rng(seed)
    A = sp.csr_matrix((rng.standard_normal(nnz),
                       (rng.integers(0, n, nnz), rng.integers(0, ncols, nnz))),
                      shape=(n, ncols))
    return A, rng


@needs_jit
@pytest.mark.parametrize("n, ncols, nnz", [(1, 1, 1), (7, 30, 0),
                                           (50, 200, 600), (300, 90, 2000)])
def test_compiled_coupling_is_scipy_product_plus_diagonal(n, ncols, nnz):
    # bit-identical to scipy's A @ w then += d * y, and equal to a dense
    # product to rounding (empty rows included)
    A, rng = _csr(n, ncols, nnz, seed=n + nnz)
    w, d, y = rng.standard_normal(ncols), rng.standard_normal(n), \
        rng.standard_normal(n)
    got = kernels.coupling(A, d, w, y)
    ref = A @ w
    ref += d * y
    np.testing.assert_array_equal(got, ref)
    np.testing.assert_allclose(got, A.toarray() @ w + d * y, rtol=1e-12,
                               atol=1e-12)
    # a matrix of ones: its values need not be read (unit), the same sums
    assert not kernels.unit_values(A) or nnz == 0
    A.data[:] = 1.0
    assert kernels.unit_values(A)
    ref = A @ w
    ref += d * y
    np.testing.assert_array_equal(kernels.coupling(A, d, w, y, unit=True),
                                  ref)
    np.testing.assert_allclose(ref, A.toarray() @ w + d * y, rtol=1e-12,
                               atol=1e-12)


@needs_jit
def test_compiled_coupling_declines_what_it_cannot_take():
    # None (the caller computes it in scipy) for int64 indices, other
    # dtypes, non-contiguous or misshaped vectors
    A, rng = _csr(20, 40, 100, seed=5)
    w, d, y = rng.standard_normal(40), rng.standard_normal(20), \
        rng.standard_normal(20)
    assert kernels.coupling(A, d, w, y) is not None
    A64 = A.copy()
    A64.indices = A64.indices.astype(np.int64)
    A64.indptr = A64.indptr.astype(np.int64)
    assert kernels.coupling(A64, d, w, y) is None
    assert kernels.coupling(A, d, w.astype(np.float32), y) is None
    assert kernels.coupling(A, d, np.repeat(w, 2)[::2], y) is None
    assert kernels.coupling(A, d, w[:-1], y) is None
    assert kernels.coupling(A, d[:-1], w, y) is None
    assert kernels.coupling(A, d, w, list(y)) is None


@needs_jit
def test_compiled_coupling_rejects_bad_arrays():
    from wavecontrol.sim import _reads
    A, rng = _csr(20, 40, 100, seed=6)
    w, d, y = rng.standard_normal(40), rng.standard_normal(20), \
        rng.standard_normal(20)
    out = np.empty(20)
    args = [A.indptr, A.indices, A.data, w, d, y, out]
    _reads.coupling(*args)

    def call(k, v):
        a = list(args)
        a[k] = v
        _reads.coupling(*a)

    with pytest.raises(TypeError, match="7 arguments expected"):
        _reads.coupling(*args[:6])
    with pytest.raises(TypeError, match="indices must be a 1-d array of "
                                        "int32"):
        call(1, A.indices.astype(np.int64))
    with pytest.raises(TypeError, match="out must be a C-contiguous "
                                        "writable"):
        call(6, np.empty(40)[::2])
    with pytest.raises(ValueError, match="indptr must have len"):
        call(4, d[:-1])
    with pytest.raises(ValueError, match="indptr must have len"):
        call(2, A.data[:-1])
    call(2, None)                       # unit values: accepted
    np.testing.assert_array_equal(out, A.astype(bool) @ w + d * y)
    bad = A.indices.copy()
    bad[3] = 40
    with pytest.raises(ValueError, match="outside the matrix"):
        call(1, bad)
    badptr = A.indptr.copy()
    badptr[5] = badptr[4] - 1
    with pytest.raises(ValueError, match="outside the matrix"):
        call(0, badptr)


def _each_once(counts, rng, unit=False, shuffle=True):
    """A CSR matrix whose row i holds counts[i] channels, each channel in
    one row (in a random order unless not `shuffle`)."""
    import scipy.sparse as sp
    counts = np.asarray(counts)
    nd = int(counts.sum())
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    data = np.ones(nd) if unit else rng.standard_normal(nd)
    idx = rng.permutation(nd) if shuffle else np.arange(nd)
    return sp.csr_matrix((data, idx.astype(np.int32), indptr),
                         shape=(counts.size, nd))


@needs_jit
@pytest.mark.parametrize("threads", [False, True])
@pytest.mark.parametrize("unit, shuffle", [(False, True), (True, True),
                                           (False, False)])
def test_reduced_read_is_the_matrix_times_the_read(threads, unit, shuffle,
                                                   monkeypatch):
    # V = M @ W to the bit (W the plain stage read, M's sums in stored
    # order as scipy's), the cursors as the plain read's; rows without
    # channels, a row of more channels than one batch (512), sub-pieces,
    # channels in and out of order
    rng = np.random.default_rng(21)
    counts = np.concatenate([rng.integers(0, 6, 400), [1300], [0, 3]])
    M = _each_once(counts, rng, unit, shuffle)
    nd = M.shape[1]
    assert kernels.reads_each_once(M, nd)
    h = ChannelHistory(nd, 4, capacity=8, keep=np.inf)
    edges = [0.0]
    for j in range(30):
        edges.append(edges[-1] + rng.uniform(0.02, 0.08))
        sub = None
        if j == 20:
            mid = 0.5 * (edges[-2] + edges[-1])
            sub = ([5, 5, 1500, 1500], [edges[-2], mid, edges[-2], mid],
                   [mid, edges[-1], mid, edges[-1]],
                   rng.standard_normal((4, 5)))
        h.append(edges[-2], edges[-1], rng.standard_normal((nd, 5)),
                 sub=sub)
    if threads:
        monkeypatch.setattr(kernels, "MIN_CHANNELS_THREADED", 100)
        monkeypatch.setenv("WAVECONTROL_THREADS", str(max(2,
                                                          kernels._cores())))
    tau = rng.uniform(0.05, 0.6, nd)
    read = h.reduced_reader(tau, M)
    c = np.array([0.2, 0.3, 0.8, 8 / 9, 1.0])
    for t in (edges[22] - 0.01, edges[-1] - 0.03):
        rows_t = t + c * 0.05
        shifts = (0.5 - c) * 1e-9 * 0.05
        start = h.cursor(t - tau)
        nxt, want_nxt = (np.empty(nd, dtype=np.int64) for _ in range(2))
        V = read(rows_t, shifts, start.copy(), nxt)
        W = h.read_rows(rows_t, shifts, tau, start.copy(), want_nxt)
        np.testing.assert_array_equal(V, (M @ W.T).T)
        np.testing.assert_array_equal(nxt, want_nxt)
        # against a dense product: the sums themselves
        np.testing.assert_allclose(V, W @ M.toarray().T, rtol=1e-12,
                                   atol=1e-12)
        assert np.all(V[:, counts == 0] == 0.0)


@needs_jit
def test_reduced_reader_declines_what_it_cannot_take():
    import scipy.sparse as sp
    rng = np.random.default_rng(3)
    M = _each_once([2, 3, 1], rng)
    h = ChannelHistory(6, 4)
    tau = np.full(6, 0.1)
    assert h.reduced_reader(tau, M) is not None
    # a channel twice (and one missing), every channel twice, too few
    # channels; other index types and formats
    P = M.copy()
    P.indices = P.indices.copy()
    P.indices[0] = P.indices[1]
    assert not kernels.reads_each_once(P, 6)
    assert h.reduced_reader(tau, P) is None
    twice = sp.csr_matrix(np.ones((2, 6)))
    assert not kernels.reads_each_once(twice, 6)
    short = _each_once([2, 3], rng)
    assert not kernels.reads_each_once(short, 6)
    wide = M.copy()
    wide.indices = wide.indices.astype(np.int64)
    assert not kernels.reads_each_once(wide, 6)
    assert not kernels.reads_each_once(M.tocsc(), 6)
    assert ChannelHistory(5, 4).reduced_reader(tau[:5], M) is None


@needs_jit
def test_compiled_reduced_read_rejects_bad_arrays():
    from wavecontrol.sim import _reads
    h, edges, rng = _filled(nd=6, npieces=5, seed=4)
    M = _each_once([2, 3, 1], rng)
    tau = np.full(6, 0.01)
    rows_t = np.array([edges[-1] - 0.02])
    V = np.empty((1, 3))
    cur = h.cursor(rows_t[0] - tau)
    nxt = np.empty(6, dtype=np.int64)
    good = [h._tb, h._n, h._coef, h._chan, tau, rows_t, np.zeros(1),
            M.indptr, M.indices, cur, nxt, V, 0, 3, *h._sub(), M.data]
    _reads.reduced(*good)
    np.testing.assert_array_equal(V, (M @ h.read_rows(
        rows_t, np.zeros(1), tau, cur).T).T)

    def bad(pos, value, match):
        args = list(good)
        args[pos] = value
        with pytest.raises((TypeError, ValueError), match=match):
            _reads.reduced(*args)
    bad(7, M.indptr[:-1], "indptr must have")
    bad(7, M.indptr[::-1].copy(), "indptr must increase")
    bad(7, M.indptr.astype(np.int64), "indptr must be a 1-d array of int32")
    bad(20, M.data[:-1], "data as many as indices")
    bad(8, np.array([0, 1, 2, 3, 4, 9], dtype=np.int32), "outside the "
        "history")
    short = list(good)
    short[8], short[20] = M.indices[:-1], M.data[:-1]
    with pytest.raises(ValueError, match="at most the number of indices"):
        _reads.reduced(*short)
    bad(11, np.empty((2, 3)), "one entry per row")
    many = list(good)
    many[5], many[6], many[11] = np.full(9, rows_t[0]), np.zeros(9), \
        np.empty((9, 3))
    with pytest.raises(ValueError, match="more rows than a reduced read"):
        _reads.reduced(*many)
    bad(13, 4, "column range")
    bad(12, -1, "column range")
    with pytest.raises(TypeError, match="21 or 23 arguments"):
        _reads.reduced(*good[:-1])


def test_a_store_is_compacted_before_it_is_full():
    # pieces of 0.05 with a window of 0.5: once those outside the window
    # outnumber those inside, the store drops them (at 40 of 128 pieces),
    # and reads inside the window are the pieces' own values
    from wavecontrol.sim import history
    rng = np.random.default_rng(2)
    h = ChannelHistory(6, 4, capacity=128, keep=0.5)
    coefs = []
    for j in range(60):
        coefs.append(rng.standard_normal((6, 5)))
        h.append(0.05 * j, 0.05 * (j + 1), coefs[-1])
        if j + 1 < 40:
            assert h.shifted == 0
    assert h.shifted > 0 and h._coef.shape[0] == 128
    assert h._n <= history._COMPACT_FROM
    s = np.array([2.52, 2.71, 2.999])
    for k in (0, 5):
        for v, sk in zip(h(s[:, None] - np.zeros(6))[:, k], s):
            j = int(sk // 0.05)
            th = sk / 0.05 - j
            assert v == pytest.approx(np.polyval(coefs[j][k][::-1], th),
                                      rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_piece_of_states_is_stored_as_numpy_would(compiled, monkeypatch):
    # store_piece: the states in column 0, their dense output after them,
    # the same values compiled and in numpy (and for non-contiguous
    # arrays, which go to numpy)
    if compiled and not kernels.available():
        pytest.skip("compiled reads not built")
    if not compiled:
        kernels._load()
        monkeypatch.setitem(kernels._state, "store", None)
    rng = np.random.default_rng(8)
    x, Q = rng.standard_normal(7), rng.standard_normal((7, 4))
    slab = np.full((7, 5), np.nan)
    kernels.store_piece(slab, x, Q)
    np.testing.assert_array_equal(slab, np.column_stack([x, Q]))
    slab[:] = np.nan
    kernels.store_piece(slab, x[::-1], Q[::-1])
    np.testing.assert_array_equal(slab, np.column_stack([x, Q])[::-1])
    h = ChannelHistory(14, 4, shared=np.repeat(np.arange(7) * 2, 2))
    h.append(0.0, 1.0, (x, Q))
    np.testing.assert_allclose(h(np.full((1, 14), 0.5))[0],
                               np.repeat(x + Q @ 0.5 ** np.arange(1, 5), 2),
                               rtol=1e-14)


@needs_jit
def test_compiled_store_rejects_bad_arrays():
    from wavecontrol.sim import _reads
    x, Q, slab = np.zeros(3), np.zeros((3, 4)), np.zeros((3, 5))
    with pytest.raises(TypeError, match="3 arguments expected"):
        _reads.store(slab, x)
    with pytest.raises(ValueError, match=r"slab must be \(rows, 5\)"):
        _reads.store(np.zeros((3, 4)), x, Q)
    with pytest.raises(ValueError, match=r"Q \(rows, 4\)"):
        _reads.store(slab, x, np.zeros((2, 4)))
    with pytest.raises(TypeError, match="slab must be a C-contiguous "
                                        "writable float64 array"):
        _reads.store(np.zeros((5, 3)).T, x, Q)
    with pytest.raises(TypeError, match="x must be a 1-d array of float64"):
        _reads.store(slab, x.astype(np.int64), Q)
