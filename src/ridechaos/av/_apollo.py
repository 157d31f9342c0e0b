"""Apollo's speed bump rule: one speed for every bump.

Apollo's planner applies the gflag ``speed_bump_speed_limit`` (m/s, default 4.4704 = 10 mph)
over every speed bump of its map, whatever the bump or the vehicle.
"""

from __future__ import annotations

import math

from ridechaos.units import ms_to_kmh

APOLLO_SPEED_BUMP_LIMIT = 4.4704  # m/s, 10 mph


def apollo_speed() -> float:
    """Apollo's crossing speed (km/h) for any bump: 16.09 km/h."""
    return float(ms_to_kmh(APOLLO_SPEED_BUMP_LIMIT))


def apollo_flag_line(results) -> str:
    """The gflag line ``--speed_bump_speed_limit=<m/s>`` that makes Apollo's one speed safe for
    every bump of ``results`` (:func:`crossing_speeds`): the slowest bump's crossing speed.
    Raises ``ValueError`` when a bump has no admissible speed (none is safe)."""
    speeds = []
    for r in results:
        if r["speed_kmh"] is None:
            raise ValueError(f"bump {r['id']!r} has no admissible crossing speed; no single "
                             "speed limit is safe for every bump")  # fmt: skip
        speeds.append(r["speed_kmh"])
    if not speeds:
        raise ValueError("no bumps")
    v = math.floor(min(speeds) / 3.6 * 1e4) / 1e4  # rounded down: never above the slowest
    return f"--speed_bump_speed_limit={v:.4f}"
