"""Checks of delay values and signal names shared by the core's builders:
`check_delays` (the package's one delay check) and `set_labels` (fast
naming of many signals)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .arrays import real_array

__all__: list[str] = []


def set_labels(sys, inputs=None, outputs=None, states=None) -> None:
    """Name a system's signals, as python-control's ``set_inputs`` /
    ``set_outputs`` / ``set_states`` with lists of names do, but with one
    pass over each list (python-control matches a regular expression per
    name, which for the 10^5 signals of a large network costs a tenth of a
    second).  The same rule: names are strings without '.'."""
    for kind, labels in (("input", inputs), ("output", outputs),
                         ("state", states)):
        if labels is None:
            continue
        labels = list(labels)
        try:
            joined = "".join(labels)
        except TypeError:
            raise TypeError(f"{kind} names must be strings") from None
        if "." in joined:
            bad = next(v for v in labels if "." in v)
            raise ValueError(f"invalid signal name '{bad}' ('.' not "
                             "allowed)")
        setattr(sys, f"n{kind}s", len(labels))
        setattr(sys, f"{kind}_index", dict(zip(labels, range(len(labels)))))


def _is_discrete(dt) -> bool:
    return dt is not None and dt is not False and dt is not True and dt > 0 \
        or dt is True


def check_delays(delays, *, dt=0, what="delays", allow_zero=False
                 ) -> np.ndarray:
    """Validate delays and return them as a 1-D float array.

    Continuous time: finite and > 0 (>= 0 with `allow_zero`).  Discrete
    time (``dt`` > 0 or True): whole numbers of samples (rounded, within
    1e-9), >= 1 (>= 0 with `allow_zero`).  Errors name the offending entry.
    """
    arr = real_array(delays, what)
    if arr.ndim > 1:
        raise ValueError(f"{what} must be a scalar or a 1-D sequence (one "
                         f"delay per channel); got an array of shape "
                         f"{arr.shape}")
    arr = arr.reshape(-1)
    bad = ~np.isfinite(arr)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{what}[{k}] = {arr[k]} is not finite: give each "
                         "delay as a finite number of seconds (samples in "
                         "discrete time)")
    neg = arr < 0 if allow_zero else arr <= 0
    if neg.any():
        k = int(np.flatnonzero(neg)[0])
        if allow_zero:
            raise ValueError(f"{what}[{k}] = {arr[k]} is not non-negative: "
                             "delays must be >= 0")
        raise ValueError(f"{what}[{k}] = {arr[k]} is not positive: delays "
                         "must be > 0 (a zero delay is a direct connection: "
                         "use delay(0), which returns a pass-through)")
    if _is_discrete(dt):
        frac = np.abs(arr - np.round(arr))
        if (frac > 1e-9 * np.maximum(1, np.abs(arr))).any():
            k = int(np.argmax(frac))
            raise ValueError(
                f"{what}[{k}] = {arr[k]} is not an integer number of "
                "samples: in discrete time delays count samples and must be "
                "a whole number; round it, or approximate a fractional delay "
                "with wavecontrol.thiran")
        arr = np.round(arr)
    return arr


def _signal_count(arg, prefix, what):
    """Normalise an inputs/outputs argument to a list of labels."""
    if isinstance(arg, (int, np.integer)) and not isinstance(arg, bool):
        if arg < 1:
            raise ValueError(f"{what} must be >= 1; got {arg}")
        return [f"{prefix}[{i}]" for i in range(int(arg))]
    if isinstance(arg, str):
        return [arg]
    if isinstance(arg, Sequence) and arg and all(
            isinstance(s, str) for s in arg):
        if len(set(arg)) != len(arg):
            raise ValueError(f"{what} names must be unique; got {list(arg)}")
        return list(arg)
    raise TypeError(f"{what} must be a positive count or a list of signal "
                    f"names; got {arg!r}")
