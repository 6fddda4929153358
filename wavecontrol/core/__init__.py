"""The core: `DelaySystem` (a delay-free python-control core plus pure
delays closing scalar channels around it), `delay`, `interconnect` and the
exact block-diagram algebra (`feedback`, `series`, `parallel`, and the
operators ``*``, ``+``, ``-`` of `DelaySystem`)."""

from .delaysys import (DelaySystem, delay, feedback, interconnect, parallel,
                       series)
from .timing import (ChannelTiming, GilbertElliott, PiecewiseDelay,
                     SampledChannel, TimedChannel, VaryingDelay,
                     piecewise_delay, sampled, varying_delay)

__all__ = ["DelaySystem", "delay", "interconnect", "feedback", "series",
           "parallel", "ChannelTiming", "GilbertElliott", "PiecewiseDelay",
           "SampledChannel", "TimedChannel", "VaryingDelay",
           "piecewise_delay", "sampled", "varying_delay"]
