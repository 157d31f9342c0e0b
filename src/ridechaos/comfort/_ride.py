"""Ride comfort, road holding and suspension travel of one steady run, and the speed advice."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridechaos.comfort._iso2631 import PITCH_FACTOR, comfort_band, vibration_measures
from ridechaos.integrate import Numerics, simulate_history
from ridechaos.integrate._api import _pack_vehicles
from ridechaos.model import Vehicle
from ridechaos.model._equations import forces_along
from ridechaos.road import HumpField, road_piece


@dataclass(frozen=True)
class AdviceLimits:
    """What makes a speed advisable.

    Parameters
    ----------
    max_total : float
        Largest total vibration value ``a_v`` at the seat (m/s^2). Default 0.63, the top of
        ISO 2631-1 Annex C's "a little uncomfortable" band.
    max_travel : float
        Suspension travel limit, either way from equilibrium (m). Default 0.08.
    max_lift_off : float
        Largest fraction of time a tyre may be off the road. Default 0 (never).
    seat_offset : float
        Seat position ahead of the body's centre of mass (m; negative: behind). Default 0.4.
    """

    max_total: float = 0.63
    max_travel: float = 0.08
    max_lift_off: float = 0.0
    seat_offset: float = 0.4

    def __post_init__(self):
        for name in ("max_total", "max_travel"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if not 0 <= self.max_lift_off <= 1:
            raise ValueError(f"max_lift_off must be in [0, 1], got {self.max_lift_off!r}")
        if not math.isfinite(self.seat_offset):
            raise ValueError("seat_offset must be finite")


def steady_state(speed: float, vehicle: Vehicle, road: HumpField, numerics: Numerics,
                 samples_per_period: int = 32):  # fmt: skip
    """The recorded part of a constant-speed run (after the transient), a whole number of
    periods, as ``(t, y, s)`` with ``samples_per_period`` samples per excitation period."""
    n = numerics.steps_per_period
    if n % samples_per_period:
        samples_per_period = math.gcd(n, samples_per_period)
    hist = simulate_history(speed, vehicle, road, numerics, decimate=n // samples_per_period)
    t = hist["time"].values
    keep = (numerics.periods - 1) * samples_per_period
    if keep < 2 * samples_per_period:
        raise ValueError("comfort needs at least 3 recorded periods (--periods)")
    sl = slice(t.size - 1 - keep, t.size - 1)
    return (t[sl], hist["state"].values[sl], hist["position"].values[sl],
            hist.attrs["status"])  # fmt: skip


def ride_measures(speed: float, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                  numerics: Numerics = Numerics(), limits: AdviceLimits = AdviceLimits(),
                  steady=None) -> dict:  # fmt: skip
    """Comfort (ISO 2631-1), road holding and suspension travel at constant ``speed`` (m/s),
    over the steady part of the run (``steady``: that part, ``(t, y, s, status)`` over whole
    periods, when the caller has it already)."""
    t, y, s, status = steady_state(speed, vehicle, road, numerics) if steady is None else steady
    if status != "ok" or not np.all(np.isfinite(y)):
        return {"status": "diverged"}
    fs = 1.0 / np.median(np.diff(t))
    packed = road.pack()
    wb = vehicle.wheelbase
    zf, zfd, zr, zrd = (np.empty(s.size) for _ in range(4))
    for i, si in enumerate(s):
        z0, sl, s0 = road_piece(si, packed)
        zf[i], zfd[i] = z0 + sl * (si - s0), sl * speed
        z0, sl, s0 = road_piece(si - wb, packed)
        zr[i], zrd[i] = z0 + sl * (si - wb - s0), sl * speed
    p, fast, act = _pack_vehicles(vehicle, 1, None)
    out = np.empty((s.size, 6))
    forces_along(np.ascontiguousarray(p.T), fast, act, np.ascontiguousarray(y), zf, zfd, zr, zrd,
                 out)  # fmt: skip
    a_b, a_th = out[:, 4], out[:, 5]
    th, om = y[:, 2], y[:, 3]
    d = limits.seat_offset
    a_seat = a_b - d * (np.cos(th) * a_th - np.sin(th) * om**2)
    seat = vibration_measures(a_seat, fs, "Wk")
    body = vibration_measures(a_b, fs, "Wk")
    pitch = vibration_measures(a_th, fs, "We")
    total = math.hypot(seat["a_w"], PITCH_FACTOR * pitch["a_w"])
    w_f, w_r = vehicle.static_loads
    static = np.array([w_f + vehicle.m_f * vehicle.g, w_r + vehicle.m_r * vehicle.g])
    tyre = out[:, 2:4]
    load = tyre if vehicle.force_law == "preloaded" else tyre + static  # total contact load
    dyn = (load - static) / static
    lift = np.mean(load <= 0.0, axis=0)
    d_f = y[:, 0] - vehicle.l_f * np.sin(th) - y[:, 4]
    d_r = y[:, 0] + vehicle.l_r * np.sin(th) - y[:, 6]
    travel = np.array([np.max(np.abs(d_f)), np.max(np.abs(d_r))])
    return {
        "status": "ok",
        "a_w_seat": seat["a_w"], "vdv_seat": seat["vdv"], "crest_factor_seat": seat["crest_factor"],
        "use_vdv": seat["use_vdv"], "a_w_body": body["a_w"], "a_w_pitch": pitch["a_w"],
        "a_v_total": total, "comfort": comfort_band(total),
        "tyre_load_rms": [float(np.sqrt(np.mean(dyn[:, k] ** 2))) for k in range(2)],
        "tyre_load_peak": [float(np.max(np.abs(dyn[:, k]))) for k in range(2)],
        "lift_off_fraction": [float(lift[0]), float(lift[1])],
        "travel_peak": [float(travel[0]), float(travel[1])],
        "record_s": float(t[-1] - t[0] + 1.0 / fs),
    }  # fmt: skip


def advise_speeds(sweep_ds, measures: list[dict], limits: AdviceLimits) -> dict:
    """Join a classified sweep and per-speed ride measures into ranked speed windows.

    A speed is advised when its motion is periodic, ``a_v`` is at most ``limits.max_total``,
    no tyre leaves the road longer than ``limits.max_lift_off`` and the suspension travel
    stays within ``limits.max_travel``. Contiguous advised speeds form windows, ranked by their
    mean ``a_v`` (most comfortable first).
    """
    speeds = sweep_ds["speed_kmh"].values
    classes = [str(c) for c in sweep_ds["motion_class"].values]
    rows = []
    for v, cls, m in zip(speeds, classes, measures, strict=True):
        reasons = []
        if not cls.startswith("period-"):
            reasons.append(f"motion is {cls}")
        if m.get("status") != "ok":
            reasons.append("diverged")
        else:
            if m["a_v_total"] > limits.max_total:
                reasons.append(f"a_v {m['a_v_total']:.2f} m/s^2 > {limits.max_total:g}")
            if max(m["lift_off_fraction"]) > limits.max_lift_off:
                reasons.append(f"tyre off the road {100 * max(m['lift_off_fraction']):.1f}% "
                               "of the time")  # fmt: skip
            if max(m["travel_peak"]) > limits.max_travel:
                reasons.append(f"suspension travel {1e3 * max(m['travel_peak']):.0f} mm > "
                               f"{1e3 * limits.max_travel:.0f} mm")  # fmt: skip
        rows.append({"speed_kmh": float(v), "class": cls, "advised": not reasons,
                     "reasons": reasons, **m})  # fmt: skip
    windows, start = [], None
    for i, r in enumerate(rows + [{"advised": False}]):
        if r["advised"] and start is None:
            start = i
        elif not r["advised"] and start is not None:
            part = rows[start:i]
            windows.append({
                "from_kmh": part[0]["speed_kmh"], "to_kmh": part[-1]["speed_kmh"],
                "n_speeds": len(part), "classes": sorted({p["class"] for p in part}),
                "a_v_mean": float(np.mean([p["a_v_total"] for p in part])),
                "a_v_max": float(np.max([p["a_v_total"] for p in part])),
                "vdv_max": float(np.max([p["vdv_seat"] for p in part])),
                "tyre_load_peak_max": float(np.max([max(p["tyre_load_peak"]) for p in part])),
                "lift_off_max": float(np.max([max(p["lift_off_fraction"]) for p in part])),
                "travel_max": float(np.max([max(p["travel_peak"]) for p in part])),
            })  # fmt: skip
            start = None
    windows.sort(key=lambda w: w["a_v_mean"])
    for rank, w in enumerate(windows, 1):
        w["rank"] = rank
    return {"windows": windows, "speeds": rows}
