"""The public API: every module's names re-exported, every one documented,
every keyword of every public function named in its docstring."""

import importlib
import inspect
import pkgutil

import pytest

import wavecontrol as wc

MODULES = [m.name for m in pkgutil.iter_modules(wc.__path__)
           if not m.name.startswith("_") and m.name not in
           ("cli", "paper", "testing", "history", "integrator",
            "kernels", "kinks")]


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
