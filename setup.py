"""The compiled history reads (`wavecontrol.sim._reads`, see
`wavecontrol.sim.kernels`) and the compiled Dormand-Prince stage arithmetic
(`wavecontrol.sim._stages`, see `wavecontrol.sim.stage_kernels`);
everything else is in pyproject.toml.

The extensions are optional: where they cannot be compiled the package
installs without them and the same arithmetic runs in numpy.
Floating-point contraction is off so that the compiled reads stay
bit-identical to the numpy ones (the tests hold them so), and so that no
fused multiply-add changes the stage sums' roundings."""

import sys

from setuptools import Extension, setup

flags = [] if sys.platform == "win32" else ["-ffp-contract=off"]

setup(ext_modules=[
    Extension("wavecontrol.sim._reads", ["wavecontrol/sim/_reads.c"],
              depends=["wavecontrol/sim/_buffers.h"],
              extra_compile_args=flags, optional=True),
    Extension("wavecontrol.sim._stages", ["wavecontrol/sim/_stages.c"],
              depends=["wavecontrol/sim/_buffers.h"],
              extra_compile_args=flags, optional=True)])
