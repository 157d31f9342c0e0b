"""The road: consecutive trapezoidal speed-control humps.

``HumpField`` is a plain dataclass; the Numba functions ``road_piece`` and ``next_corner`` load
on first use.
"""

from ridechaos._lazy import lazy
from ridechaos.road._humps import HumpField

__getattr__, __dir__, _names = lazy(__name__, {
    "road_piece": "ridechaos.road._pieces",
    "next_corner": "ridechaos.road._pieces",
})  # fmt: skip

__all__ = ["HumpField", *_names]
