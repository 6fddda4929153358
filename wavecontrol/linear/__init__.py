"""Linear analysis of delayed systems.

Modules, bottom up (each imports only modules above it in this list):

- ``lft``: the private LFT form shared by every analysis, the way into it
  from any system (`_lft_data`) and the linearisation kernel;
- ``discretization``: bounds on the characteristic roots and the Chebyshev
  discretisation of the generator (internals of ``spectrum``);
- ``spectrum``: characteristic roots and stability (`characteristic_roots`,
  `spectral_abscissa`, `is_stable`);
- ``margin``: the delay margin (`delay_margin`);
- ``chart``: stability charts over two delays (`stability_chart`);
- ``frequency``: exact frequency response and loop margins;
- ``system``: `LinearDelaySystem` and `delayss`;
- ``linearize``: `linearize` and `find_operating_point`;
- ``pade``: Pade and Thiran approximations.
"""

from .system import LinearDelaySystem, delayss
from .linearize import find_operating_point, linearize
from .frequency import (AllMargins, allmargin, frequency_response,
                        stability_margins)
from .spectrum import (CharacteristicRoots, characteristic_roots, is_stable,
                       spectral_abscissa)
from .margin import DelayMargin, delay_margin
from .chart import StabilityChart, stability_chart
from .pade import pade, thiran

__all__ = [
    "LinearDelaySystem", "delayss", "linearize", "find_operating_point",
    "frequency_response", "allmargin", "stability_margins", "AllMargins",
    "characteristic_roots", "spectral_abscissa", "is_stable", "delay_margin",
    "stability_chart", "CharacteristicRoots", "DelayMargin", "StabilityChart",
    "pade", "thiran",
]
