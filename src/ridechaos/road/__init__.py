"""The road: the paper's field of trapezoidal humps, and any road as data.

``HumpField`` is the paper's periodic road (the constant-speed kernels and the orbit tools use
its period). ``RoadProfile`` is any road ``z(s)``: hump shapes and named humps, sequences at any
spacing, ISO 8608 random roads, measured CSV profiles, each optionally seen through a tyre's
enveloping filter. The Numba functions ``road_piece`` and ``next_corner`` load on first use.
"""

from ridechaos._lazy import lazy

# every name loads its module on first use: the command line's --help (which reads only the
# numpy-free defaults in ``_defaults``) then imports no numpy
_WHERE = {
    "ridechaos.road._envelope": ("ENVELOPES", "Tyre", "envelope", "moving_average", "rigid_disc",
                                 "tandem_cam"),
    "ridechaos.road._humps": ("HumpField",),
    "ridechaos.road._periodic": ("PeriodicRoad", "periodic_humps", "periodic_preset"),
    "ridechaos.road._profile": ("RoadProfile",),
    "ridechaos.road._shapes": ("ISO_CLASSES", "PRESET_HELP", "PRESETS", "SHAPES", "from_crg",
                               "from_csv", "hump_shape", "humps", "iso8608", "iso8608_gd", "join",
                               "make_road", "parse_road", "preset"),
    "ridechaos.road._pieces": ("road_piece", "next_corner"),
}  # fmt: skip
__getattr__, __dir__, __all__ = lazy(__name__, {
    name: module for module, names in _WHERE.items() for name in names})  # fmt: skip
