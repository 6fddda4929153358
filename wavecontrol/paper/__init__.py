"""Reproductions of the paper's examples and figures, with their claims,
and extensions beyond the paper.

Each entry is a module with ``NAME``, ``TITLE`` and ``run(out, quick=False,
fmt="png") -> Result``: it writes its figure file(s) to `out`, in the format
`fmt` (one of ``FORMATS``: png, pdf, svg), and returns the claims it
checks, each with what was measured and whether it holds.

The paper's entries (``_ENTRIES``, in the paper's order) reproduce its
examples.  The extensions (``_EXTENSIONS``) go beyond the paper, with the
library's timing laws and switching networks, which the paper's theorems do
not cover:

- ``passivity_varying_delay``: a scattering channel under a time-varying
  delay tau(t), passive with the sqrt(1 - tau') correction (its stored
  energy equals the energy in transit), not without;
- ``switching_consensus``: consensus under switching topologies with and
  without delays (what `wavecontrol.certify` covers, and what is only
  simulated);
- ``lossy_teleoperation``: the teleoperation example through sampled,
  lossy lines, zero wave or hold on a lost packet.

Every claim of an extension has its `example` prefixed ``"extension: "``,
so that the claims table shows it is beyond the paper.  `entries` lists
the paper's entries and, by default, the extensions after them;
`extensions` lists the extensions only.  ``wavecontrol paper`` runs them
all (the extensions after the paper's entries), ``wavecontrol run NAME``
one of them, ``wavecontrol list`` lists them (the extensions under their
own heading); :func:`run` and :func:`reproduce` are the same from Python.
"""

from __future__ import annotations

import importlib
import os
import sys
import time
from dataclasses import dataclass, field

from ._plot import FORMATS

__all__ = ["Claim", "Result", "FORMATS", "entries", "extensions", "run",
           "reproduce", "claims_table", "EXTENSION_PREFIX"]

#: entry name -> module (in the paper's order)
_ENTRIES = [
    "delayed_feedback",
    "two_mass_pd",
    "tau_form",
    "teleoperation",
    "leaderless_chain",
    "leader_follower",
    "discrete_consensus",
]

#: entries beyond the paper (run after the paper's entries)
_EXTENSIONS = [
    "passivity_varying_delay",
    "switching_consensus",
    "lossy_teleoperation",
]

#: what the `example` of every claim of an extension starts with
EXTENSION_PREFIX = "extension: "


@dataclass
class Claim:
    """One claim of the paper, checked by a measurement."""
    example: str
    claim: str
    measured: str
    holds: bool

    def __repr__(self) -> str:
        v = "holds" if self.holds else "FAILS"
        return f"<Claim {self.example}: {self.claim} -- {self.measured} " \
               f"[{v}]>"


@dataclass
class Result:
    """What one entry produced: figure files and checked claims."""
    name: str
    figures: list[str] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def holds(self) -> bool:
        return all(c.holds for c in self.claims)


def entries(extensions: bool = True) -> dict[str, str]:
    """Names and titles of the runnable entries: the paper's, in its order,
    then (if `extensions`) the extensions beyond the paper (see
    :func:`extensions`)."""
    names = _ENTRIES + (_EXTENSIONS if extensions else [])
    return {n: importlib.import_module(f"{__name__}.{n}").TITLE
            for n in names}


def extensions() -> dict[str, str]:
    """Names and titles of the extensions: entries beyond the paper (their
    claims are labelled ``"extension: ..."``)."""
    return {n: importlib.import_module(f"{__name__}.{n}").TITLE
            for n in _EXTENSIONS}


def run(name: str, out: str = "out", quick: bool = False,
        fmt: str = "png") -> Result:
    """Run one entry, writing its figures to `out` in the format `fmt`
    (one of FORMATS), in the shared plot style."""
    from ._plot import check_format, style
    if name not in _ENTRIES + _EXTENSIONS:
        raise ValueError(f"unknown entry {name!r}; the entries are "
                         f"{', '.join(_ENTRIES)}, the extensions "
                         f"{', '.join(_EXTENSIONS)} (wavecontrol list)")
    check_format(fmt)
    os.makedirs(out, exist_ok=True)
    mod = importlib.import_module(f"{__name__}.{name}")
    t0 = time.perf_counter()
    with style():
        res = mod.run(out, quick=quick, fmt=fmt)
    res.seconds = time.perf_counter() - t0
    if name in _EXTENSIONS:
        # beyond the paper: say so in every claim (and so in the table)
        for c in res.claims:
            if not c.example.startswith(EXTENSION_PREFIX):
                c.example = EXTENSION_PREFIX + c.example
    return res


def reproduce(out: str = "out", quick: bool = False, progress: bool = True,
              fmt: str = "png") -> list[Result]:
    """Run every entry, the paper's then the extensions, its figures in the
    format `fmt` (with a progress line per entry on stderr if
    `progress`)."""
    results = []
    names = _ENTRIES + _EXTENSIONS
    for i, n in enumerate(names):
        if progress:
            sys.stderr.write(f"[{i + 1}/{len(names)}] {n} ...\n")
            sys.stderr.flush()
        results.append(run(n, out, quick, fmt))
    return results


def claims_table(results: list[Result]) -> str:
    """Markdown table, one row per claim: example, claim, measured,
    verdict."""
    rows = ["| example | claim | measured | verdict |", "|---|---|---|---|"]
    for r in results:
        for c in r.claims:
            rows.append(f"| {c.example} | {c.claim} | {c.measured} | "
                        f"{'holds' if c.holds else 'FAILS'} |")
    return "\n".join(rows)

