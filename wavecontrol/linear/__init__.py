"""Linear analysis of delayed systems: the LFT form and
`LinearDelaySystem`, linearisation, exact frequency response and margins,
characteristic roots, delay margins, stability charts, Pade and Thiran
approximations."""

from .lft import LinearDelaySystem, delayss, find_operating_point, linearize
from .frequency import (AllMargins, allmargin, frequency_response,
                        stability_margins)
from .roots import (CharacteristicRoots, DelayMargin, StabilityChart,
                    characteristic_roots, delay_margin, is_stable,
                    spectral_abscissa, stability_chart)
from .pade import pade, thiran

__all__ = [
    "LinearDelaySystem", "delayss", "linearize", "find_operating_point",
    "frequency_response", "allmargin", "stability_margins", "AllMargins",
    "characteristic_roots", "spectral_abscissa", "is_stable", "delay_margin",
    "stability_chart", "CharacteristicRoots", "DelayMargin", "StabilityChart",
    "pade", "thiran",
]
