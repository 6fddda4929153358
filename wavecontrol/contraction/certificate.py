"""The verdict of `certify`: a `Certificate` of `Condition` objects."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["Certificate", "Condition"]

_NO_THEOREM = "no theorem of the paper applies"


# --------------------------------------------------------------------------
# result types
# --------------------------------------------------------------------------
@dataclass(eq=False, repr=False)
class Condition:
    """One hypothesis of a theorem, checked.

    Attributes
    ----------
    name : str
        What was checked (e.g. ``"coupling-metric condition (gain into
        node 1)"``).
    holds : bool
        Whether it holds (on the evaluated states, if `sampled`).
    detail : str
        The numbers: rates, margins, matrices, offending links.
    sampled : bool
        True when checked at finitely many states rather than proven (a
        box explored by samples, given points, a trajectory).
    value : object
        The underlying result (`ContractionResult`, `TauConditionResult`,
        `CouplingMetricResult`, `StructureCheck`, ...) or None.
    """

    name: str
    holds: bool
    detail: str
    sampled: bool = False
    value: Any = None

    def __bool__(self) -> bool:
        return bool(self.holds)

    def __str__(self) -> str:
        mark = "holds" if self.holds else "FAILS"
        s = f"[{mark}] {self.name}"
        if self.sampled:
            s += " (checked on samples, not proven)"
        body = "\n".join("      " + ln for ln in self.detail.splitlines())
        return s + ("\n" + body if body else "")

    def __repr__(self) -> str:
        return (f"<Condition {self.name!r}: "
                f"{'holds' if self.holds else 'FAILS'}"
                f"{', sampled' if self.sampled else ''}>")


@dataclass(eq=False, repr=False)
class Certificate:
    """Verdict of `certify`.

    Attributes
    ----------
    subject : str
        What was certified.
    theorem : str or None
        The paper's result that matches the subject; None when no result
        of the paper applies.
    holds : bool
        Whether every hypothesis of `theorem` holds (False when none
        applies).  ``bool(cert)`` is `holds`.
    conditions : list of Condition
        The hypotheses, each checked.
    guarantee : str
        What the theorem then guarantees (when `holds`), or what it would
        guarantee and why it does not apply (otherwise).
    notes : list of str
        Caveats: sampled conditions, semi-contraction, what is not checked.
    """

    subject: str
    theorem: str | None
    holds: bool
    conditions: list = field(default_factory=list)
    guarantee: str = ""
    notes: list = field(default_factory=list)

    def __bool__(self) -> bool:
        return bool(self.holds)

    @property
    def applies(self) -> bool:
        """Whether some result of the paper matches the subject."""
        return self.theorem is not None

    @property
    def sampled(self) -> bool:
        """True when some condition was checked on samples only."""
        return any(c.sampled for c in self.conditions)

    @property
    def failed(self) -> list:
        """The conditions that fail."""
        return [c for c in self.conditions if not c.holds]

    def __getitem__(self, name: str) -> Condition:
        for c in self.conditions:
            if c.name == name:
                return c
        for c in self.conditions:
            if c.name.startswith(name):
                return c
        raise KeyError(f"no condition named {name!r}; have "
                       f"{[c.name for c in self.conditions]}")

    def __str__(self) -> str:
        if self.theorem is None:
            head = f"Certificate for {self.subject}: {_NO_THEOREM}"
        elif self.holds:
            head = (f"Certificate for {self.subject}: {self.theorem} "
                    "CERTIFIES it" + (" (on sampled states)" if self.sampled
                                      else ""))
        else:
            head = (f"Certificate for {self.subject}: NOT certified by "
                    f"{self.theorem}; failing: "
                    + "; ".join(c.name for c in self.failed))
        lines = [head]
        for c in self.conditions:
            lines.append("  " + str(c).replace("\n", "\n  "))
        if self.guarantee:
            lines.append(("  guarantee: " if self.holds else "  ")
                         + self.guarantee)
        if self.sampled:
            lines.append("  sampled: conditions marked so hold at the "
                         "evaluated states only; that is evidence, not a "
                         "proof on the region")
        for n in self.notes:
            lines.append("  note: " + n)
        return "\n".join(lines)

    def __repr__(self) -> str:
        return "<" + str(self) + ">"
