"""A road as data: a profile ``z(s)`` that the front wheel follows and the rear wheel follows one
wheelbase later.

The profile is piecewise linear between its knots. The kernels treat every knot as a corner:
a step that would cross one is split there, so the road input is linear over every sub-step
and RK4 keeps its order. Smooth shapes (a circular hump, a cosine ramp) are sampled finely
enough that the interpolation error is far below the tyre's deflection (see ``docs/roads.md``).
Before the first knot and after the last the road is flat at the end heights.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field

import numpy as np

# pack()[0] for a profile; a hump field packs its height there, which is >= 0
PROFILE_CODE = -1.0


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """A measured or generated road profile.

    Parameters
    ----------
    s, z : array_like
        Knots: road coordinate (m, strictly increasing) and height (m), at least two.
    start : float, optional
        Road coordinate of the front axle at ``t = 0``; default the first knot.
    name : str
        What the road is, for titles and files.
    recipe : dict
        How to make the road again (``ridechaos.road.make_road(**recipe)``), written into
        every result's configuration. Empty for a profile built by hand.
    """

    s: np.ndarray
    z: np.ndarray
    start: float | None = None
    name: str = "profile"
    recipe: dict = field(default_factory=dict)

    def __post_init__(self):
        s = np.array(self.s, dtype=float).ravel()
        z = np.array(self.z, dtype=float).ravel()
        if s.size < 2 or s.size != z.size:
            raise ValueError(f"a road profile needs at least two (s, z) knots of equal count, "
                             f"got {s.size} s and {z.size} z values")  # fmt: skip
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(z))):
            raise ValueError("a road profile's s and z must be finite")
        if not np.all(np.diff(s) > 0):
            i = int(np.argmin(np.diff(s)))
            raise ValueError(f"a road profile's s must increase strictly; knot {i + 1} at "
                             f"{s[i + 1]:g} m follows {s[i]:g} m")  # fmt: skip
        if np.max(np.abs(z)) > 1.0:
            raise ValueError(f"road heights must stay within 1 m, got {np.max(np.abs(z)):g} m")
        s.flags.writeable = False
        z.flags.writeable = False
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "z", z)
        start = float(s[0]) if self.start is None else self.start
        if not (isinstance(start, int | float) and math.isfinite(start)):
            raise ValueError(f"start must be a finite road coordinate in m, got {start!r}")
        object.__setattr__(self, "start", float(start))

    # the hump field's interface, where it has a meaning for any road
    period = None
    n_humps = None

    @property
    def end(self) -> float:
        return float(self.s[-1])

    @property
    def length(self) -> float:
        return float(self.s[-1] - self.s[0])

    @property
    def spacing(self) -> float:
        """Median knot spacing (m): the road advance of one RK4 step by default."""
        return float(np.median(np.diff(self.s)))

    def pack(self) -> np.ndarray:
        """``(-1, n, s_0..s_{n-1}, z_0..z_{n-1})`` as the kernels read it."""
        n = self.s.size
        return np.concatenate([[PROFILE_CODE, float(n)], self.s, self.z])

    def height(self, s) -> np.ndarray:
        """Road height (m) at road coordinates ``s`` (flat beyond the ends)."""
        return np.interp(np.asarray(s, dtype=float), self.s, self.z)

    def slope(self, s) -> np.ndarray:
        """Slope ``dz/ds`` of the piece that starts at or before ``s`` (0 beyond the ends)."""
        s = np.asarray(s, dtype=float)
        i = np.searchsorted(self.s, s, side="right") - 1
        inside = (i >= 0) & (i < self.s.size - 1)
        ic = np.clip(i, 0, self.s.size - 2)
        k = np.diff(self.z) / np.diff(self.s)
        return np.where(inside, k[ic], 0.0)

    def curvature(self) -> tuple[np.ndarray, np.ndarray]:
        """Discrete curvature ``z''`` at the inner knots: ``(s, z'')``."""
        k = np.diff(self.z) / np.diff(self.s)
        mid = 0.5 * (self.s[2:] - self.s[:-2])
        return self.s[1:-1], np.diff(k) / mid

    def digest(self) -> str:
        h = hashlib.sha256()
        h.update(self.s.tobytes())
        h.update(self.z.tobytes())
        return h.hexdigest()[:16]

    def to_dict(self) -> dict:
        return {"kind": "profile", "name": self.name, "start": self.start,
                "s_first": float(self.s[0]), "s_last": self.end, "knots": int(self.s.size),
                "sha256_16": self.digest(), "recipe": self.recipe}  # fmt: skip

    def replace(self, **changes) -> RoadProfile:
        kw = {"s": self.s, "z": self.z, "start": self.start, "name": self.name,
              "recipe": self.recipe}  # fmt: skip
        kw.update(changes)
        return RoadProfile(**kw)

    def __repr__(self):
        return (f"RoadProfile({self.name!r}, {self.s.size} knots, s = {self.s[0]:g}..{self.end:g}"
                f" m, start = {self.start:g} m)")  # fmt: skip
