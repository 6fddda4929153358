"""sweep(): grids, random points, backends, failures, reproducibility."""

import cloudpickle
import numpy as np
import pandas as pd
import pytest

import wavecontrol as wc
from wavecontrol.sweep import grid, random_points
import sweep_funcs

cloudpickle.register_pickle_by_value(sweep_funcs)


def test_grid_order_and_values_serial():
    df = wc.sweep(sweep_funcs.decay, {"a": [0.5, 1.0], "tau": [0.2, 0.4]},
                  backend="serial")
    assert list(df.columns) == ["a", "tau", "x_half", "x5", "error"]
    assert df[["a", "tau"]].values.tolist() == [[0.5, 0.2], [0.5, 0.4],
                                                [1.0, 0.2], [1.0, 0.4]]
    # exact on the first interval: x = 1 - a t
    np.testing.assert_allclose(df.x_half, 1 - df.a * df.tau / 2, atol=1e-9)
    assert df.error.isna().all()


def test_local_backend_matches_serial_and_keeps_order():
    pts = {"a": [0.2, 0.6, 1.0, 1.4], "tau": [0.3, 1.1]}
    a = wc.sweep(sweep_funcs.decay, pts, backend="serial")
    b = wc.sweep(sweep_funcs.decay, pts, backend="local", n_workers=2)
    pd.testing.assert_frame_equal(a, b)


def test_failed_point_is_reported_not_raised():
    df = wc.sweep(sweep_funcs.fails_for_negative,
                  [{"a": 1.0, "tau": 2.0}, {"a": -1.0, "tau": 2.0}],
                  backend="local", n_workers=2)
    assert df.value[0] == 2.0 and pd.isna(df.error[0])
    assert np.isnan(df.value[1])
    assert "ValueError: a must be >= 0" in df.error[1]


def test_random_points_reproducible_and_seed_sensitive():
    draws = {"delays": lambda rng: rng.uniform(0.3, 0.7, size=10)}
    a = wc.sweep(sweep_funcs.mean_of, draws, samples=20, seed=3,
                 backend="serial")
    b = wc.sweep(sweep_funcs.mean_of, draws, samples=20, seed=3,
                 backend="local", n_workers=2)
    c = wc.sweep(sweep_funcs.mean_of, draws, samples=20, seed=4,
                 backend="serial")
    np.testing.assert_array_equal(a.value, b.value)
    assert not np.array_equal(a.value, c.value)
    # the table holds the drawn parameters and the right function values
    np.testing.assert_allclose(a.value, [np.mean(d) for d in a.delays])


@pytest.mark.slow
def test_dask_local_cluster_matches_local():
    pytest.importorskip("dask.distributed")
    draws = {"delays": lambda rng: rng.uniform(0.3, 0.7, size=10)}
    a = wc.sweep(sweep_funcs.mean_of, draws, samples=30, seed=1,
                 backend="local", n_workers=2)
    b = wc.sweep(sweep_funcs.mean_of, draws, samples=30, seed=1,
                 backend="dask", n_workers=2)
    np.testing.assert_array_equal(a.value, b.value)
    assert b.error.isna().all()


def test_grid_and_random_points_helpers():
    assert grid(a=[1, 2], b=[3]) == [{"a": 1, "b": 3}, {"a": 2, "b": 3}]
    p1 = random_points(3, seed=0, x=lambda rng: rng.normal())
    p2 = random_points(3, seed=0, x=lambda rng: rng.normal())
    assert p1 == p2 and len(p1) == 3


def test_sweep_error_paths():
    f = sweep_funcs.fails_for_negative
    with pytest.raises(ValueError, match="backend"):
        wc.sweep(f, {"a": [1], "tau": [1]}, backend="gpu")
    with pytest.raises(TypeError, match="callable"):
        wc.sweep(3, {"a": [1]})
    with pytest.raises(TypeError, match="does not take"):
        wc.sweep(f, {"a": [1], "b": [1]}, backend="serial")
    with pytest.raises(ValueError, match="seed given without samples"):
        wc.sweep(f, {"a": [1], "tau": [1]}, seed=1)
    with pytest.raises(ValueError, match="scheduler"):
        wc.sweep(f, {"a": [1], "tau": [1]}, scheduler="tcp://x:1")
    with pytest.raises(ValueError, match="empty"):
        wc.sweep(f, [])
    with pytest.raises(TypeError, match="parameters\\[0\\]"):
        wc.sweep(f, [1, 2])
    with pytest.raises(ValueError, match="n_workers"):
        wc.sweep(f, {"a": [1], "tau": [1]}, n_workers=0)
    with pytest.raises(TypeError, match="sequence"):
        grid(a=3)
    with pytest.raises(ValueError, match="positive"):
        random_points(0)


@pytest.mark.slow
def test_chain_monte_carlo_same_on_local_and_dask_and_reproducible():
    """200 random delay draws of the paper's 6-agent leaderless chain."""
    pytest.importorskip("dask.distributed")
    from wavecontrol.paper.leaderless_chain import agreement_with_delays
    draws = {"delays": lambda rng: rng.uniform(0.3, 0.7, size=10)}
    kw = dict(samples=200, seed=2024, n_workers=2)
    a = wc.sweep(agreement_with_delays, draws, backend="local", **kw)
    b = wc.sweep(agreement_with_delays, draws, backend="dask", **kw)
    c = wc.sweep(agreement_with_delays, draws, backend="local", **kw)
    assert len(a) == 200 and a.error.isna().all()
    cols = ["value", "spread", "time_to_agreement"]
    pd.testing.assert_frame_equal(a[cols], b[cols])
    pd.testing.assert_frame_equal(a[cols], c[cols])
    for x, y in zip(a.delays, b.delays):
        np.testing.assert_array_equal(x, y)
    # Theorem 3: every draw agrees; the value depends on the delays
    assert (a.spread < 1e-2).all()
    assert a.value.std() > 1e-3
