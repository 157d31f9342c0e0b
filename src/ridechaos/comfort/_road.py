"""Comfort and road holding of passes over a road with no period (a hump sequence, a rough
road, a measured profile): what the time history says, batched over speeds.

Per speed: ISO 2631-1 seat comfort (``a_w``, VDV, MTVV, crest factor and whether the standard
asks for VDV), the pitch's ``a_w`` and the total value; road holding (the dynamic load
coefficient ``sigma(F_z) / F_static``, the smallest ``F_z / F_static``, time off the road); the
peak vertical body acceleration; the suspension's largest compression and extension from the
static position.
"""

from __future__ import annotations

import math

import numpy as np

from ridechaos.comfort._iso2631 import PITCH_FACTOR, comfort_band, vibration_measures
from ridechaos.integrate._api import _pack_vehicles
from ridechaos.integrate._roads import explain_divergence, road_runs, status_name
from ridechaos.model import Vehicle
from ridechaos.model._equations import forces_along

MEASURES = ("a_w_seat", "vdv_seat", "mtvv_seat", "crest_factor_seat", "a_w_pitch",
            "a_v_total", "peak_body_acceleration_g", "dlc_front", "dlc_rear",
            "min_load_ratio_front", "min_load_ratio_rear", "lift_off_s_front",
            "lift_off_s_rear", "compression_max_m", "extension_max_m")  # fmt: skip


def pass_signals(y, s, v, vehicle: Vehicle, road, seat_offset: float = 0.4) -> dict:
    """The time series a pass is judged by, from its states ``y`` (n, 8) at front-axle
    positions ``s`` (m) and speed(s) ``v`` (m/s, scalar or per sample): ``a_body``, ``a_pitch``,
    ``a_seat`` (unweighted), ``load`` (n, 2) tyre loads (N), ``static`` (2,), ``ratio`` (n, 2),
    ``d`` (n, 2) suspension extensions from the static position and ``on_stop`` (n, 2)."""
    wb = vehicle.wheelbase
    zf, zfd = road.height(s), np.asarray(road.slope(s)) * v
    zr, zrd = road.height(s - wb), np.asarray(road.slope(s - wb)) * v
    p, fast, act = _pack_vehicles(vehicle, 1, None)
    out = np.empty((s.size, 6))
    forces_along(np.ascontiguousarray(p.T), fast, act, np.ascontiguousarray(y),
                 *(np.ascontiguousarray(x, dtype=float) for x in (zf, zfd, zr, zrd)), out)
    a_b, a_th = out[:, 4], out[:, 5]
    th, om = y[:, 2], y[:, 3]
    w_f, w_r = vehicle.static_loads
    static = np.array([w_f + vehicle.m_f * vehicle.g, w_r + vehicle.m_r * vehicle.g])
    tyre = out[:, 2:4]
    load = tyre if vehicle.force_law == "preloaded" else tyre + static
    d = np.stack([y[:, 0] - vehicle.l_f * np.sin(th) - y[:, 4],
                  y[:, 0] + vehicle.l_r * np.sin(th) - y[:, 6]], axis=1)  # fmt: skip
    return {"a_body": a_b, "a_pitch": a_th,
            "a_seat": a_b - seat_offset * (np.cos(th) * a_th - np.sin(th) * om**2),
            "load": load, "static": static, "ratio": load / static, "d": d,
            "on_stop": (-d > vehicle.stop_jounce) | (d > vehicle.stop_rebound)}  # fmt: skip


def pass_measures(t, y, s, v, vehicle: Vehicle, road, seat_offset: float = 0.4,
                  signals: dict | None = None) -> dict:  # fmt: skip
    """The measures of one pass from its history ``t`` (s), states ``y`` (n, 8), front-axle
    positions ``s`` (m) at speed(s) ``v`` (m/s); ``signals`` from :func:`pass_signals` when the
    caller has them already."""
    fs = 1.0 / float(np.median(np.diff(t)))
    sig = pass_signals(y, s, v, vehicle, road, seat_offset) if signals is None else signals
    a_b, load, static, ratio, d = sig["a_body"], sig["load"], sig["static"], sig["ratio"], sig["d"]
    on_stop = sig["on_stop"]
    seat = vibration_measures(sig["a_seat"], fs, "Wk", pad=True)
    pitch = vibration_measures(sig["a_pitch"], fs, "We", pad=True)
    total = math.hypot(seat["a_w"], PITCH_FACTOR * pitch["a_w"])
    # the share of the free travel used (free: up to the stops' clearances)
    jounce = np.max(-d, axis=0)
    rebound = np.max(d, axis=0)
    share = np.maximum(jounce / vehicle.stop_jounce, rebound / vehicle.stop_rebound)
    return {
        "a_w_seat": seat["a_w"], "vdv_seat": seat["vdv"], "mtvv_seat": seat["mtvv"],
        "crest_factor_seat": seat["crest_factor"], "use_vdv": seat["use_vdv"],
        "a_w_pitch": pitch["a_w"], "a_v_total": total, "comfort": comfort_band(total),
        "peak_body_acceleration_g": float(np.max(np.abs(a_b)) / vehicle.g),
        "dlc_front": float(np.std(load[:, 0]) / static[0]),
        "dlc_rear": float(np.std(load[:, 1]) / static[1]),
        "min_load_ratio_front": float(np.min(ratio[:, 0])),
        "min_load_ratio_rear": float(np.min(ratio[:, 1])),
        "lift_off_s_front": float(np.sum(load[:, 0] <= 0.0) / fs),
        "lift_off_s_rear": float(np.sum(load[:, 1] <= 0.0) / fs),
        "stop_contact_s_front": float(np.sum(on_stop[:, 0]) / fs),
        "stop_contact_s_rear": float(np.sum(on_stop[:, 1]) / fs),
        "travel_share_front": float(share[0]) if vehicle.has_stops else None,
        "travel_share_rear": float(share[1]) if vehicle.has_stops else None,
        "compression_max_m": float(max(0.0, -np.min(d))),
        "extension_max_m": float(max(0.0, np.max(d))),
        "record_s": float(t[-1] - t[0]),
    }  # fmt: skip


def ride_over_road(road, speeds, vehicle: Vehicle = Vehicle(), seat_offset: float = 0.4,
                   settle: float = 2.0, record_rate: float = 500.0, progress=None):  # fmt: skip
    """Passes over ``road`` at each speed (m/s): ``(dataset of histories, list of measures)``;
    a diverged pass gets ``{"status": "diverged", "reason": ...}``."""
    ds = road_runs(road, speeds, vehicle, settle=settle, record_rate=record_rate)
    rows = []
    for j in range(ds.sizes["speed"]):
        n = int(ds["n_samples"].values[j])
        t = ds["time"].values[j, :n]
        y = ds["state"].values[j, :n]
        s = ds["position"].values[j, :n]
        v = float(ds["speed"].values[j])
        st = status_name(ds["status"].values[j])
        row = {"speed_kmh": float(ds["speed_kmh"].values[j]), "status": st}
        if st == "ok":
            row.update(pass_measures(t, y, s, v, vehicle, road, seat_offset))
        else:
            row["reason"] = explain_divergence(t, y, vehicle)
        rows.append(row)
        if progress is not None:
            progress(j + 1, ds.sizes["speed"])
    return ds, rows
