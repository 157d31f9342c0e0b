"""Speed profiles v(t) (SPEC section 3).

Every profile hands the kernels one representation: a piecewise polynomial in time
(``scipy.interpolate.PPoly`` convention, speed in m/s) and its antiderivative (the position
travelled), so a kernel evaluates any profile with the same few lines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.polynomial import Polynomial

if TYPE_CHECKING:  # SciPy loads where a profile is evaluated, not on import (start-up time)
    from scipy.interpolate import PPoly

from ridechaos.units import kmh_to_ms

# Paper Eq. (10): v(X) = a1 X^5 + ... + a6 in km/h, X read as time in seconds.
PAPER_COEFFICIENTS = (4.9084e-7, -1.4323e-4, 1.55e-2, -7.583e-1, 1.64461e1, -7.71952e-1)


def paper_polynomial(X):
    """The paper's 5th-order speed fit, Eq. (9)-(10): speed in km/h at ``X`` (s)."""
    return np.polyval(PAPER_COEFFICIENTS, X)


def paper_time_at(v_kmh: float) -> float:
    """The ``X`` (s) at which the paper's fit reaches ``v_kmh`` on its rising branch (2-10 s)."""
    lo, hi = 0.0, 10.5
    if not paper_polynomial(lo) < v_kmh < paper_polynomial(hi):
        raise ValueError(
            f"the paper's speed fit covers {paper_polynomial(lo):.1f}-{paper_polynomial(hi):.1f} "
            f"km/h, got {v_kmh!r}"
        )
    from scipy.optimize import brentq

    return brentq(lambda x: paper_polynomial(x) - v_kmh, lo, hi, xtol=1e-14)


def _check(name, value, lo=0.0, strict=True):
    ok = isinstance(value, int | float) and math.isfinite(value)
    ok = ok and (value > lo if strict else value >= lo)
    if not ok:
        raise ValueError(f"{name} must be a finite number {'>' if strict else '>='} {lo:g}, "
                         f"got {value!r}")  # fmt: skip


class SpeedProfile:
    """Base: a speed history ``v(t) > 0`` (m/s) on ``0 <= t <= duration``."""

    kind = "profile"

    def ppoly(self) -> PPoly:  # pragma: no cover - implemented by subclasses
        raise NotImplementedError

    @property
    def duration(self) -> float:
        return float(self.ppoly().x[-1])

    def __call__(self, t):
        """Speed (m/s) at times ``t`` (s)."""
        return self.ppoly()(t)

    def position(self, t):
        """Distance travelled (m) from ``t = 0`` to ``t`` (s)."""
        return self.ppoly().antiderivative()(t)

    @property
    def v_max(self) -> float:
        t = np.linspace(0.0, self.duration, 2001)
        return float(np.max(self(t)))

    @property
    def v_min(self) -> float:
        t = np.linspace(0.0, self.duration, 2001)
        return float(np.min(self(t)))

    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(breaks, coefficients of v, coefficients of the position)`` for the kernels."""
        pp = self.ppoly()
        anti = pp.antiderivative()
        return (np.ascontiguousarray(pp.x, dtype=float), np.ascontiguousarray(pp.c, dtype=float),
                np.ascontiguousarray(anti.c, dtype=float))  # fmt: skip

    def to_dict(self) -> dict:
        raise NotImplementedError


class _PP:
    """A piecewise polynomial in SciPy's ``PPoly`` convention (``c[m, i]`` multiplies
    ``(t - x[i])**(k - 1 - m)``; the end pieces extrapolate), with what the profiles use of it:
    evaluation and a continuous antiderivative that is 0 at ``x[0]``. Written here so that a
    constant-speed run does not import SciPy's interpolation package (0.4 s at start-up)."""

    def __init__(self, c, x):
        self.c = np.asarray(c, dtype=float)
        self.x = np.asarray(x, dtype=float)

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self.x, t, side="right") - 1, 0, self.x.size - 2)
        dt = t - self.x[i]
        acc = np.zeros_like(dt)
        for m in range(self.c.shape[0]):
            acc = acc * dt + self.c[m, i]
        return acc

    def antiderivative(self) -> _PP:
        k, n = self.c.shape
        c = np.zeros((k + 1, n))
        for m in range(k):
            c[m] = self.c[m] / (k - m)
        h = np.diff(self.x)
        for i in range(1, n):
            c[k, i] = c[k, i - 1] + sum(c[m, i - 1] * h[i - 1] ** (k - m) for m in range(k))
        return _PP(c, self.x)


def _pieces(pieces: list[tuple[float, Polynomial]]) -> _PP:
    """Join ``(length, polynomial in local time)`` pieces into one piecewise polynomial of
    common degree."""
    deg = max(p.degree() for _, p in pieces)
    x = np.concatenate([[0.0], np.cumsum([length for length, _ in pieces])])
    c = np.zeros((deg + 1, len(pieces)))
    for i, (_, p) in enumerate(pieces):
        coef = np.zeros(deg + 1)
        coef[: len(p.coef)] = p.coef
        c[:, i] = coef[::-1]
    return _PP(c, x)


@dataclass(frozen=True)
class ConstantSpeed(SpeedProfile):
    """Constant speed ``v`` (m/s) for ``duration`` seconds."""

    v: float
    duration_s: float = 60.0
    kind = "constant"

    def __post_init__(self):
        _check("speed", self.v)
        _check("duration", self.duration_s)

    def ppoly(self) -> PPoly:
        return _pieces([(self.duration_s, Polynomial([self.v]))])

    def to_dict(self) -> dict:
        return {"kind": self.kind, "v": self.v, "duration_s": self.duration_s}


@dataclass(frozen=True)
class PaperPass(SpeedProfile):
    """The paper's fit (Eq. 9-10) as a pass between two speeds.

    Accelerating: ``v(t) = poly(X_from + t/k)``; decelerating: ``v(t) = poly(X_from - t/k)``,
    where ``poly(X_from) = v_from``. ``k >= 1`` stretches the pass in time without changing
    the speeds it runs through (``k = 1``: 30 -> 100 km/h in 7.58 s). An optional ``lead_in``
    (s) at the entry speed comes first.

    Parameters
    ----------
    direction : {"accelerate", "decelerate"}
    k : float
        Time stretch, >= 1. Default 1.
    v_from_kmh, v_to_kmh : float
        Entry and exit speed (km/h); default 30 -> 100 (accelerate) or 100 -> 30 (decelerate).
    lead_in : float
        Seconds at the entry speed before the pass, >= 0. Default 0.
    """

    direction: str = "accelerate"
    k: float = 1.0
    v_from_kmh: float | None = None
    v_to_kmh: float | None = None
    lead_in: float = 0.0
    kind = "paper"

    def __post_init__(self):
        if self.direction not in ("accelerate", "decelerate"):
            raise ValueError(f"direction must be accelerate or decelerate, got {self.direction!r}")
        if not (isinstance(self.k, int | float) and math.isfinite(self.k) and self.k >= 1):
            raise ValueError(f"time stretch k must be a finite number >= 1, got {self.k!r}")
        _check("lead_in", self.lead_in, strict=False)
        up = self.direction == "accelerate"
        if self.v_from_kmh is None:
            object.__setattr__(self, "v_from_kmh", 30.0 if up else 100.0)
        if self.v_to_kmh is None:
            object.__setattr__(self, "v_to_kmh", 100.0 if up else 30.0)
        if up != (self.v_to_kmh > self.v_from_kmh):
            raise ValueError(
                f"a pass that should {self.direction} cannot go from {self.v_from_kmh} "
                f"to {self.v_to_kmh} km/h"
            )
        paper_time_at(self.v_from_kmh)
        paper_time_at(self.v_to_kmh)

    def ppoly(self) -> PPoly:
        x0 = paper_time_at(self.v_from_kmh)
        x1 = paper_time_at(self.v_to_kmh)
        sign = 1.0 if self.direction == "accelerate" else -1.0
        poly = Polynomial(PAPER_COEFFICIENTS[::-1]) / 3.6  # m/s
        local = poly(Polynomial([x0, sign / self.k]))
        pieces = []
        if self.lead_in > 0:
            pieces.append((self.lead_in, Polynomial([kmh_to_ms(self.v_from_kmh)])))
        pieces.append((abs(x1 - x0) * self.k, local))
        return _pieces(pieces)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "direction": self.direction, "k": self.k,
                "v_from_kmh": self.v_from_kmh, "v_to_kmh": self.v_to_kmh,
                "lead_in": self.lead_in}  # fmt: skip


@dataclass(frozen=True)
class LinearRamp(SpeedProfile):
    """Speed changing linearly from ``v0`` to ``v1`` (m/s) over ``duration_s`` seconds, after an
    optional ``lead_in`` (s) at ``v0``."""

    v0: float
    v1: float
    duration_s: float
    lead_in: float = 0.0
    kind = "ramp"

    def __post_init__(self):
        _check("start speed", self.v0)
        _check("end speed", self.v1)
        _check("ramp duration", self.duration_s)
        _check("lead_in", self.lead_in, strict=False)

    def ppoly(self) -> PPoly:
        pieces = []
        if self.lead_in > 0:
            pieces.append((self.lead_in, Polynomial([self.v0])))
        pieces.append((self.duration_s,
                       Polynomial([self.v0, (self.v1 - self.v0) / self.duration_s])))  # fmt: skip
        return _pieces(pieces)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "v0": self.v0, "v1": self.v1, "duration_s": self.duration_s,
                "lead_in": self.lead_in}  # fmt: skip


@dataclass(frozen=True)
class SpeedTable(SpeedProfile):
    """A user table of ``(t, v)`` points (s, m/s), joined by monotone cubic interpolation
    (PCHIP, so the speed never overshoots the table). ``t`` must start at 0 and increase."""

    t: tuple = field(default_factory=tuple)
    v: tuple = field(default_factory=tuple)
    kind = "table"

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        v = np.asarray(self.v, dtype=float)
        if t.ndim != 1 or t.shape != v.shape or t.size < 2:
            raise ValueError("a speed table needs matching 1-D t and v with at least 2 points")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError("a speed table must hold finite numbers")
        if t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ValueError("a speed table's times must start at 0 and strictly increase")
        if np.any(v <= 0):
            raise ValueError("a speed table's speeds must all be > 0 m/s")
        object.__setattr__(self, "t", tuple(t.tolist()))
        object.__setattr__(self, "v", tuple(v.tolist()))

    def ppoly(self) -> PPoly:
        from scipy.interpolate import PchipInterpolator, PPoly

        p = PchipInterpolator(np.array(self.t), np.array(self.v))
        return PPoly(p.c, p.x)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "t": list(self.t), "v": list(self.v)}
