"""The road: the paper's field of trapezoidal humps, and any road as data.

``HumpField`` is the paper's periodic road (the constant-speed kernels and the orbit tools use
its period). ``RoadProfile`` is any road ``z(s)``: hump shapes and named humps, sequences at any
spacing, ISO 8608 random roads, measured CSV profiles, each optionally seen through a tyre's
enveloping filter. The Numba functions ``road_piece`` and ``next_corner`` load on first use.
"""

from ridechaos._lazy import lazy
from ridechaos.road._envelope import ENVELOPES, Tyre, envelope, moving_average, rigid_disc, tandem_cam
from ridechaos.road._humps import HumpField
from ridechaos.road._periodic import PeriodicRoad, periodic_humps, periodic_preset
from ridechaos.road._profile import RoadProfile
from ridechaos.road._shapes import (
                                    ISO_CLASSES,
                                    PRESET_HELP,
                                    PRESETS,
                                    SHAPES,
                                    from_crg,
                                    from_csv,
                                    hump_shape,
                                    humps,
                                    iso8608,
                                    iso8608_gd,
                                    join,
                                    make_road,
                                    parse_road,
                                    preset,
)

__getattr__, __dir__, _names = lazy(__name__, {
    "road_piece": "ridechaos.road._pieces",
    "next_corner": "ridechaos.road._pieces",
})  # fmt: skip

__all__ = ["HumpField", "RoadProfile", "PeriodicRoad", "periodic_humps", "periodic_preset",
           "Tyre", "ENVELOPES", "ISO_CLASSES", "PRESETS",
           "PRESET_HELP", "SHAPES", "envelope", "from_crg", "from_csv", "hump_shape", "humps", "iso8608",
           "iso8608_gd", "join", "make_road", "moving_average", "parse_road", "preset", "rigid_disc",
           "tandem_cam", *_names]
