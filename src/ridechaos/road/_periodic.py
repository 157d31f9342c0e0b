"""A periodic road of any shape: one period of a profile, repeated.

This is what lets the constant-speed machinery (stroboscopic sections, Lyapunov exponents,
classes, sweeps, maps, periodic orbits) run on real hump shapes: a UK round-top hump every
50 m is periodic with ``L_p = 50 m``, as the paper's trapezoids are with ``L_p = 1 m``. The
period starts with a knot at ``s = 0`` and ends at ``s = L_p`` at the same height 0; the road is
flat (``z = 0``) before the first period and after the last.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ridechaos.road._profile import RoadProfile

PERIODIC_CODE = -2.0


@dataclass(frozen=True, eq=False)
class PeriodicRoad:
    """One period ``(s, z)`` of a road, ``s`` from 0 to the period, repeated ``n_humps`` times
    (``None``: endless); the front axle starts at ``start``."""

    s: np.ndarray
    z: np.ndarray
    n_humps: int | None = None
    start: float = 0.0
    name: str = "periodic road"
    recipe: dict = field(default_factory=dict)

    def __post_init__(self):
        s = np.array(self.s, dtype=float).ravel()
        z = np.array(self.z, dtype=float).ravel()
        base = RoadProfile(s, z)  # the same checks as any profile
        if s[0] != 0.0:
            raise ValueError(f"a period must start at s = 0, got {s[0]:g}")
        if z[0] != 0.0 or z[-1] != 0.0:
            raise ValueError("a period must start and end at height 0 (the road outside is flat)")
        if self.n_humps is not None and not (
            isinstance(self.n_humps, int | np.integer) and self.n_humps >= 0
        ):
            raise ValueError(f"n_humps must be a whole number >= 0 or None, got {self.n_humps!r}")
        if not (isinstance(self.start, int | float) and math.isfinite(self.start)):
            raise ValueError(f"start must be a finite road coordinate in m, got {self.start!r}")
        object.__setattr__(self, "s", base.s)
        object.__setattr__(self, "z", base.z)
        object.__setattr__(self, "start", float(self.start))

    @property
    def period(self) -> float:
        return float(self.s[-1])

    @property
    def h(self) -> float:
        """The highest point of a period (m): the scale of the motion, as a hump's height."""
        return float(np.max(self.z))

    def pack(self) -> np.ndarray:
        """``(-2, n_periods or -1, L_p, n, s_0..s_{n-1}, z_0..z_{n-1})`` for the kernels."""
        nh = -1.0 if self.n_humps is None else float(self.n_humps)
        return np.concatenate([[PERIODIC_CODE, nh, self.period, float(self.s.size)], self.s,
                               self.z])  # fmt: skip

    def _piece(self, x):
        """``(period index, z0, slope, s0)`` of the periodic profile's piece under ``x``."""
        lp = self.period
        k = math.floor(x / lp)
        r = x - k * lp
        i = int(np.clip(np.searchsorted(self.s, r, side="right") - 1, 0, self.s.size - 2))
        slope = (self.z[i + 1] - self.z[i]) / (self.s[i + 1] - self.s[i])
        return k, float(self.z[i]), float(slope), k * lp + float(self.s[i])

    def height(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        lp = self.period
        k = np.floor(s / lp)
        on = (k >= 0) & ((self.n_humps is None) | (k < (self.n_humps or 0)))
        return np.where(on, np.interp(s - k * lp, self.s, self.z), 0.0)

    def slope(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        lp = self.period
        k = np.floor(s / lp)
        on = (k >= 0) & ((self.n_humps is None) | (k < (self.n_humps or 0)))
        r = s - k * lp
        i = np.clip(np.searchsorted(self.s, r, side="right") - 1, 0, self.s.size - 2)
        ks = np.diff(self.z) / np.diff(self.s)
        return np.where(on, ks[i], 0.0)

    def strobe_table(self, steps_per_period: int, wheelbase: float) -> dict:
        """The constant-speed kernel's road table (see ``HumpField.strobe_table``), with every
        knot of the period a corner."""
        from ridechaos.road._humps import periodic_table

        return periodic_table(self._piece, self.s[:-1], self.period, self.start,
                              steps_per_period, wheelbase)  # fmt: skip

    def replace(self, **changes) -> PeriodicRoad:
        """A copy with ``n_humps``, ``start`` or ``h`` changed (``h`` scales the heights)."""
        kw = {"s": self.s, "z": self.z, "n_humps": self.n_humps, "start": self.start,
              "name": self.name, "recipe": self.recipe}  # fmt: skip
        if "h" in changes:
            h = float(changes.pop("h"))
            if not (math.isfinite(h) and h >= 0):
                raise ValueError(f"hump height must be a finite number >= 0 m, got {h!r}")
            if self.h == 0:
                raise ValueError("a flat periodic road has no height to scale")
            kw["z"] = self.z * (h / self.h)
            kw["recipe"] = {**self.recipe, "height": h}
        unknown = set(changes) - {"n_humps", "start"}
        if unknown:
            raise ValueError(f"a periodic road of any shape cannot change {', '.join(unknown)}; "
                             "only its height (h), n_humps and start")  # fmt: skip
        kw.update(changes)
        return PeriodicRoad(**kw)

    def to_dict(self) -> dict:
        digest = RoadProfile(self.s, self.z).digest()
        return {"kind": "periodic", "name": self.name, "period": self.period, "h": self.h,
                "n_humps": self.n_humps, "start": self.start, "knots": int(self.s.size),
                "sha256_16": digest, "recipe": self.recipe}  # fmt: skip

    def __repr__(self):
        return (f"PeriodicRoad({self.name!r}, period {self.period:g} m, h = {self.h:g} m, "
                f"{'endless' if self.n_humps is None else self.n_humps})")  # fmt: skip


def periodic_humps(shape: str = "circular", height: float = 0.075, length: float = 3.7,
                   ramp: float | None = None, spacing: float = 50.0, dx: float | None = None,
                   n_humps: int | None = None, start: float = 0.0,
                   name: str | None = None) -> PeriodicRoad:  # fmt: skip
    """An endless (or ``n_humps``) train of equal humps ``spacing`` m apart, start to start."""
    from ridechaos.road._shapes import hump_shape

    s, z = hump_shape(shape, height, length, ramp, dx)
    spacing = float(spacing)
    if not (math.isfinite(spacing) and spacing >= s[-1]):
        raise ValueError(f"spacing must be at least the hump length {s[-1]:g} m, got {spacing!r}")
    if spacing > s[-1]:
        s, z = np.append(s, spacing), np.append(z, 0.0)
    recipe = dict(kind="periodic", shape=shape, height=float(height), length=float(length),
                  ramp=ramp, spacing=spacing, dx=dx)  # fmt: skip
    label = name or f"{shape} humps {1e3 * float(height):g} mm x {float(length):g} m every {spacing:g} m"
    return PeriodicRoad(s, z, n_humps, start, label, recipe)


def periodic_preset(name: str, **changes) -> PeriodicRoad:
    """A named hump (``ridechaos.road.PRESETS``) repeated every ``spacing`` m (default: the
    preset's own spacing, or 50 m)."""
    from ridechaos.road._shapes import PRESETS

    if name not in PRESETS:
        raise ValueError(f"unknown road preset {name!r}; allowed: {', '.join(PRESETS)}")
    kw = {k: v for k, v in PRESETS[name].items() if k != "count"}
    kw.setdefault("spacing", 50.0)
    for k in ("count", "run_in", "run_out"):
        if k in changes:
            raise ValueError(f"a periodic road has no {k}; use n_humps and start")
    kw.update(changes)
    road = periodic_humps(**kw)
    return PeriodicRoad(road.s, road.z, road.n_humps, road.start,
                        f"{name} every {road.period:g} m", {**road.recipe, "preset": name})


def parse_periodic(text: str, n_humps: int | None = None, start: float = 0.0) -> PeriodicRoad:
    """A periodic road from the command line's ``--road`` text: a preset repeated every
    ``spacing`` m (``uk-round-top:spacing=40``) or ``humps:shape=cosine,height=0.05,length=3,
    spacing=30``. Aperiodic roads (ISO 8608, CSV, OpenCRG) are refused: they have no period."""
    from ridechaos.road._shapes import PRESETS, _value

    head, _, tail = text.strip().partition(":")
    if head == "iso8608" or head.lower().endswith((".csv", ".crg")) or "/" in head:
        raise ValueError(f"--road {text!r} has no period: the constant-speed commands need a "
                         "periodic road (a preset or humps:... with a spacing); drive an "
                         "aperiodic road with 'ridechaos ride'")  # fmt: skip
    settings = {}
    for item in filter(None, tail.split(",")):
        key, eq, value = item.partition("=")
        if not eq:
            raise ValueError(f"--road {text!r}: expected key=value, got {item!r}")
        settings[key.strip().replace("-", "_")] = _value(value.strip())
    try:
        if head == "humps":
            return periodic_humps(n_humps=n_humps, start=start, **settings)
        if head in PRESETS:
            return periodic_preset(head, n_humps=n_humps, start=start, **settings)
    except TypeError as exc:
        raise ValueError(f"--road {text!r}: {exc}") from None
    raise ValueError(f"unknown road {head!r}; allowed: a preset ({', '.join(PRESETS)}) or "
                     "humps:shape=...,height=...,length=...,spacing=...")  # fmt: skip
