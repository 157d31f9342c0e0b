"""The integrator's public functions: they validate, pack, call a kernel, and wrap the result.

All speeds here are SI (m/s); km/h lives at the edges (:mod:`ridechaos.units`).
"""

from __future__ import annotations

import contextlib
import json
import math
from typing import TYPE_CHECKING

import numpy as np

from ridechaos._version import __version__
from ridechaos.integrate._numerics import Numerics, Status
from ridechaos.integrate._path import integrate_one, pass_kernel
from ridechaos.integrate._strobe import W, strobe_kernel
from ridechaos.model import STATE_NAMES, STATE_UNITS, ActiveForces, Vehicle
from ridechaos.model._layout import POW_FAST
from ridechaos.road import HumpField
from ridechaos.speed import ConstantSpeed, SpeedProfile
from ridechaos.units import ms_to_kmh

if TYPE_CHECKING:
    import xarray as xr


@contextlib.contextmanager
def threads_for(n_tasks: int):
    """Run a parallel kernel on at most ``n_tasks`` threads: waking the pool for a single block
    of work costs far more than the work (measured: 8 ms against 0.35 ms for one orbit)."""
    import numba

    threads = numba.get_num_threads()
    if 0 < n_tasks < threads:
        numba.set_num_threads(n_tasks)
    try:
        yield
    finally:
        numba.set_num_threads(threads)


def configuration(vehicle, road, numerics, active=None, **extra) -> dict:
    """Everything needed to redo a run, as a JSON-able dict."""
    cfg = {
        "vehicle": vehicle.to_dict(),
        "road": road.to_dict(),
        "numerics": numerics.to_dict(),
        "active": None if active is None else active.to_dict(),
        "ridechaos_version": __version__,
    }
    cfg.update(extra)
    return cfg


def _attrs(cfg: dict, kind: str) -> dict:
    return {
        "title": f"ridechaos {kind}",
        "kind": kind,
        "ridechaos_version": __version__,
        "force_law": cfg["vehicle"]["force_law"],
        "configuration": json.dumps(cfg, sort_keys=True),
    }


def _check_y0(y0, m: int) -> np.ndarray:
    if y0 is None:
        return np.zeros((m, 8))
    arr = np.asarray(y0, dtype=float)
    if arr.shape == (8,):
        arr = np.broadcast_to(arr, (m, 8))
    if arr.shape != (m, 8):
        raise ValueError(f"initial state must have shape (8,) or ({m}, 8), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("initial state must be finite")
    # always a fresh, writable, C-ordered copy: a read-only input would make Numba compile
    # the kernels a second time for read-only arrays
    return np.array(arr, dtype=float, order="C", copy=True)


def _pack_vehicles(vehicles, m, active):
    if isinstance(vehicles, Vehicle):
        vehicles = [vehicles] * m
    vehicles = list(vehicles)
    if len(vehicles) != m:
        raise ValueError(f"need one vehicle or {m} vehicles, got {len(vehicles)}")
    fast = all(v.pow_code() == POW_FAST for v in vehicles)
    p = np.ascontiguousarray(np.stack([v.pack(active) for v in vehicles]))
    act = (active is not None and bool(np.any(active.gains))) or any(v.has_stops for v in vehicles)
    return p, fast, act


# A run is refused before it starts when it would take more RK4 steps than this (all
# trajectories together; the paper's full classified sweep is 5e9) or keep more time-history
# samples than fit in a few GiB: a typo such as a speed of 1e9 km/h must not run for days.
MAX_STEPS = 1e11
MAX_SPEED = 1000.0 / 3.6  # m/s: 1000 km/h, beyond any road vehicle
MAX_HISTORY_SAMPLES = 5e7  # 8 states x 8 bytes each: 3.2 GB


def check_work(steps: float, periods: float, steps_per_period: int, what: str) -> None:
    """Raise ``ValueError`` (one line: how much work, which options reduce it) when ``steps``
    RK4 steps exceed :data:`MAX_STEPS`."""
    if not steps <= MAX_STEPS:  # also catches inf and NaN
        raise ValueError(
            f"{what} would take {steps:.3g} RK4 steps (the bound is {MAX_STEPS:.0e}): "
            f"{periods:.3g} excitation periods x {steps_per_period} steps; lower the speed, "
            "--transient, --periods or --steps-per-period"
        )


def check_sweep_work(speeds, road: HumpField, numerics: Numerics, lyapunov: bool = True,
                     what: str | None = None) -> None:  # fmt: skip
    """Refuse (``ValueError``) a constant-speed sweep over ``speeds`` (m/s) whose RK4 steps,
    all speeds together, exceed :data:`MAX_STEPS`; call it before the first chunk runs. With
    ``lyapunov`` the tangent rides the same steps (about 1.4x their cost), so the count is the
    same; it doubled while the exponent took a shadow trajectory."""
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    n_periods = float(np.sum(np.ceil(numerics.transient * v / road.period))) + v.size * numerics.periods
    check_work(n_periods * numerics.steps_per_period, n_periods, numerics.steps_per_period,
               what or f"this sweep of {v.size} speed(s)")  # fmt: skip


# Norm of a state variation (the sweep's Lyapunov tangent, the spectrum's shadow separations):
# 1 mm, 1 mrad, 1 cm/s, 10 mrad/s count alike.
SHADOW_SCALE = np.array([1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2])
SHADOW_D0 = 1e-6  # the spectrum's shadows start this far away in that norm: 1 nm in position


def run_strobe(speeds, vehicles=Vehicle(), road=HumpField(), numerics=Numerics(), y0=None,
               active: ActiveForces | None = None, lyapunov: bool = False):  # fmt: skip
    """Low-level batched constant-speed run; one trajectory per (speed, vehicle) pair.

    Parameters
    ----------
    speeds : array_like, shape (M,)
        Speeds in m/s, > 0.
    vehicles : Vehicle or sequence of M Vehicles
        One shared parameter set, or one per trajectory (same force law).

    Returns
    -------
    section : ndarray, shape (M, periods, 8)
        ``y(nT)`` for ``n = n0 .. n0 + periods - 1`` (NaN after a divergence).
    final : ndarray, shape (M, 8)
        The state at the last sample (the start for a continuation).
    status : ndarray of int8, shape (M,)
        :class:`Status` codes.
    n0 : ndarray of int64, shape (M,)
        ``ceil(transient / T)`` per trajectory.
    stretch : ndarray, shape (M, periods)
        With ``lyapunov``: log growth of the Lyapunov tangent over the period ending at each
        sample (sum / time = largest Lyapunov exponent); NaN otherwise.
    """
    return run_strobe_windows(speeds, vehicles, road, numerics, (numerics.transient,), y0,
                              active, lyapunov)[0]  # fmt: skip


def _strobe_args(v, vehicles, road, numerics, runs, y0, active, lyapunov) -> tuple:
    """``(args, outputs)``: the constant-speed kernel's arguments for speeds ``v`` (m/s,
    checked) and the windows ``runs``, and among them ``(n0, section, final, status,
    stretch)``, the first recorded periods and the allocated outputs."""
    m = v.size
    p, fast, act = _pack_vehicles(vehicles, m, active)
    wheelbase = p[:, 4] + p[:, 5]
    if np.ptp(wheelbase) != 0:
        raise ValueError("all vehicles of one constant-speed batch must share the wheelbase")
    y = _check_y0(y0, m)
    lp = road.period
    n0 = np.array([[r.first_period(lp / vi) for r in runs] for vi in v], dtype=np.int64)
    tab = road.strobe_table(numerics.steps_per_period, float(wheelbase[0]))
    nh = -1 if road.n_humps is None else int(road.n_humps)
    k = len(runs)
    section = np.full((k, m, numerics.periods, 8), np.nan)
    final = np.full((k, m, 8), np.nan)
    status = np.zeros((k, m), dtype=np.int8)
    stretch = np.full((k, m, numerics.periods), np.nan)
    args = (y, v, p, fast, act, tab["frac"], tab["zf"], tab["sf"], tab["zr"], tab["sr"],
            tab["foff"], tab["roff"], tab["ds"], nh, n0, numerics.periods, bool(lyapunov),
            SHADOW_SCALE, section, final, status, stretch,
            None if fast and not act else True)  # fmt: skip
    return args, (n0, section, final, status, stretch)


def compile_strobe_kernel(vehicle=Vehicle(), road=HumpField(), numerics=Numerics(),
                          active=None, lyapunov=True) -> None:  # fmt: skip
    """Compile (or load) the constant-speed kernel for this model's path (common or general)
    without running it: a caller can do it in a thread while another kernel runs."""
    import numba

    v = np.array([10.0])  # any speed: only the types matter
    args, _ = _strobe_args(v, vehicle, road, numerics, [numerics], None, active, lyapunov)
    strobe_kernel.compile(tuple(numba.typeof(a) for a in args))


def run_strobe_windows(speeds, vehicles=Vehicle(), road=HumpField(), numerics=Numerics(),
                       transients=(60.0,), y0=None, active: ActiveForces | None = None,
                       lyapunov: bool = False) -> list:  # fmt: skip
    """:func:`run_strobe` for several transients at once: one run per trajectory, to the end of
    the longest, recording ``numerics.periods`` samples after each transient on the way.

    Returns one tuple per transient, each exactly what ``run_strobe`` returns with
    ``numerics.replace(transient=t)`` (the same steps and tangent renormalisations; the runs
    share their common start). The work is that of the longest transient alone.
    """
    v = np.array(np.atleast_1d(np.asarray(speeds, dtype=float)), order="C", copy=True)
    if v.ndim != 1 or v.size == 0:
        raise ValueError("speeds must be a non-empty 1-D array")
    if not (np.all(np.isfinite(v)) and np.all(v > 0) and np.all(v <= MAX_SPEED)):
        bad = v[~(np.isfinite(v) & (v > 0) & (v <= MAX_SPEED))][0]
        raise ValueError(f"speeds must be > 0 and at most {MAX_SPEED:.1f} m/s (1000 km/h), got "
                         f"{bad:g} m/s ({ms_to_kmh(bad):g} km/h)")  # fmt: skip
    runs = [numerics.replace(transient=float(t)) for t in transients]
    if not runs:
        raise ValueError("need at least one transient")
    longest = max(runs, key=lambda r: r.transient)
    check_sweep_work(v, road, longest, lyapunov, f"this run of {v.size} speed(s)")
    args, (n0, section, final, status, stretch) = _strobe_args(v, vehicles, road, numerics, runs,
                                                               y0, active, lyapunov)  # fmt: skip
    with threads_for(-(-v.size // W)):
        strobe_kernel(*args)
    return [(section[w], final[w], status[w], np.ascontiguousarray(n0[:, w]), stretch[w])
            for w in range(len(runs))]  # fmt: skip


def strobe_sweep(speeds, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                 numerics: Numerics = Numerics(), y0=None,
                 active: ActiveForces | None = None,
                 lyapunov: bool = False) -> xr.Dataset:  # fmt: skip
    """Stroboscopic (Poincaré) sections at constant speeds, each speed independently.

    Every speed starts from ``y0`` (default: static equilibrium, all zeros) with the front
    axle at ``road.start``, runs ``numerics.transient`` seconds and records
    ``numerics.periods`` samples at ``t = nT``, ``n = ceil(transient/T), ...``.

    Parameters
    ----------
    speeds : array_like, shape (M,)
        Speeds in m/s.
    y0 : array_like, shape (8,) or (M, 8), optional
        Initial states (e.g. the final states of a previous sweep for a continuation).
    lyapunov : bool
        Also carry a Lyapunov tangent per speed (the variational equations of the RK4 map)
        and return ``log_stretch`` (speed, sample), the log growth of its length over each
        recorded period (about 1.4x the work).

    Returns
    -------
    xarray.Dataset
        ``section`` (speed, sample, variable), ``final_state`` (speed, variable), ``status``
        (speed), ``first_period`` (speed), ``section_time`` (speed, sample); coordinates
        ``speed`` (m/s), ``speed_kmh``, ``sample``, ``variable``; attributes with the whole
        configuration and the package version.
    """
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    out = run_strobe(v, vehicle, road, numerics, y0, active, lyapunov)
    return strobe_dataset(v, out, vehicle, road, numerics, active, lyapunov)


def section_times(speeds, n0, road: HumpField, numerics: Numerics) -> np.ndarray:
    """The times ``n T`` (s) of the recorded samples, (speed, sample), from ``run_strobe``'s
    ``n0``."""
    period = road.period / np.atleast_1d(np.asarray(speeds, dtype=float))
    return (n0[:, None] + np.arange(numerics.periods)[None, :]) * period[:, None]


def strobe_dataset(speeds, out, vehicle: Vehicle, road: HumpField, numerics: Numerics,
                   active: ActiveForces | None = None, lyapunov: bool = False) -> xr.Dataset:
    """The dataset of :func:`strobe_sweep` from the arrays ``out`` that :func:`run_strobe`
    returned for the same arguments."""
    import xarray as xr

    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    section, final, status, n0, stretch = out
    times = section_times(v, n0, road, numerics)
    cfg = configuration(vehicle, road, numerics, active, lyapunov=bool(lyapunov))
    extra = {}
    if lyapunov:
        extra["log_stretch"] = (("speed", "sample"), stretch,
                                {"long_name": "log growth of the Lyapunov tangent per period",
                                 "method": "tangent of the discrete RK4 map, renormalised to "
                                           "unit length every period"})  # fmt: skip
    return xr.Dataset(
        {
            **extra,
            "section": (("speed", "sample", "variable"), section,
                        {"long_name": "stroboscopic section y(nT)"}),
            "final_state": (("speed", "variable"), final),
            "status": ("speed", status, {"flag_values": "0 ok, 1 diverged"}),
            "first_period": ("speed", n0, {"long_name": "n0 = ceil(transient / T)"}),
            "section_time": (("speed", "sample"), times, {"units": "s"}),
        },
        coords={
            "speed": ("speed", v, {"units": "m/s"}),
            "speed_kmh": ("speed", ms_to_kmh(v), {"units": "km/h"}),
            "sample": np.arange(numerics.periods),
            "variable": list(STATE_NAMES),
            "unit": ("variable", list(STATE_UNITS)),
        },
        attrs=_attrs(cfg, "constant-speed sections"),
    )


def _profile_arrays(profile: SpeedProfile):
    xb, cv, cs = profile.kernel_arrays()
    if profile.v_min <= 0:
        raise ValueError("a speed profile must stay > 0 m/s")
    if profile.v_max > MAX_SPEED:
        raise ValueError(f"a speed profile must stay at or below {MAX_SPEED:.1f} m/s (1000 km/h), "
                         f"got {profile.v_max:g} m/s")  # fmt: skip
    return xb, cv, cs


def _pass_step(profile, road, numerics):
    if road.period is None:  # a road profile: one step per knot spacing, at most 1 ms
        return min(1e-3, road.spacing / profile.v_max)
    return road.period / (profile.v_max * numerics.steps_per_period)


def _max_sections(profile, road):
    if road.period is None:  # a road profile has no hump starts
        return 1
    travel = float(profile.position(profile.duration))
    n = math.floor((road.start + travel) / road.period) - math.floor(road.start / road.period) + 2
    if road.n_humps is not None:
        n = min(n, road.n_humps + 1)
    return max(n, 1)


def _pass_args(profile, vehicle, road, numerics, y0=None, active=None) -> tuple:
    """``pass_kernel``'s arguments for a pass (inputs, the output arrays, the flag)."""
    xb, cv, cs = _profile_arrays(profile)
    p, fast, act = _pack_vehicles(vehicle, 1, active)
    y = _check_y0(y0, 1)
    dt = _pass_step(profile, road, numerics)
    check_work(profile.duration / dt, profile.duration / dt / numerics.steps_per_period,
               numerics.steps_per_period, "this pass")  # fmt: skip
    k = _max_sections(profile, road)
    sec_t = np.full((1, k), np.nan)
    sec_v = np.full((1, k), np.nan)
    sec_y = np.full((1, k, 8), np.nan)
    n_sec = np.zeros(1, dtype=np.int64)
    final = np.full((1, 8), np.nan)
    status = np.zeros(1, dtype=np.int8)
    tol = 1e-9 * road.period / numerics.steps_per_period
    return (y, p, fast, act, road.pack(), vehicle.wheelbase, float(road.start), xb, cv, cs,
            profile.duration, dt, tol, sec_t, sec_v, sec_y, n_sec, final, status, 0)


def compile_pass_kernel(profile, vehicle=Vehicle(), road=HumpField(), numerics=Numerics(),
                        active=None) -> None:  # fmt: skip
    """Compile (or load) the pass kernel for these arguments' types without running it."""
    import numba

    args = _pass_args(profile, vehicle, road, numerics, None, active)
    pass_kernel.compile(tuple(numba.typeof(a) for a in args))


def simulate_pass(profile: SpeedProfile, vehicle: Vehicle = Vehicle(),
                  road: HumpField = HumpField(), numerics: Numerics = Numerics(), y0=None,
                  active: ActiveForces | None = None) -> xr.Dataset:  # fmt: skip
    """A variable-speed pass with the section taken each time the front axle reaches a hump.

    The step is ``dt = L_p / (v_max N)``; steps are split at the road's corners (see
    :mod:`ridechaos.integrate._path`). No transient is discarded: the pass is the experiment.

    Returns
    -------
    xarray.Dataset
        ``section`` (sample, variable), ``section_time`` and ``section_speed`` (m/s) and
        ``section_speed_kmh`` (sample), ``final_state`` (variable); attribute ``status``.
    """
    args = _pass_args(profile, vehicle, road, numerics, y0, active)
    with threads_for(1):
        pass_kernel(*args)
    dt = args[11]
    sec_t, sec_v, sec_y, n_sec, final, status = args[13:19]
    n = int(n_sec[0])
    cfg = configuration(vehicle, road, numerics, active, profile=profile.to_dict())
    attrs = _attrs(cfg, "variable-speed pass")
    attrs["status"] = Status(int(status[0])).name.lower()
    attrs["time_step"] = dt
    import xarray as xr

    return xr.Dataset(
        {
            "section": (("sample", "variable"), sec_y[0, :n]),
            "section_time": ("sample", sec_t[0, :n], {"units": "s"}),
            "section_speed": ("sample", sec_v[0, :n], {"units": "m/s"}),
            "section_speed_kmh": ("sample", ms_to_kmh(sec_v[0, :n]), {"units": "km/h"}),
            "final_state": ("variable", final[0]),
        },
        coords={"sample": np.arange(n), "variable": list(STATE_NAMES),
                "unit": ("variable", list(STATE_UNITS))},  # fmt: skip
        attrs=attrs,
    )


def constant_profile(speed: float, road: HumpField, numerics: Numerics) -> ConstantSpeed:
    """The constant-speed profile that covers the transient and the recorded periods."""
    period = road.period / speed
    n_last = numerics.first_period(period) + numerics.periods - 1
    return ConstantSpeed(speed, duration_s=max(n_last, 1) * period)


def simulate_history(profile: SpeedProfile | float, vehicle: Vehicle = Vehicle(),
                     road: HumpField = HumpField(), numerics: Numerics = Numerics(), y0=None,
                     active: ActiveForces | None = None, decimate: int = 1,
                     duration: float | None = None) -> xr.Dataset:  # fmt: skip
    """One run with its time history, for plots and checks.

    Parameters
    ----------
    profile : SpeedProfile or float
        A profile, or a constant speed in m/s (then the run covers the transient and the
        recorded periods of ``numerics``, with ``dt = T / steps_per_period``).
    decimate : int
        Keep every ``decimate``-th step (>= 1).
    duration : float, optional
        Stop after this many seconds instead of at the profile's end.

    Returns
    -------
    xarray.Dataset
        ``state`` (time, variable), ``position`` and ``speed`` (time), and the hump-start
        section ``section`` (sample, variable) with ``section_time``; attribute ``status``.
    """
    if not (isinstance(decimate, int) and decimate >= 1):
        raise ValueError(f"decimate must be a whole number >= 1, got {decimate!r}")
    if isinstance(profile, int | float):
        if not (math.isfinite(profile) and 0 < profile <= MAX_SPEED):
            raise ValueError(f"speed must be > 0 and at most {MAX_SPEED:.1f} m/s (1000 km/h), "
                             f"got {profile!r}")  # fmt: skip
        dt = road.period / (profile * numerics.steps_per_period)
        profile = constant_profile(float(profile), road, numerics)
    else:
        dt = _pass_step(profile, road, numerics)
    xb, cv, cs = _profile_arrays(profile)
    t_end = profile.duration if duration is None else min(float(duration), profile.duration)
    p, fast, act = _pack_vehicles(vehicle, 1, active)
    y = _check_y0(y0, 1)[0]
    if not math.isfinite(t_end / dt):
        raise ValueError(f"a time history of {t_end:g} s in steps of {dt:g} s is not finite")
    check_work(t_end / dt, t_end / dt / numerics.steps_per_period, numerics.steps_per_period,
               "this time history")  # fmt: skip
    n_steps = math.ceil(t_end / dt - 1e-9)
    n_hist = n_steps // decimate + 1
    if n_hist > MAX_HISTORY_SAMPLES:
        raise ValueError(f"this time history would keep {n_hist:.3g} samples (the bound is "
                         f"{MAX_HISTORY_SAMPLES:.0e}); keep every n-th step with --decimate, or "
                         "lower the speed, --transient or --periods")  # fmt: skip
    ht = np.full(n_hist, np.nan)
    hs = np.full(n_hist, np.nan)
    hv = np.full(n_hist, np.nan)
    hy = np.full((n_hist, 8), np.nan)
    k = _max_sections(profile, road)
    st_, sv_, sy_ = np.full(k, np.nan), np.full(k, np.nan), np.full((k, 8), np.nan)
    final = np.full(8, np.nan)
    tol = 1e-9 * (road.spacing if road.period is None else road.period / numerics.steps_per_period)
    status, nh, ns = integrate_one(y, p.T.copy(), fast, act, road.pack(), vehicle.wheelbase,
                                   float(road.start), xb, cv, cs, t_end, dt, tol, decimate,
                                   ht, hs, hv, hy, st_, sv_, sy_, final)  # fmt: skip
    cfg = configuration(vehicle, road, numerics, active, profile=profile.to_dict(),
                        decimate=decimate)  # fmt: skip
    attrs = _attrs(cfg, "time history")
    attrs["status"] = Status(int(status)).name.lower()
    attrs["time_step"] = dt
    import xarray as xr

    return xr.Dataset(
        {
            "state": (("time", "variable"), hy[:nh]),
            "position": ("time", hs[:nh], {"units": "m"}),
            "speed": ("time", hv[:nh], {"units": "m/s"}),
            "section": (("sample", "variable"), sy_[:ns]),
            "section_time": ("sample", st_[:ns], {"units": "s"}),
            "final_state": ("variable", final),
        },
        coords={"time": ("time", ht[:nh], {"units": "s"}), "sample": np.arange(ns),
                "variable": list(STATE_NAMES), "unit": ("variable", list(STATE_UNITS))},
        attrs=attrs,
    )
