"""What the stacks would drive over a road with known bumps, and how the car takes it.

``stack_profile`` builds the speed history each stack's rule gives: Autoware's speed bump module
(the speed from its height line, held from ``slow_start_margin`` before the bump to
``slow_end_margin`` after it) or Apollo's (``speed_bump_speed_limit`` from 1 m before to 1 m after
every bump), cruising at the lane's limit elsewhere, the zones joined by the fastest jerk-limited
(S-curve) transitions the stack's longitudinal limits allow. ``compare_stacks`` drives those
histories and ridechaos's own plan with the same car, one continuous simulation each
(``ridechaos.plan.drive``), and adds the ISO 2631-1 motion sickness dose, fore-aft and vertical.

The zones are laid on the half car's axles (it has no overhangs): a zone begins where the front
axle is ``margin_before`` short of the bump and ends where the rear axle is ``margin_after`` past
it. That is Autoware's rule (it offsets its ``base_link`` by the distance to the vehicle's front
at the start and to its rear at the end) with overhangs of zero. Apollo looks its limit up at its
path points (the vehicle's reference point); laying it on the axles as Autoware does is the
reading most favourable to Apollo.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridechaos.units import kmh_to_ms, ms_to_kmh


@dataclass(frozen=True)
class StackLimits:
    """A longitudinal envelope: largest acceleration and deceleration (m/s^2, both > 0), largest
    rising and falling jerk (m/s^3, both > 0)."""

    accel: float
    decel: float
    jerk_up: float
    jerk_down: float

    def __post_init__(self):
        for name in ("accel", "decel", "jerk_up", "jerk_down"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")


@dataclass(frozen=True)
class Stack:
    """A stack's bump rule: its zone margins (m), its normal limits and, where it has them, the
    hard limits its smoother falls back on when the normal ones cannot reach a zone's speed."""

    name: str
    margin_before: float
    margin_after: float
    normal: StackLimits
    hard: StackLimits | None = None


# Autoware: speed_bump.param.yaml (slow_start_margin, slow_end_margin 1.0 m) and the velocity
# smoother's normal limits (max_acc 1.0, min_acc -1.0, max_jerk 1.0, min_jerk -1.0) and hard
# limits (limit.min_acc -2.5, limit.max_jerk 1.5, limit.min_jerk -1.5; limit.max_acc 1.0)
AUTOWARE = Stack("autoware", 1.0, 1.0, StackLimits(1.0, 1.0, 1.0, 1.0),
                 StackLimits(1.0, 2.5, 1.5, 1.5))  # fmt: skip
# Apollo: reference_line_info.cc adds speed_bump_speed_limit from start_s - 1.0 to end_s + 1.0
# of every speed bump overlap; planning_gflags.cc: longitudinal_acceleration_lower_bound -6.0,
# _upper_bound 4.0 (m/s^2), longitudinal_jerk_lower_bound -4.0, _upper_bound 2.0 (m/s^3). These
# are the bounds of Apollo's speed optimiser, not a comfort target: its cost weighs acceleration
# and jerk, so it usually stays inside them; the profile here is the latest braking they permit.
APOLLO = Stack("apollo", 1.0, 1.0, StackLimits(4.0, 6.0, 2.0, 4.0))
STACKS = {"autoware": AUTOWARE, "apollo": APOLLO}


@dataclass(frozen=True)
class KnownBump:
    """A bump where a map says it is: its start along the road (m, front-axle coordinate of the
    profile), its length and height (m)."""

    start: float
    length: float
    height: float


def road_bumps(road) -> list[KnownBump]:
    """The bumps of a road profile: each run of knots off the base level, from the last knot at
    the base level before it to the first one after it (exact for a road of linear pieces)."""
    s, z = np.asarray(road.s), np.asarray(road.z)
    base = z[0]
    off = np.abs(z - base) > 1e-12
    out, k = [], 0
    while k < s.size:
        if not off[k]:
            k += 1
            continue
        j = k
        while j + 1 < s.size and off[j + 1]:
            j += 1
        a, b = s[max(k - 1, 0)], s[min(j + 1, s.size - 1)]
        out.append(KnownBump(float(a), float(b - a), float(np.max(np.abs(z[k:j + 1] - base)))))
        k = j + 1
    return out


def stack_speed(stack: str, height_m: float, autoware=None) -> float:
    """The zone speed (m/s) a stack gives a bump of ``height_m``."""
    from ridechaos.av._apollo import APOLLO_SPEED_BUMP_LIMIT
    from ridechaos.av._autoware import AutowareParams, autoware_speed

    if stack == "autoware":
        return float(kmh_to_ms(autoware_speed(height_m, autoware or AutowareParams())))
    if stack == "apollo":
        return APOLLO_SPEED_BUMP_LIMIT
    raise ValueError(f"stack must be one of {', '.join(STACKS)}, got {stack!r}")


# -- exact kinematics of constant-jerk phases -------------------------------------------------


def _advance(s, v, a, dur, j):
    return (s + v * dur + a * dur**2 / 2 + j * dur**3 / 6, v + a * dur + j * dur**2 / 2,
            a + j * dur)  # fmt: skip


def _scurve(v0: float, v1: float, lim: StackLimits) -> list[tuple[float, float]]:
    """The fastest change of speed from ``v0`` to ``v1`` (m/s) from and to zero acceleration
    within ``lim``: phases ``(duration, jerk)``, jerk rising to the peak acceleration, held, and
    falling to zero (a triangle when the change is too small to reach the limit)."""
    dv = v1 - v0
    if dv == 0.0:
        return []
    if dv > 0:
        big, j1, j2, sign = lim.accel, lim.jerk_up, lim.jerk_down, 1.0
    else:
        big, j1, j2, sign = lim.decel, lim.jerk_down, lim.jerk_up, -1.0
    half = 0.5 * (1.0 / j1 + 1.0 / j2)
    dv = abs(dv)
    if dv >= big * big * half:
        peak, hold = big, (dv - big * big * half) / big
    else:
        peak, hold = math.sqrt(dv / half), 0.0
    return [(peak / j1, sign * j1), (hold, 0.0), (peak / j2, -sign * j2)]


def _distance(v0: float, phases) -> float:
    s, v, a = 0.0, v0, 0.0
    for dur, j in phases:
        s, v, a = _advance(s, v, a, dur, j)
    return s


def _join(v0: float, v1: float, gap: float, vcap: float, lim: StackLimits):
    """From ``v0`` to ``v1`` over exactly ``gap`` m, as fast as ``lim`` allows with the speed at
    most ``vcap``: up to a peak, cruise there, down (the latest braking). None when even the
    direct change needs more than ``gap``."""
    lo = max(v0, v1)

    def need(vp):
        return _distance(v0, _scurve(v0, vp, lim)) + _distance(vp, _scurve(vp, v1, lim))

    if need(lo) > gap + 1e-9:
        return None
    if need(vcap) <= gap:
        vp = vcap
    else:
        hi = vcap
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if need(mid) <= gap:
                lo = mid
            else:
                hi = mid
            if hi - lo < 1e-13:
                break
        vp = lo
    rest = max(0.0, gap - need(vp))
    return _scurve(v0, vp, lim) + [(rest / vp if vp > 0 else 0.0, 0.0)] + _scurve(vp, v1, lim)


def stack_plan(road_or_bumps, stack: str = "autoware", cruise_kmh: float = 50.0,
               v_start_kmh: float | None = None, wheelbase: float | None = None,
               distance: float | None = None, dt: float = 0.01, autoware=None) -> dict:  # fmt: skip
    """The speed history a stack's bump rule gives, with its exact phases.

    Parameters
    ----------
    road_or_bumps : RoadProfile or sequence of KnownBump
        A road (its bumps from :func:`road_bumps`, positions from the road's start, and the
        distance driven: the road's length plus the wheelbase, as the planner drives it), or
        the bumps (any objects with ``start``, ``length``, ``height`` in m, positions from the
        profile's start); then ``distance`` (m) is required.
    stack : ``"autoware"`` or ``"apollo"``
    cruise_kmh : float
        The lane's limit, driven everywhere outside the zones (km/h).
    v_start_kmh : float, optional
        The speed at the start (default ``cruise_kmh``), at zero acceleration.
    wheelbase : float, optional
        m (default: the default vehicle's); the zones end where the rear axle is past the bump.
    dt : float
        Sample interval of the returned history (s); the last sample is at the exact end.
    autoware : AutowareParams, optional
        Autoware's height line (default: Autoware's own).

    Returns
    -------
    dict: ``t``, ``s``, ``v``, ``a``, ``jerk`` (arrays, shape (n,): s, m, m/s, m/s^2, m/s^3,
    evaluated exactly from the phases), ``phases`` (``(duration, jerk)`` from the start),
    ``zones`` (per zone ``{start, end, speed}``, front-axle positions in m, m/s, zones that
    overlap merged at the lower speed), ``limits_used`` (per transition into a zone: ``normal``
    or ``hard``), ``distance``, ``duration``.

    Raises
    ------
    ValueError
        When a zone cannot be reached at its speed within the stack's limits (hard ones where
        it has them), or for bad input.
    """
    from ridechaos.model import Vehicle

    if stack not in STACKS:
        raise ValueError(f"stack must be one of {', '.join(STACKS)}, got {stack!r}")
    st = STACKS[stack]
    wb = Vehicle().wheelbase if wheelbase is None else float(wheelbase)
    if hasattr(road_or_bumps, "s") and hasattr(road_or_bumps, "z"):
        road = road_or_bumps
        bumps = [KnownBump(b.start - road.start, b.length, b.height) for b in road_bumps(road)]
        total = road.end - road.start + wb
    else:
        bumps = list(road_or_bumps)
        if distance is None:
            raise ValueError("with bumps given as a list, distance (m) is required")
        total = float(distance)
    vc = float(kmh_to_ms(cruise_kmh))
    v0 = vc if v_start_kmh is None else float(kmh_to_ms(v_start_kmh))
    if not (math.isfinite(vc) and vc > 0):
        raise ValueError(f"cruise_kmh must be a finite number > 0, got {cruise_kmh!r}")
    if not (math.isfinite(v0) and 0 < v0 <= vc + 1e-12):
        raise ValueError(f"v_start_kmh must be > 0 and at most cruise_kmh, got {v_start_kmh!r}")
    if not (math.isfinite(total) and total > 0):
        raise ValueError(f"the distance must be a finite number > 0 m, got {total!r}")
    zones = []
    for b in sorted(bumps, key=lambda b: b.start):
        z0 = b.start - st.margin_before
        z1 = b.start + b.length + st.margin_after + wb
        vz = min(vc, stack_speed(stack, b.height, autoware))
        if zones and z0 <= zones[-1][1]:
            p0, p1, pv = zones[-1]
            zones[-1] = (p0, max(p1, z1), min(pv, vz))
        else:
            zones.append((z0, z1, vz))
    if zones and zones[0][0] < 0:
        raise ValueError(f"the first bump's zone begins {-zones[0][0]:.2f} m before the start; "
                         "start further before it")  # fmt: skip
    phases, used = [], []
    s_at, v_at = 0.0, v0
    for z0, z1, vz in zones:
        gap = z0 - s_at
        part = _join(v_at, vz, gap, vc, st.normal)
        how = "normal"
        if part is None and st.hard is not None:
            part, how = _join(v_at, vz, gap, vc, st.hard), "hard"
        if part is None:
            raise ValueError(f"{stack} cannot reach {ms_to_kmh(vz):.1f} km/h within "
                             f"{gap:.1f} m before the zone at {z0:.1f} m from "
                             f"{ms_to_kmh(v_at):.1f} km/h within its limits")  # fmt: skip
        used.append(how)
        phases += part + [((z1 - z0) / vz, 0.0)]
        s_at, v_at = z1, vz
    phases += _scurve(v_at, vc, st.normal) + [(math.inf, 0.0)]
    # the end: the time at which the front axle has driven the whole distance
    s, v, a, t0 = 0.0, v0, 0.0, 0.0
    kept = []
    for dur, j in phases:
        if dur <= 0:
            continue
        s1, _, _ = _advance(s, v, a, dur, j) if math.isfinite(dur) else (math.inf, 0, 0)
        if s1 >= total:
            lo, hi = 0.0, dur if math.isfinite(dur) else (total - s) / v + 1.0
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if _advance(s, v, a, mid, j)[0] < total:
                    lo = mid
                else:
                    hi = mid
            kept.append((hi, j))
            t0 += hi
            break
        kept.append((dur, j))
        s, v, a = _advance(s, v, a, dur, j)
        t0 += dur
    duration = t0
    t = np.arange(0.0, duration, dt)
    if duration - t[-1] < 0.5 * dt and t.size > 1:
        t = t[:-1]
    t = np.append(t, duration)
    ts, ss, vs, as_, js = sample_phases(kept, v0, t)
    return {"t": ts, "s": ss, "v": vs, "a": as_, "jerk": js, "phases": kept,
            "zones": [{"start": z0, "end": z1, "speed": vz} for z0, z1, vz in zones],
            "limits_used": used, "distance": float(total), "duration": float(duration),
            "stack": stack}  # fmt: skip


def sample_phases(phases, v0: float, t):
    """``(t, s, v, a, jerk)`` at times ``t`` (s) of constant-jerk ``phases`` started at speed
    ``v0`` with zero acceleration; exact (each phase's polynomial)."""
    t = np.asarray(t, dtype=float)
    starts, st = [], (0.0, v0, 0.0)
    tb = [0.0]
    for dur, j in phases:
        starts.append((*st, j))
        st = _advance(*st, dur, j)
        tb.append(tb[-1] + dur)
    tb = np.array(tb)
    k = np.clip(np.searchsorted(tb, t, side="right") - 1, 0, len(phases) - 1)
    p = np.array(starts)[k]
    tau = t - tb[k]
    s0, v, a, j = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    return (t, s0 + v * tau + a * tau**2 / 2 + j * tau**3 / 6, v + a * tau + j * tau**2 / 2,
            a + j * tau, j)  # fmt: skip


def stack_profile(road_or_bumps, stack: str = "autoware", cruise_kmh: float = 50.0,
                  v_start_kmh: float | None = None, **kw):
    """``(t, v)``: the speed history (s, m/s) of :func:`stack_plan` (same arguments)."""
    p = stack_plan(road_or_bumps, stack, cruise_kmh, v_start_kmh, **kw)
    return p["t"], p["v"]


# -- the comparison ---------------------------------------------------------------------------


def fore_aft_seat(a_x, theta, g: float = 9.81):
    """The fore-aft specific force an accelerometer fixed to the body measures (m/s^2): the
    vehicle's longitudinal acceleration ``a_x`` seen in the body frame tilted by the pitch
    ``theta`` (rad, positive nose down) together with gravity's share along that axis:
    ``a_x cos(theta) - g sin(theta)``. The half car's seat has no height above the pitch centre,
    so the rotational term (height times pitch acceleration) is not included."""
    return np.asarray(a_x) * np.cos(theta) - g * np.sin(theta)


def sickness_doses(road, vehicle, t, v, seat_offset: float = 0.4) -> dict:
    """ISO 2631-1 motion sickness doses of one continuous pass of the speed history ``(t, v)``
    (s, m/s) over ``road``: ``msdv_x`` (fore-aft, :func:`fore_aft_seat` from the history's
    dv/dt and the body's pitch), ``msdv_z`` (the seat's vertical acceleration, as the comfort
    measures take it) and ``msdv`` (their root sum of squares; the standard defines the vertical
    dose only, the combination is this module's), all m/s^1.5, ``Wf`` weighted, the record
    zero-padded (:func:`ridechaos.comfort._iso2631.msdv`)."""
    from ridechaos.comfort._iso2631 import msdv
    from ridechaos.comfort._road import pass_signals
    from ridechaos.integrate import Numerics, simulate_history
    from ridechaos.speed import SpeedTable

    v = np.asarray(v, dtype=float)
    prof = SpeedTable(t=tuple(t), v=tuple(np.maximum(v, 0.05)))
    dt = min(1e-3, road.spacing / float(np.max(v)))
    dec = max(1, int(round(0.002 / dt)))
    hist = simulate_history(prof, vehicle, road, Numerics(), decimate=dec)
    if hist.attrs["status"] != "ok":
        return {"status": hist.attrs["status"]}
    th = hist["time"].values
    y = hist["state"].values
    sig = pass_signals(y, hist["position"].values, hist["speed"].values, vehicle, road,
                       seat_offset)  # fmt: skip
    fs = 1.0 / float(np.median(np.diff(th)))
    a_x = np.gradient(hist["speed"].values, th)
    x = msdv(fore_aft_seat(a_x, y[:, 2], vehicle.g), fs, pad=True)
    z = msdv(sig["a_seat"], fs, pad=True)
    return {"status": "ok", "msdv_x": x, "msdv_z": z, "msdv": math.hypot(x, z)}


def _row(name, t, v, fin, dose, mtvv_limit):
    row = {"strategy": name, "status": fin["status"], "time_s": fin["time_s"],
           "min_speed_kmh": float(ms_to_kmh(np.min(v)))}  # fmt: skip
    if fin["status"] != "ok":
        row["reason"] = fin.get("reason", "")
        return row
    acc = np.gradient(v, t)
    row.update({
        "a_w": fin["a_w_seat"], "vdv": fin["vdv_seat"], "mtvv": fin["mtvv_seat"],
        "peak_g": fin["peak_body_acceleration_g"], "min_load_ratio": fin["min_load_ratio"],
        "stop_contact_s": fin["stop_contact_s_front"] + fin["stop_contact_s_rear"],
        "max_accel": float(np.max(acc)), "max_decel": float(-np.min(acc)),
        "msdv_x": dose.get("msdv_x"), "msdv_z": dose.get("msdv_z"), "msdv": dose.get("msdv"),
        "broken": [k for k, ok in fin["checks"].items() if not ok]
                  + (["mtvv"] if fin["mtvv_seat"] > mtvv_limit else []),
    })  # fmt: skip
    return row


def compare_stacks(road, vehicle, bumps=None, cruise_kmh: float = 50.0,
                   v_start_kmh: float | None = None, plan_limits=None, autoware=None,
                   mtvv_limit: float | None = None) -> list[dict]:  # fmt: skip
    """ridechaos's plan against Autoware's and Apollo's bump rules over ``road``, the same car.

    Parameters
    ----------
    road : RoadProfile
    vehicle : Vehicle
    bumps : sequence of KnownBump, optional
        Where the map says the bumps are, ``start`` in road coordinates (default:
        :func:`road_bumps` of the road).
    cruise_kmh : float
        The lane's limit (km/h): the stacks cruise at it; the plan's ``v_max_kmh`` by default.
    v_start_kmh : float, optional
        Every strategy's speed at the start (default ``cruise_kmh``).
    plan_limits : PlanLimits, optional
        The planner's limits (default ``PlanLimits(v_max_kmh=cruise_kmh)``); every row's
        constraints are checked against them (``drive``'s checks). Where no plan on the grid
        meets them, the plan's row says so (``status`` "no admissible plan", ``reason``).
    mtvv_limit : float, optional
        The MTVV at the seat (m/s^2) above which a row is also marked ``mtvv`` in ``broken``
        (default the crossing speeds' :data:`ridechaos.av.MTVV_LIMIT`, 0.8).

    Returns
    -------
    list of dict, one per strategy (``ridechaos plan``, ``autoware``, ``apollo``):
    ``strategy``, ``status``, ``time_s``, ``min_speed_kmh``, ``a_w``, ``vdv``, ``mtvv``,
    ``peak_g``, ``min_load_ratio``, ``stop_contact_s``, ``max_accel``, ``max_decel`` (m/s^2,
    the history's), ``msdv_x``, ``msdv_z``, ``msdv`` (:func:`sickness_doses`), ``broken`` (the
    names of ``drive``'s checks that fail, and ``mtvv``), and ``t``, ``v`` (the history).
    """
    from ridechaos.av._bumps import MTVV_LIMIT
    from ridechaos.plan import NoAdmissiblePlan, PlanLimits, drive, plan_speed

    limits = PlanLimits(v_max_kmh=cruise_kmh) if plan_limits is None else plan_limits
    mt = MTVV_LIMIT if mtvv_limit is None else mtvv_limit
    v0 = cruise_kmh if v_start_kmh is None else v_start_kmh
    rows = []
    histories = []
    try:
        plan = plan_speed(road, vehicle, limits, v_start_kmh=v0)
        histories.append(("ridechaos plan", plan["t"], plan["v"]))
    except NoAdmissiblePlan as e:
        rows.append({"strategy": "ridechaos plan", "status": "no admissible plan",
                     "reason": str(e)})  # fmt: skip
    for stack in STACKS:
        if bumps is None:
            p = stack_plan(road, stack, cruise_kmh, v0, wheelbase=vehicle.wheelbase,
                           autoware=autoware)  # fmt: skip
        else:
            p = stack_plan([KnownBump(b.start - road.start, b.length, b.height) for b in bumps],
                           stack, cruise_kmh, v0, wheelbase=vehicle.wheelbase,
                           distance=road.end - road.start + vehicle.wheelbase,
                           autoware=autoware)  # fmt: skip
        histories.append((stack, p["t"], p["v"]))
    for name, t, v in histories:
        fin, _ = drive(road, vehicle, t, v, limits)
        dose = sickness_doses(road, vehicle, t, v) if fin["status"] == "ok" else {}
        row = _row(name, t, v, fin, dose, mt)
        row["t"], row["v"] = t, v
        rows.append(row)
    return rows
