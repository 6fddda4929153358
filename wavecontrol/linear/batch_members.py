"""The members of a batch: their LFTs, grouped by structure, and the time
budget of a batch analysis (used by `batch` and `batch_margins`)."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
import control as ct

from ..core.arrays import positive_float
from .lft import _lft_data

__all__: list[str] = []


class BatchList(list):
    """A list of per-member results with what the budget left out.

    Entry ``i`` is member ``i``'s result, or None when the budget ran out
    before it was computed (never a number that was not computed).

    Attributes
    ----------
    complete : bool
        True when every member was computed.
    not_done : list of int
        The members left out by the budget (their entries are None).
    fallback : list of int
        The members computed by the single-system function (outside what
        the vectorised path decides; see the function's Notes).
    """
    complete: bool = True
    not_done: list = []
    fallback: list = []


def _mark(result, not_done, fallback, func, timeout):
    """Set the budget attributes of a result list; warn when incomplete."""
    result.not_done = sorted(not_done)
    result.fallback = sorted(fallback)
    result.complete = not not_done
    if not_done:
        shown = ", ".join(str(i) for i in result.not_done[:20])
        more = "" if len(not_done) <= 20 else f", ... ({len(not_done)} in all)"
        warnings.warn(f"{func}: the timeout ({timeout:g} s) was reached "
                      f"before members {shown}{more} were computed; their "
                      "entries are None: pass a larger timeout= (or None)",
                      RuntimeWarning, stacklevel=3)
    return result


class _Budget:
    """Deadline of a batch call (timeout None: no limit)."""

    def __init__(self, timeout, func):
        self.timeout = None if timeout is None else positive_float(
            timeout, f"{func}: timeout (seconds, or None for no limit)",
            allow_inf=True)
        self.t0 = time.monotonic()

    def left(self) -> Optional[float]:
        if self.timeout is None:
            return None
        return self.timeout - (time.monotonic() - self.t0)

    def rest(self) -> Optional[float]:
        """What is left, as the budget of one more member's analysis (at
        least 10 ms, so that a member begun is finished)."""
        left = self.left()
        return None if left is None else max(left, 0.01)

    def out(self) -> bool:
        left = self.left()
        return left is not None and left <= 0


@dataclass
class _Group:
    """Members of one structure (same state, channel, input and output
    counts and timebase), their LFTs stacked."""
    index: list
    lfts: list

    def stack(self, idx=None):
        """The stacked matrices and delays of the members at positions
        `idx` of the group (all by default)."""
        lfts = self.lfts if idx is None else [self.lfts[k] for k in idx]
        mats = tuple(np.stack([getattr(l, f) for l in lfts]) for f in (
            "A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22"))
        tau = np.stack([l.tau for l in lfts])
        return mats, tau


def _members(systems: Any, func: str, siso: bool = False):
    """The LFTs of `systems`, checked: a non-empty sequence of linear
    (or linearisable-without-operating-point) systems on one timebase,
    or an `Ensemble` (its members)."""
    members = getattr(systems, "__batch_members__", None)
    if callable(members):            # an Ensemble (a layer above this one)
        systems = members()
    if isinstance(systems, (str, bytes, ct.InputOutputSystem)) or \
            hasattr(systems, "__delay_system__") or \
            not hasattr(systems, "__iter__"):
        raise TypeError(f"{func}: systems must be a list or tuple of "
                        f"systems, got {type(systems).__name__}; for one "
                        f"system use wavecontrol.{func.replace('batch_', '')}")
    systems = list(systems)
    if not systems:
        raise ValueError(f"{func}: systems is empty; give at least one "
                         "system")
    lfts: list = []
    for i, sys in enumerate(systems):
        who = f"systems[{i}]"
        try:
            lft = _lft_data(sys, who=who)
        except (TypeError, ValueError) as err:
            msg = _batch_hint(str(err))
            if who not in msg:
                msg = f"{who}: {msg}"
            raise type(err)(f"{func}: {msg}") from None
        if siso and (lft.nu != 1 or lft.ny != 1):
            raise ValueError(f"{func}: {who} must be SISO (a loop transfer "
                             f"function), got {lft.ny} outputs x {lft.nu} "
                             "inputs; close the other loops first")
        if lfts and lft.dt != lfts[0].dt:
            raise ValueError(
                f"{func}: {who} has timebase dt={lft.dt or 0} but "
                f"systems[0] has dt={lfts[0].dt or 0}: the members of a "
                "batch share one timebase (one frequency grid); analyse "
                "the continuous and the discrete members in separate calls")
        lfts.append(lft)
    return systems, lfts


def _batch_hint(msg: str) -> str:
    """The refusal of a non-linear member, told as a batch takes it: the
    batch functions have no ``xeq=``, the member is linearised first."""
    cut = msg.find("; pass an operating point xeq=")
    if cut < 0:
        return msg
    return (msg[:cut] + "; the members of a batch must be linear: "
            "linearise it first, wavecontrol.linearize(member, xeq, ueq) "
            "(xeq, e.g., from wavecontrol.find_operating_point)")


def _groups(lfts) -> list:
    """The members grouped by structure, in order of first appearance."""
    groups: dict = {}
    for i, l in enumerate(lfts):
        key = (l.n, l.m, l.nu, l.ny)
        groups.setdefault(key, _Group([], []))
        groups[key].index.append(i)
        groups[key].lfts.append(l)
    return list(groups.values())
