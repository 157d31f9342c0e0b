"""Tyre enveloping: the effective road a real tyre feels over short obstacles.

A point-contact tyre follows every corner of the road; a real tyre of radius ~0.3 m and a
contact patch ~0.1-0.2 m long bridges short obstacles and meets a step before its centre
reaches it. Three filters, each computed once per road, before the kernel runs:

* :func:`moving_average` over the contact length (a sinusoid of wavelength ``lambda`` keeps
  the gain ``sinc(L / lambda)``);
* :func:`rigid_disc`, the lowest point of a rigid wheel of radius ``R`` rolled over the road
  (the disc meets a step of height ``h`` a distance ``sqrt(2 R h - h^2)`` ahead of it);
* :func:`tandem_cam`, the two-point follower of Schmeitz and Zegelaar: two elliptical cams
  ``l_s`` apart roll over the road, the effective height is their mean. Defaults: the
  205/60R15 passenger-car tyre (unloaded radius 0.3135 m, vertical stiffness 210 kN/m) with the
  cam values of the public MF-Swift example parameter file (cam semi-axes equal to the radius,
  cam order 1.8, cam spacing 0.8 of the contact length, contact half-length
  ``a = r0 (q_ra2 rho / r0 + q_ra1 sqrt(rho / r0))`` with ``q_ra1 = 0.5``, ``q_ra2 = 1`` at the
  static deflection ``rho``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridechaos.road._profile import RoadProfile

ENVELOPES = ("point", "average", "disc", "tandem")


@dataclass(frozen=True)
class Tyre:
    """A passenger-car tyre for enveloping. Defaults: 205/60R15 at 4 kN."""

    radius: float = 0.3135
    stiffness: float = 210e3
    load: float = 4000.0
    q_ra1: float = 0.5
    q_ra2: float = 1.0
    cam_length: float = 1.0  # cam semi-axis along the road / radius
    cam_height: float = 1.0  # cam semi-axis upward / radius
    cam_order: float = 1.8
    cam_shift: float = 0.8  # cam spacing / contact length

    def __post_init__(self):
        for name in ("radius", "stiffness", "load", "cam_length", "cam_height", "cam_order",
                     "cam_shift"):  # fmt: skip
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"tyre {name} must be a finite number > 0, got {v!r}")

    @property
    def deflection(self) -> float:
        return self.load / self.stiffness

    @property
    def contact_length(self) -> float:
        """``2 a`` (m) at the static deflection."""
        r = self.radius
        rho = self.deflection
        return 2 * r * (self.q_ra2 * rho / r + self.q_ra1 * math.sqrt(rho / r))

    def to_dict(self) -> dict:
        import dataclasses

        return dataclasses.asdict(self)


def _uniform(road: RoadProfile, dx: float, margin: float):
    """The road on a uniform grid from ``s_0 - margin`` to ``s_end + margin``."""
    n = int(math.ceil((road.length + 2 * margin) / dx)) + 1
    s = road.s[0] - margin + dx * np.arange(n)
    return s, road.height(s)


def _upper_envelope(z, offsets, cam):
    """``max_k z[i + offsets[k]] + cam[k]`` with the road flat (edge values) past its ends."""
    n = z.size
    pad = int(np.max(np.abs(offsets)))
    zp = np.concatenate([np.full(pad, z[0]), z, np.full(pad, z[-1])])
    out = np.full(n, -np.inf)
    for k, c in zip(offsets, cam, strict=True):
        np.maximum(out, zp[pad + k:pad + k + n] + c, out=out)
    return out


def moving_average(road: RoadProfile, length: float, dx: float | None = None) -> RoadProfile:
    """The mean of the road over ``length`` m centred on each point (exact for the piecewise
    linear profile: the antiderivative is evaluated in closed form)."""
    if not (math.isfinite(length) and length > 0):
        raise ValueError(f"averaging length must be > 0 m, got {length!r}")
    dx = min(road.spacing, length / 20) if dx is None else dx
    s, _ = _uniform(road, dx, length)
    k = np.diff(road.z) / np.diff(road.s)
    seg = 0.5 * (road.z[1:] + road.z[:-1]) * np.diff(road.s)
    cum = np.concatenate([[0.0], np.cumsum(seg)])

    def antideriv(x):
        i = np.clip(np.searchsorted(road.s, x, side="right") - 1, 0, road.s.size - 2)
        inside = (x >= road.s[0]) & (x <= road.end)
        u = x - road.s[i]
        val = cum[i] + road.z[i] * u + 0.5 * k[i] * u * u
        before = (x - road.s[0]) * road.z[0]
        after = cum[-1] + (x - road.end) * road.z[-1]
        return np.where(inside, val, np.where(x < road.s[0], before, after))

    z = (antideriv(s + length / 2) - antideriv(s - length / 2)) / length
    return _wrap(road, s, z, {"envelope": "average", "length": float(length), "dx": dx})


def rigid_disc(road: RoadProfile, radius: float = 0.3135, dx: float | None = None) -> RoadProfile:
    """The height of the lowest point of a rigid disc of ``radius`` rolled over the road."""
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"disc radius must be > 0 m, got {radius!r}")
    dx = min(road.spacing, radius / 100) if dx is None else dx
    s, z = _uniform(road, dx, radius)
    m = int(math.floor(radius / dx))
    off = np.arange(-m, m + 1)
    xi = off * dx
    cam = np.sqrt(np.maximum(radius**2 - xi**2, 0.0)) - radius
    w = _upper_envelope(z, off, cam)
    return _wrap(road, s, w, {"envelope": "disc", "radius": float(radius), "dx": dx})


def cam_heights(road: RoadProfile, tyre: Tyre = Tyre(), dx: float | None = None):
    """``(s, w)``: the height of one elliptical cam's lowest point over the road."""
    a_e = tyre.cam_length * tyre.radius
    b_e = tyre.cam_height * tyre.radius
    dx = min(road.spacing, a_e / 100) if dx is None else dx
    s, z = _uniform(road, dx, a_e + tyre.contact_length)
    m = int(math.floor(a_e / dx))
    off = np.arange(-m, m + 1)
    u = np.abs(off * dx) / a_e
    cam = b_e * (np.maximum(1.0 - u**tyre.cam_order, 0.0) ** (1.0 / tyre.cam_order) - 1.0)
    return s, _upper_envelope(z, off, cam), dx


def tandem_cam(road: RoadProfile, tyre: Tyre = Tyre(), dx: float | None = None) -> RoadProfile:
    """The two-point follower: the mean height of two cams ``l_s`` apart (Schmeitz, 2004)."""
    s, w, dx = cam_heights(road, tyre, dx)
    ls = tyre.cam_shift * tyre.contact_length
    half = max(1, int(round(ls / (2 * dx))))
    wp = np.concatenate([np.full(half, w[0]), w, np.full(half, w[-1])])
    z = 0.5 * (wp[2 * half:] + wp[:-2 * half])
    return _wrap(road, s, z, {"envelope": "tandem", "tyre": tyre.to_dict(), "dx": dx,
                              "cam_spacing": 2 * half * dx})  # fmt: skip


def _wrap(road, s, z, how):
    recipe = {**road.recipe, "envelope": how} if road.recipe else {"envelope": how}
    return RoadProfile(s, z, road.start, f"{road.name}, {how['envelope']} envelope", recipe)


def envelope(road: RoadProfile, kind: str = "point", tyre: Tyre = Tyre()) -> RoadProfile:
    """The effective road for an enveloping model: ``point`` (the road itself), ``average``
    (over the contact length), ``disc`` (rigid wheel of the tyre's radius), ``tandem``."""
    if kind not in ENVELOPES:
        raise ValueError(f"unknown enveloping model {kind!r}; allowed: {', '.join(ENVELOPES)}")
    if kind == "point":
        return road
    if kind == "average":
        return moving_average(road, tyre.contact_length)
    if kind == "disc":
        return rigid_disc(road, tyre.radius)
    return tandem_cam(road, tyre)
