"""The core: `DelaySystem` (a delay-free python-control core plus pure
delays closing scalar channels around it), `delay` and `interconnect`."""

from .delaysys import DelaySystem, delay, interconnect

__all__ = ["DelaySystem", "delay", "interconnect"]
