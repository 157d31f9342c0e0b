"""Autoware's speed bump rule: a clamped straight line from a bump's height to a speed.

``autoware_behavior_velocity_speed_bump_module`` reads a bump's ``height`` from the Lanelet2
map and its ``speed_calculation`` parameters (``speed_bump.param.yaml``): at ``min_height`` or
lower the speed is ``max_speed``, at ``max_height`` or higher ``min_speed``, linear between
(defaults 0.05 m and 0.30 m, 1.39 and 2.78 m/s: 10 km/h at 5 cm, 5 km/h at 30 cm). A bump's
``slow_down_speed`` tag (km/h) overrides the line. Neither the bump's length or shape nor the
vehicle enters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridechaos.units import kmh_to_ms, ms_to_kmh


@dataclass(frozen=True)
class AutowareParams:
    """``speed_calculation`` of ``speed_bump.param.yaml``: heights in m, speeds in m/s."""

    min_height: float = 0.05
    max_height: float = 0.30
    min_speed: float = 1.39
    max_speed: float = 2.78

    def __post_init__(self):
        for name in ("min_height", "max_height", "min_speed", "max_speed"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v)):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
        if not self.max_height > self.min_height:
            raise ValueError(f"max_height ({self.max_height:g}) must exceed min_height "
                             f"({self.min_height:g})")  # fmt: skip


def autoware_speed(height_m, params: AutowareParams = AutowareParams()):
    """Autoware's crossing speed (km/h) for bump height(s) ``height_m`` (m): the line through
    ``(min_height, max_speed)`` and ``(max_height, min_speed)``, clamped to those speeds outside
    the heights. A scalar for a scalar height, else an array."""
    h = np.asarray(height_m, dtype=float)
    w = np.clip((h - params.min_height) / (params.max_height - params.min_height), 0.0, 1.0)
    v = ms_to_kmh(params.max_speed + (params.min_speed - params.max_speed) * w)
    return float(v) if np.ndim(v) == 0 else v


def _weights(h, h1, h2):
    return np.clip((h - h1) / (h2 - h1), 0.0, 1.0)


def _solve(h, v, h1, h2):
    """Least-squares speeds ``(max_speed, min_speed)`` for breakpoints ``h1 < h2`` and the sum
    of squared residuals: with the breakpoints fixed the clamped line is linear in them."""
    w = _weights(h, h1, h2)
    a = np.stack([1.0 - w, w], axis=1)
    coef, *_ = np.linalg.lstsq(a, v, rcond=None)
    r = a @ coef - v
    return coef, float(r @ r)


def fit_autoware(heights_m, speeds_kmh) -> tuple[AutowareParams, float]:
    """The four ``speed_calculation`` values whose clamped line fits ``speeds_kmh`` against
    ``heights_m`` best in least squares, and the worst error of that fit (km/h).

    With the breakpoints fixed the line is linear in its two speeds (solved exactly); the
    breakpoints are taken from every pair of the data's heights and the midpoints between them
    (and a little beyond the ends), then refined by Nelder-Mead. A line given is recovered
    (where the data reach below and above its breakpoints; else any breakpoints outside the
    data fit as well). A vehicle whose speed depends on more than the height (the bump's length
    and shape) shows as a worst error no line can remove."""
    from scipy.optimize import minimize

    h = np.asarray(heights_m, dtype=float).ravel()
    v = kmh_to_ms(np.asarray(speeds_kmh, dtype=float).ravel())
    if h.size != v.size or h.size == 0:
        raise ValueError(f"need as many speeds as heights, at least one; got {h.size} heights "
                         f"and {v.size} speeds")  # fmt: skip
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(v))):
        raise ValueError("heights and speeds must be finite")
    u = np.unique(h)
    if u.size == 1:  # one height: any line through its mean speed
        m = float(np.mean(v))
        p = AutowareParams(float(u[0]), float(u[0]) + 0.01, m, m)
        return p, float(np.max(np.abs(ms_to_kmh(v - m))))
    span = u[-1] - u[0]
    cand = np.unique(np.concatenate([u, 0.5 * (u[1:] + u[:-1]), [u[0] - 0.1 * span,
                                                                  u[-1] + 0.1 * span]]))
    best = (math.inf, None)
    for i in range(cand.size):
        for j in range(i + 1, cand.size):
            _, sse = _solve(h, v, cand[i], cand[j])
            if sse < best[0]:
                best = (sse, (cand[i], cand[j]))

    def cost(x):
        if not x[1] > x[0] + 1e-9 * span:
            return math.inf
        return _solve(h, v, x[0], x[1])[1]

    res = minimize(cost, np.array(best[1]), method="Nelder-Mead",
                   options={"xatol": 1e-12 * span, "fatol": 1e-30, "maxiter": 4000})  # fmt: skip
    h1, h2 = (res.x if res.fun <= best[0] else np.array(best[1]))
    (s_max, s_min), _ = _solve(h, v, h1, h2)
    p = AutowareParams(float(h1), float(h2), float(s_min), float(s_max))
    err = float(np.max(np.abs(autoware_speed(h, p) - ms_to_kmh(v))))
    return p, err


def speed_bump_param_yaml(params: AutowareParams = AutowareParams(), slow_start_margin: float = 1.0,
                          slow_end_margin: float = 1.0, print_debug_info: bool = False,
                          comment: str | None = None) -> str:  # fmt: skip
    """``speed_bump.param.yaml`` in Autoware's layout (``/**: ros__parameters: speed_bump:``,
    the module's margins, then ``speed_calculation``). The margins default to the values of
    Autoware's own file (1.0 m each, no debug output)."""
    head = "".join(f"# {line}\n" for line in (comment or "").splitlines())
    return (
        f"{head}/**:\n  ros__parameters:\n    speed_bump:\n"
        f"      slow_start_margin: {float(slow_start_margin)!r}\n"
        f"      slow_end_margin: {float(slow_end_margin)!r}\n"
        f"      print_debug_info: {'true' if print_debug_info else 'false'}\n\n"
        "      # limits for speed bump height and slow down speed to create a linear equation\n"
        "      speed_calculation:\n"
        f"        min_height: {_num(params.min_height)} # [m]\n"
        f"        max_height: {_num(params.max_height)} # [m]\n"
        f"        min_speed: {_num(params.min_speed)} # [m/s] = [{ms_to_kmh(params.min_speed):.4g} kph]\n"
        f"        max_speed: {_num(params.max_speed)} # [m/s] = [{ms_to_kmh(params.max_speed):.4g} kph]\n"
    )  # fmt: skip


def _num(x: float) -> str:
    return f"{float(x):.6g}"


def write_speed_bump_param_yaml(path, params: AutowareParams = AutowareParams(), **kw):
    """Write :func:`speed_bump_param_yaml` to ``path``; returns the path."""
    from pathlib import Path

    from ridechaos.io._files import write_text

    write_text(Path(path), speed_bump_param_yaml(params, **kw))
    return Path(path)
