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
    dec = n // samples_per_period if n % samples_per_period == 0 else 1
    ok = int(ds["status"].values[0]) == 0
    comfort = {"status": "diverged"}
    t = np.zeros(0)
    y = np.zeros((0, 8))
    spectra = {}
    fs = samples_per_period / period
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
        keep = (numerics.periods - 1) * samples_per_period
        if hist.attrs["status"] == "ok" and keep >= 2 * samples_per_period and dec > 1:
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
    }  # fmt: skip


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
    sec = ds["section"].values[:, :, var]
    xs = np.repeat(kmh, sec.shape[1])
    return {"kmh": kmh, "x": xs, "y": sec.ravel(), "classes": [str(c) for c in
            ds["motion_class"].values], "lle": ds["lle"].values}  # fmt: skip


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


def config_toml(vehicle, road, numerics) -> str:
    """The configuration in effect as a TOML file the CLI accepts (``--config``)."""
    import math

    lines = ["# ridechaos configuration from the explorer: ridechaos simulate --config FILE",
             "[vehicle]"]  # fmt: skip
    for k, v in vehicle.to_dict().items():
        if k == "stop_table" or v is None:
            continue
        if isinstance(v, str):
            lines.append(f'{k} = "{v}"')
        elif isinstance(v, float) and not math.isinf(v):
            lines.append(f"{k} = {v!r}")
    lines.append("[road]")
    d = road.to_dict()
    for k in ("h", "S1", "S2", "a", "start"):
        if k in d and d[k] is not None:
            lines.append(f"{k} = {float(d[k])!r}")
    lines.append("[numerics]")
    for k, v in numerics.to_dict().items():
        lines.append(f"{k} = {v!r}")
    return "\n".join(lines) + "\n"
