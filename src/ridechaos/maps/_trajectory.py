"""A speed history along a route as the trajectory an autonomous-driving stack takes: the
fields of Autoware's ``autoware_planning_msgs/TrajectoryPoint`` that a speed plan sets."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

TRAJECTORY_FIELDS = ("time_from_start_s", "s_m", "x_m", "y_m", "yaw_rad",
                     "longitudinal_velocity_mps", "acceleration_mps2")  # fmt: skip


def trajectory(route, t, v, s=None, a=None) -> dict[str, np.ndarray]:
    """The trajectory of speeds ``v`` (m/s) at times ``t`` (s) along ``route``: the route
    coordinate (``s``, else the trapezoidal integral of ``v``), the pose on the centreline, and
    the acceleration (``a``, else the derivative of ``v`` by central differences, one-sided at
    the ends). Points beyond the route's end (the run-out after the last lanelet) keep its last
    pose."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    if t.ndim != 1 or t.size < 2 or t.shape != v.shape or not np.all(np.diff(t) > 0):
        raise ValueError("a trajectory needs at least two samples, times increasing, one speed each")
    if s is None:
        s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    s = np.asarray(s, dtype=float)
    a = np.gradient(v, t) if a is None else np.asarray(a, dtype=float)
    x, y, yaw = route.pose(s)
    return {"time_from_start_s": t - t[0], "s_m": s, "x_m": x, "y_m": y, "yaw_rad": yaw,
            "longitudinal_velocity_mps": v, "acceleration_mps2": a}  # fmt: skip


def write_trajectory_csv(path, traj: dict) -> Path:
    """``traj`` as CSV, one row per point, the fields of :data:`TRAJECTORY_FIELDS`, every
    number as Python's shortest round-trip form."""
    from ridechaos.io._files import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(TRAJECTORY_FIELDS)
        cols = [np.asarray(traj[k], dtype=float) for k in TRAJECTORY_FIELDS]
        for row in zip(*cols, strict=True):
            w.writerow([repr(float(x)) for x in row])
    return path
