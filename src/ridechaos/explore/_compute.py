"""What the explorer's views show, as plain arrays (no Panel, no Bokeh)."""

from __future__ import annotations

import numpy as np

from ridechaos.model import STATE_NAMES
from ridechaos.units import kmh_to_ms


def one_speed(speed_kmh: float, vehicle, road, numerics, samples_per_period: int = 32) -> dict:
    """The four panels' data at one speed: the stroboscopic section (the same numbers as
    ``ridechaos simulate --json``), the steady part of the time history, its power spectrum with
    the excitation frequency and harmonics, and the motion class with its evidence."""
    from ridechaos.analysis import classify_sweep, harmonics, power_spectrum
    from ridechaos.comfort import ride_measures
    from ridechaos.integrate import simulate_history, strobe_sweep

    v = kmh_to_ms(float(speed_kmh))
    ds = strobe_sweep([v], vehicle, road, numerics, lyapunov=True)
    cls = classify_sweep(ds, vehicle, road)
    sec = ds["section"].values[0]
    n0 = int(ds["first_period"].values[0])
    period = road.period / v
    n = numerics.steps_per_period
    dec = decimation(n, samples_per_period)
    spp = n // dec  # samples per period actually recorded (at least samples_per_period)
    ok = int(ds["status"].values[0]) == 0
    comfort = {"status": "diverged"}
    t = np.zeros(0)
    y = np.zeros((0, 8))
    spectra = {}
    fs = spp / period
    if ok:
        # the steady part only: from the first recorded section state, on the road moved on by
        # n0 periods (the same phase of the endless field), for the recorded periods
        from ridechaos.integrate import Numerics

        steady = Numerics(steps_per_period=n, transient=0.0, periods=numerics.periods)
        hist = simulate_history(v, vehicle, road.replace(start=road.start + n0 * road.period),
                                steady, y0=sec[0], decimate=dec)  # fmt: skip
        t = hist["time"].values + n0 * period
        y = hist["state"].values
        fs = 1.0 / float(np.median(np.diff(t)))
        keep = (numerics.periods - 1) * spp
        if hist.attrs["status"] != "ok":
            comfort = {"status": "diverged"}
        elif keep < 2 * spp:
            comfort = {"status": "not computed: comfort needs at least 3 recorded periods"}
        else:
            sl = slice(t.size - 1 - keep, t.size - 1)
            comfort = ride_measures(v, vehicle, road, numerics, steady=(
                t[sl], y[sl], hist["position"].values[sl], "ok"))  # fmt: skip
        for i, name in enumerate(STATE_NAMES):
            if np.all(np.isfinite(y[:, i])) and y.shape[0] > 16:
                spectra[name] = power_spectrum(y[:, i], fs)
    f0 = v / road.period
    return {
        "speed_kmh": float(speed_kmh), "section": ds["section"].values[0],
        "status": "ok" if int(ds["status"].values[0]) == 0 else "diverged",
        "t": t, "y": y, "spectra": spectra, "f0": f0, "comfort": comfort,
        "harmonics": harmonics(f0, fs / 2), "class": str(cls["motion_class"].values[0]),
        "lle": float(cls["lle"].values[0]), "period_s": road.period / v,
        "samples_per_period": spp,
    }  # fmt: skip


def decimation(steps_per_period: int, samples_per_period: int = 32) -> int:
    """Keep every ``d``-th step of the history: the largest ``d`` that divides
    ``steps_per_period`` and leaves at least ``samples_per_period`` samples per period (so the
    samples fall on the same phases every period; 1 when no such ``d`` > 1 exists)."""
    n = int(steps_per_period)
    return max(d for d in range(1, max(1, n // samples_per_period) + 1) if n % d == 0)


def window(from_kmh: float, to_kmh: float, n: int, vehicle, road, numerics, progress=None,
           var: int = 0) -> dict:
    """A bifurcation window: ``n`` speeds from ``from_kmh`` to ``to_kmh``, each classified, with
    the section of variable ``var`` (the diagram's points) and the largest exponent."""
    from ridechaos.analysis import constant_sweep

    kmh = np.linspace(from_kmh, to_kmh, int(n))
    # small chunks: between two the kernel lets go of the interpreter, so a live view waits
    # at most one chunk (about 0.2 s) while a window computes
    ds = constant_sweep(kmh_to_ms(kmh), vehicle, road, numerics, progress=progress,
                        chunk=32)  # fmt: skip
    sec = ds["section"].values
    xs = np.repeat(kmh, sec.shape[1])
    return {"kmh": kmh, "x": xs, "y": sec[:, :, var].ravel(), "section": sec,
            "classes": [str(c) for c in ds["motion_class"].values],
            "lle": ds["lle"].values}  # fmt: skip


def multipliers(speed_kmh: float, vehicle, road, numerics) -> dict | None:
    """The period-1 orbit's Floquet multipliers at one speed (None where the orbit tools do not
    apply: bump stops, or no converged orbit)."""
    from ridechaos.analysis import halfcar_orbit

    try:
        orb = halfcar_orbit(kmh_to_ms(float(speed_kmh)), vehicle, road, numerics)
    except (ValueError, RuntimeError):
        return None
    mu = np.asarray(orb.multipliers)
    return {"re": mu.real, "im": mu.imag, "max_modulus": float(np.max(np.abs(mu))),
            "stable": bool(np.max(np.abs(mu)) < 1)}  # fmt: skip


def comfort(speed_kmh: float, vehicle, road, numerics) -> dict:
    from ridechaos.comfort import ride_measures

    return ride_measures(kmh_to_ms(float(speed_kmh)), vehicle, road, numerics)



# a Poincaré axis spans at least this many section tolerances of the classifier: points that
# the classifier takes for one point (closer than its tolerance) fill at most 1/20 of the axis
MIN_SPAN_TOLERANCES = 20.0


def section_tolerance(var: int, vehicle, road, f0: float) -> float:
    """The classifier's section tolerance in state variable ``var`` (its unit): ``tol`` times
    the hump height (pitch: per wheelbase), a rate times the excitation's ``2 pi f0``."""
    from ridechaos.analysis import Thresholds
    from ridechaos.analysis._classify import section_scales

    scale = section_scales(road.h, vehicle.wheelbase)[var // 2]
    return Thresholds().tol * scale * (2 * np.pi * f0 if var % 2 else 1.0)


def poincare_axis(values, tolerance: float) -> dict:
    """One axis of the Poincaré map on a scale that shows a fixed point as one point.

    Returns ``offset`` (subtracted from every value; 0 when the values are not bunched far from
    zero), ``values`` (after the offset), ``spread`` (max - min, the unit of the values),
    ``range`` (the axis ends after the offset: at least ``MIN_SPAN_TOLERANCES * tolerance``
    wide, centred on the points) and ``one_point`` (the spread is below ``tolerance``).
    """
    x = np.asarray(values, dtype=float)
    fin = x[np.isfinite(x)]
    if fin.size == 0:
        return {"offset": 0.0, "values": x, "spread": float("nan"), "range": (-1.0, 1.0),
                "one_point": False}  # fmt: skip
    lo, hi = float(fin.min()), float(fin.max())
    spread, centre = hi - lo, 0.5 * (lo + hi)
    span = max(1.1 * spread, MIN_SPAN_TOLERANCES * tolerance)
    offset = 0.0
    if abs(centre) > 0 and spread < 0.01 * abs(centre):
        # the offset to a round number, a tenth of the span's order: a short label
        dec = int(np.ceil(-np.log10(span))) + 1
        offset = round(centre, dec)
    c = centre - offset
    return {"offset": offset, "values": x - offset, "spread": spread,
            "range": (c - span / 2, c + span / 2), "one_point": spread < tolerance}  # fmt: skip


def poincare_view(section, i: int, j: int, vehicle, road, f0: float) -> dict:
    """The Poincaré map of variables ``i`` (x) and ``j`` (y) of ``section`` (shape
    ``(periods, 8)``): both axes from :func:`poincare_axis` with the classifier's tolerances,
    their labels with units, and a line stating the spreads."""
    from ridechaos.model import STATE_NAMES, STATE_UNITS

    sec = np.asarray(section, dtype=float)
    out, notes = {}, []
    for ax, k in (("x", i), ("y", j)):
        a = poincare_axis(sec[:, k], section_tolerance(k, vehicle, road, f0))
        name, unit = STATE_NAMES[k], STATE_UNITS[k]
        a["label"] = f"{name} − {a['offset']:g} [{unit}]" if a["offset"] else f"{name} [{unit}]"
        notes.append(f"{name} {a['spread']:.2g} {unit}")
        out[ax] = a
    note = "spread " + ", ".join(notes)
    if out["x"]["one_point"] and out["y"]["one_point"]:
        note += " (within the classifier's section tolerance: one point)"
    out["note"] = note
    return out
