"""Lazy attributes for packages (PEP 562): a name is imported from its module on first use.

The command line's ``--help`` and the dataclasses of the model must not pay for Numba, SciPy
or xarray, so the packages that re-export kernels resolve those names only when asked.
"""

from __future__ import annotations

import importlib


def lazy(package: str, where: dict[str, str]):
    """``(__getattr__, __dir__, __all__)`` for a package whose names live in ``where``
    (name -> module)."""

    def __getattr__(name: str):
        if name in where:
            value = getattr(importlib.import_module(where[name]), name)
            importlib.import_module(package).__dict__[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(importlib.import_module(package).__dict__) | set(where))

    return __getattr__, __dir__, list(where)
