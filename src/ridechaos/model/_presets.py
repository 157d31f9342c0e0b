"""Named vehicles: a documented set of values, each overridable.

``paper`` is the half car of the paper's Table 2 (nonlinear springs and tyres, no travel
limits): the default everywhere, and what ``ridechaos reproduce`` uses.

``passenger-car`` is a physical mid-size passenger car as a half car (both wheels of an axle
lumped): body 1200 kg with a pitch radius of gyration of 1.2 m (J = 1728 kg m^2), centre of
mass 1.1 m behind the front axle on a 2.6 m wheelbase; per axle two 205/60R15 tyres (2 x 210
kN/m, 2 x 80 kg and 2 x 35 kg unsprung at front and rear, lumped as 80 and 70 kg);
linear springs giving 1.2 Hz (front) and 1.4 Hz (rear) body frequencies; dampers of about 30 %
of critical, three times stiffer in rebound than in compression; unilateral tyres; bump stops
70 mm from the static position in jounce and rebound stops 80 mm from it in extension (150 mm
of free wheel travel), both with the Adams/Car example jounce-bumper curve (1 kN at 10 mm,
125 kN at 60 mm of stop compression).
"""

from __future__ import annotations

import math

from ridechaos.model._params import Vehicle


def _passenger_car() -> dict:
    m_b, l_f, l_r = 1200.0, 1.1, 1.5
    g = 9.81
    front_body = m_b * l_r / (l_f + l_r)
    rear_body = m_b * l_f / (l_f + l_r)
    k_f = front_body * (2 * math.pi * 1.2) ** 2
    k_r = rear_body * (2 * math.pi * 1.4) ** 2
    c_f = 2 * 0.3 * math.sqrt(k_f * front_body)
    c_r = 2 * 0.3 * math.sqrt(k_r * rear_body)
    return dict(
        m_b=m_b, J=m_b * 1.2**2, m_f=80.0, m_r=70.0, l_f=l_f, l_r=l_r,
        k_f1=420e3, k_r1=420e3, n_f1=1.0, n_r1=1.0,
        k_f2=round(k_f, 1), k_r2=round(k_r, 1), n_f2=1.0, n_r2=1.0,
        c_f1=200.0, c_r1=200.0,
        c_f2u=round(1.5 * c_f, 1), c_f2d=round(0.5 * c_f, 1),
        c_r2u=round(1.5 * c_r, 1), c_r2d=round(0.5 * c_r, 1),
        g=g, force_law="preloaded", stop_jounce=0.070, stop_rebound=0.080,
    )  # fmt: skip


VEHICLE_PRESETS = {"paper": {}, "passenger-car": _passenger_car()}
VEHICLE_PRESET_HELP = {
    "paper": "the paper's Table 2 half car, no travel limits (the default)",
    "passenger-car": "a mid-size passenger car with linear springs and tyres, bump and rebound "
                     "stops",
}


def vehicle_preset(name: str = "paper", **changes) -> Vehicle:
    """The named vehicle with ``changes`` applied (each validated)."""
    if name not in VEHICLE_PRESETS:
        raise ValueError(f"unknown vehicle {name!r}; allowed: {', '.join(VEHICLE_PRESETS)}")
    return Vehicle(**{**VEHICLE_PRESETS[name], **changes})
