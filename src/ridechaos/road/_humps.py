"""Consecutive trapezoidal speed-control humps along the road coordinate (SPEC section 2)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ridechaos.road._defaults import HUMP_GAP, HUMP_HEIGHT, HUMP_LENGTH

_TABLES: dict = {}  # (road, steps per period, wheelbase) -> strobe table


@dataclass(frozen=True)
class HumpField:
    """A field of consecutive trapezoidal humps (paper Fig. 2b, Eq. 3-8, read along the road).

    Each period of length ``L_p = S1 + S2`` holds a trapezoid that rises over the ramp ``a``,
    stays at height ``h``, falls over ``a`` (``S1`` long in all), then ``S2`` of flat road.
    The first hump starts at ``s = 0``; the road is flat for ``s < 0`` and, when ``n_humps`` is
    given, after the last hump.

    Parameters
    ----------
    h : float
        Hump height (m), >= 0. Default 0.015.
    S1 : float
        Hump length (m), > 0. Default 0.5.
    S2 : float
        Gap between humps (m), >= 0. Default 0.5.
    a : float, optional
        Ramp length (m), ``0 < a <= S1/2``. The paper gives none; default ``S1/4``.
    n_humps : int, optional
        Number of humps; ``None`` (default) for an endless field.
    start : float
        Road coordinate of the front axle at ``t = 0`` (m). Default 0: the front axle is at the
        first hump's start.
    """

    h: float = HUMP_HEIGHT
    S1: float = HUMP_LENGTH
    S2: float = HUMP_GAP
    a: float | None = None
    n_humps: int | None = None
    start: float = 0.0

    def __post_init__(self) -> None:
        def finite(x):
            return isinstance(x, int | float) and math.isfinite(x)

        if not (finite(self.h) and self.h >= 0):
            raise ValueError(f"hump height h must be a finite number >= 0 m, got {self.h!r}")
        if not (finite(self.S1) and self.S1 > 0):
            raise ValueError(f"hump length S1 must be a finite number > 0 m, got {self.S1!r}")
        if not (finite(self.S2) and self.S2 >= 0):
            raise ValueError(f"gap S2 must be a finite number >= 0 m, got {self.S2!r}")
        if self.a is None:
            object.__setattr__(self, "a", self.S1 / 4)
        if not (finite(self.a) and 0 < self.a <= self.S1 / 2):
            raise ValueError(
                f"ramp length a must satisfy 0 < a <= S1/2 = {self.S1 / 2:g} m, got {self.a!r}"
            )
        if self.n_humps is not None and not (
            isinstance(self.n_humps, int | np.integer) and self.n_humps >= 0
        ):
            raise ValueError(f"n_humps must be a whole number >= 0 or None, got {self.n_humps!r}")
        if not finite(self.start):
            raise ValueError(f"start must be a finite road coordinate in m, got {self.start!r}")

    @property
    def period(self) -> float:
        """Length of one hump period ``L_p = S1 + S2`` (m)."""
        return self.S1 + self.S2

    def replace(self, **changes) -> HumpField:
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def pack(self) -> np.ndarray:
        """``(h, S1, a, L_p, n_humps)`` as the kernels read it (``n_humps = -1``: endless)."""
        nh = -1.0 if self.n_humps is None else float(self.n_humps)
        return np.array([self.h, self.S1, self.a, self.period, nh])

    def height(self, s) -> np.ndarray:
        """Road height ``z(s)`` (m) at road coordinates ``s`` (m), any shape."""
        from ridechaos.road._pieces import road_piece

        s = np.asarray(s, dtype=float)
        road = self.pack()
        out = np.empty_like(s)
        flat = out.reshape(-1)
        for i, si in enumerate(s.reshape(-1)):
            z, slope, s0 = road_piece(si, road)
            flat[i] = z + slope * (si - s0)
        return out

    def slope(self, s) -> np.ndarray:
        """Road slope ``dz/ds`` on the piece that starts at or before ``s`` (right-continuous)."""
        from ridechaos.road._pieces import road_piece

        s = np.asarray(s, dtype=float)
        road = self.pack()
        out = np.empty_like(s)
        flat = out.reshape(-1)
        for i, si in enumerate(s.reshape(-1)):
            flat[i] = road_piece(si, road)[1]
        return out

    def strobe_table(self, steps_per_period: int, wheelbase: float) -> dict:
        """Road input of one excitation period for the constant-speed kernel.

        At constant speed with ``N`` steps per period, step ``j`` of every period covers the
        same stretch of the hump profile, so the road input depends only on the phase; its rate
        scales with the speed. A step that contains a corner of the front or rear road is split
        there into sub-steps, so every sub-step lies on one road piece (with the default hump, a
        wheelbase of 2.5 periods and ``N`` a multiple of 8, no step is split). The table is for
        the periodic profile; the kernel switches each axle's input off outside the field with
        the hump indices ``foff`` and ``roff``.

        Returns
        -------
        dict
            Arrays of shape (K,) for the K >= N sub-steps of a period: ``frac`` (length in
            steps), ``zf, sf`` (front height at the sub-step's start and slope dz/ds), ``zr, sr``
            (the same at the rear), ``foff, roff`` (hump index under each axle in period 0; in
            period ``n`` it is ``n + off``); and ``ds = L_p / N``.
        """
        # a sequential sweep asks for the same table at every speed (9 ms each): keep them
        tab = _TABLES.get((self, int(steps_per_period), float(wheelbase)))
        if tab is None:
            tab = self._strobe_table(int(steps_per_period), float(wheelbase))
            if len(_TABLES) > 64:
                _TABLES.clear()
            _TABLES[(self, int(steps_per_period), float(wheelbase))] = tab
        return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in tab.items()}

    def _strobe_table(self, steps_per_period: int, wheelbase: float) -> dict:
        from ridechaos.road._pieces import road_piece

        lp = self.period
        periodic = self.pack()
        periodic[4] = -1.0

        def piece(x):
            k = math.floor(x / lp)
            z0, slope, s0 = road_piece(x - k * lp, periodic)
            return k, z0, slope, s0 + k * lp

        own = np.array([0.0, self.a, self.S1 - self.a, self.S1])
        return periodic_table(piece, own, lp, self.start, steps_per_period, wheelbase)


def periodic_table(piece, own, lp: float, start: float, steps_per_period: int,
                   wheelbase: float) -> dict:  # fmt: skip
    """The constant-speed road table of any periodic piecewise-linear road.

    ``piece(x) -> (period index, z0, slope, s0)`` gives the piece under ``x`` (``z = z0 +
    slope (x - s0)``) of the endless road; ``own`` are the corners within one period
    ``[0, lp)``. Each of the ``N`` steps of a period is split at the corners of the front and the
    rear road (the rear one wheelbase behind) that fall inside it.
    """
    n = int(steps_per_period)
    ds = lp / n
    tol = 1e-9 * ds
    own = np.asarray(own, dtype=float)

    def corners_in(lo, hi):
        ks = np.arange(math.floor(lo / lp) - 1, math.floor(hi / lp) + 2)
        c = (ks[:, None] * lp + own[None, :]).ravel()
        return c[(c > lo + tol) & (c < hi - tol)]

    cols = {k: [] for k in ("frac", "zf", "sf", "zr", "sr", "foff", "roff")}
    for j in range(n):
        lo = start + j * ds
        hi = lo + ds
        inner = np.concatenate([corners_in(lo, hi), corners_in(lo - wheelbase, hi - wheelbase)
                                + wheelbase])  # fmt: skip
        cuts = np.concatenate([[lo], np.unique(inner), [hi]])
        for c0, c1 in zip(cuts[:-1], cuts[1:], strict=True):
            mid = 0.5 * (c0 + c1)
            kf, z0, slope, s0 = piece(mid)
            cols["frac"].append((c1 - c0) / ds)
            cols["zf"].append(z0 + slope * (c0 - s0))
            cols["sf"].append(slope)
            cols["foff"].append(kf)
            kr, z0, slope, s0 = piece(mid - wheelbase)
            cols["zr"].append(z0 + slope * (c0 - wheelbase - s0))
            cols["sr"].append(slope)
            cols["roff"].append(kr)
    table = {k: np.array(v, dtype=np.int64 if k.endswith("off") else float)
             for k, v in cols.items()}  # fmt: skip
    table["ds"] = ds
    return table
