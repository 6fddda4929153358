"""Exact stepping of discrete-time systems with integer sample delays."""

from __future__ import annotations

import numpy as np

__all__ = ["step_discrete"]


def step_discrete(upd_out, nx, ny, delays, zhist0, u_seq, x0, times,
                  max_abs):
    """Exact stepping of a discrete-time LFT with integer delays.

    ``zhist0`` (H, nd) holds what the steps read of the history: row n,
    column c is z_c[n - d_c] for n < min(d_c, H), H = min(max delay, m)
    (`history_reads`; a delay longer than the run reads only its first
    m samples of history); ``u_seq(n)`` is the input at sample n and
    ``times[n]`` its time.  Returns (states (nx, m), outputs (ny, m),
    success, message).
    """
    nsteps_total = len(times)
    d = np.asarray(delays, dtype=int)
    nd = d.size
    Z = np.empty((nsteps_total, nd))
    zh = np.asarray(zhist0, dtype=float).reshape(-1, nd) if nd else \
        np.empty((0, 0))
    chan = np.arange(nd)
    x = np.array(x0, dtype=float)
    X = np.empty((nx, nsteps_total))
    Y = np.empty((ny, nsteps_total))
    for n in range(nsteps_total):
        if not nd:
            w = np.empty(0)
        elif n < zh.shape[0]:
            w = np.where(n >= d, Z[np.maximum(n - d, 0), chan], zh[n])
        else:
            w = Z[n - d, chan]
        xn, yz = upd_out(times[n], x, u_seq(n), w)
        X[:, n] = x
        Y[:, n] = yz[:ny]
        Z[n] = yz[ny:]
        x = xn
        if nx and not (np.all(np.isfinite(x)) and np.max(np.abs(x)) <= max_abs):
            return X[:, :n + 1], Y[:, :n + 1], False, (
                f"solution blew up after step {n}: |x| = "
                f"{np.max(np.abs(x)):.3g} > max_abs = {max_abs:.3g}")
    return X, Y, True, "integration finished"



def history_reads(z_pre, delays, t0: float, dt: float, m: int) -> np.ndarray:
    """`step_discrete`'s ``zhist0`` of a run of m samples from t0: row n,
    column c the history z_pre(t0 + (n - d_c) dt)[c] for n < d_c (else
    0, unread), n < min(max delay, m); z_pre is evaluated once per
    distinct time read."""
    d = np.asarray(delays, dtype=int)
    H = min(int(d.max()) if d.size else 0, m)
    zh = np.zeros((H, d.size))
    memo: dict[int, np.ndarray] = {}
    for c, dc in enumerate(d):
        for n in range(min(int(dc), H)):
            k = n - int(dc)
            if k not in memo:
                memo[k] = np.asarray(z_pre(t0 + k * dt), dtype=float)
            zh[n, c] = memo[k][c]
    return zh
