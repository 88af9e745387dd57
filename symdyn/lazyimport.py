"""Modules imported on first use, so that ``import symdyn`` stays quick."""

from __future__ import annotations

import importlib

__all__ = ["lazy"]


class _LazyModule:
    def __init__(self, name):
        self._name = name
        self._module = None

    def __getattr__(self, attr):
        if self._module is None:
            self._module = importlib.import_module(self._name)
        return getattr(self._module, attr)


def lazy(name):
    """A stand-in for module ``name`` that imports it on first attribute use."""
    return _LazyModule(name)
