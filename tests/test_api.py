"""The public API: every module's names re-exported, every one documented,
every keyword of every public function named in its docstring."""

import importlib
import inspect
import pkgutil

import pytest

import wavecontrol as wc

#: the subpackages and the modules that define public names; the others
#: (the paper, the CLI, the test helpers, the integrator's internals) have
#: none to re-export
INTERNAL = {"cli", "paper", "testing", "sim.history", "sim.integrator",
            "sim.kernels", "sim.stage_kernels", "sim.kinks", "sim.evaluator",
            "sim.problem", "sim.delayed", "sim.dopri", "sim.radau",
            "sim.method", "sim.jacobian", "sim.discrete", "sim.timed",
            "core.progress", "contraction.switched",
            "sim.breakpoints", "sim.control", "sim.sampler", "sim.stepper",
            "sim.jumps"}
MODULES = [m.name[len("wavecontrol."):] for m in
           pkgutil.walk_packages(wc.__path__, "wavecontrol.")
           if not m.name.rsplit(".", 1)[-1].startswith("_")
           and not m.name.startswith("wavecontrol.paper")
           and m.name[len("wavecontrol."):] not in INTERNAL]


def test_subpackages_are_listed():
    # the walk sees the subpackages and their modules
    assert {"core", "sim", "linear", "waves", "networks",
            "contraction"} <= set(MODULES)
    assert "linear.frequency" in MODULES


@pytest.mark.parametrize("modname", MODULES)
def test_module_names_are_reexported_and_documented(modname):
    mod = importlib.import_module(f"wavecontrol.{modname}")
    assert hasattr(mod, "__all__"), f"{modname} has no __all__"
    for name in mod.__all__:
        assert name in wc.__all__, f"{modname}.{name} is not re-exported"
        obj = getattr(mod, name)
        if callable(obj):
            assert inspect.getdoc(obj), f"{modname}.{name} has no docstring"


def _public_functions():
    for name in wc.__all__:
        obj = getattr(wc, name)
        if inspect.isfunction(obj):
            yield name, obj


@pytest.mark.parametrize("name,fn", list(_public_functions()))
def test_every_keyword_is_documented(name, fn):
    doc = inspect.getdoc(fn) or ""
    for p in inspect.signature(fn).parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        assert p.name in doc, f"{name}: parameter {p.name!r} undocumented"
