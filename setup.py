"""The compiled history reads (`wavecontrol.sim._reads`, see
`wavecontrol.sim.kernels`); everything else is in pyproject.toml.

The extension is optional: where it cannot be compiled the package installs
without it and the reads run in numpy.  Floating-point contraction is off so
that the compiled reads stay bit-identical to the numpy ones (the tests
hold them so)."""

import sys

from setuptools import Extension, setup

flags = [] if sys.platform == "win32" else ["-ffp-contract=off"]

setup(ext_modules=[Extension("wavecontrol.sim._reads",
                             ["wavecontrol/sim/_reads.c"],
                             extra_compile_args=flags, optional=True)])
