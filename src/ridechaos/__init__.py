"""ridechaos: nonlinear dynamics of a 4-DOF half car crossing consecutive speed-control humps.

The public API is re-exported here; the implementation lives in the layer packages
(:mod:`ridechaos.model`, :mod:`ridechaos.road`, :mod:`ridechaos.speed`,
:mod:`ridechaos.integrate`, :mod:`ridechaos.io`, :mod:`ridechaos.plot`).

Names are imported on first use (PEP 562), so ``import ridechaos`` and the command line's
``--help`` do not load Numba, SciPy or xarray; ``ridechaos.strobe_sweep`` loads them.
"""

from __future__ import annotations

import importlib

from ridechaos._version import __version__

_WHERE = {
    "Numerics": "ridechaos.integrate._numerics",
    "Status": "ridechaos.integrate._numerics",
    "reference_section": "ridechaos.integrate._reference",
    "reference_solve": "ridechaos.integrate._reference",
    "simulate_history": "ridechaos.integrate._api",
    "simulate_pass": "ridechaos.integrate._api",
    "strobe_sweep": "ridechaos.integrate._api",
    "FORCE_LAWS": "ridechaos.model._params",
    "ActiveForces": "ridechaos.model._params",
    "Vehicle": "ridechaos.model._params",
    "STATE_NAMES": "ridechaos.model._layout",
    "HumpField": "ridechaos.road._humps",
    "RoadProfile": "ridechaos.road._profile",
    "PeriodicRoad": "ridechaos.road._periodic",
    "vehicle_preset": "ridechaos.model._presets",
    "ConstantSpeed": "ridechaos.speed._profiles",
    "LinearRamp": "ridechaos.speed._profiles",
    "PaperPass": "ridechaos.speed._profiles",
    "SpeedTable": "ridechaos.speed._profiles",
    "paper_polynomial": "ridechaos.speed._profiles",
    "kmh_to_ms": "ridechaos.units",
    "ms_to_kmh": "ridechaos.units",
}
_SUBPACKAGES = ("analysis", "cli", "comfort", "distributed", "integrate", "io", "model", "plot",
                "reproduce", "road", "speed", "units")  # fmt: skip

__all__ = ["__version__", *_WHERE]


def __getattr__(name: str):
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), name)
        globals()[name] = value
        return value
    if name in _SUBPACKAGES:
        return importlib.import_module(f"ridechaos.{name}")
    raise AttributeError(f"module 'ridechaos' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_WHERE, *_SUBPACKAGES])
