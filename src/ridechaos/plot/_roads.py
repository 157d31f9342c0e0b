"""Figures for roads and for passes over them."""

from __future__ import annotations

import numpy as np


def plot_road(road, effective=None, title: str | None = None):
    """The profile ``z(s)`` (mm against m), and the effective road a tyre feels if given; for a
    long rough road, a zoom on its first 20 m below."""
    import matplotlib.pyplot as plt

    long = road.length > 60
    fig, axes = plt.subplots(2 if long else 1, 1, figsize=(9, 5.2 if long else 3.4),
                             squeeze=False, constrained_layout=True)  # fmt: skip
    views = [(None, axes[0, 0])] + ([((road.s[0], road.s[0] + 20.0), axes[1, 0])] if long else [])
    for window, ax in views:
        ax.plot(road.s, 1e3 * road.z, lw=0.9, color="0.25", label="road")
        if effective is not None:
            ax.plot(effective.s, 1e3 * effective.z, lw=1.1, color="tab:red",
                    label="effective (enveloped)")  # fmt: skip
        if window is not None:
            ax.set_xlim(*window)
            ax.set_title("first 20 m", fontsize=9)
        ax.set_xlabel("road coordinate s [m]")
        ax.set_ylabel("height z [mm]")
        ax.grid(alpha=0.3)
    if effective is not None:
        axes[0, 0].legend(fontsize=8, loc="upper right")
    axes[0, 0].set_title(title or road.name)
    return fig


def plot_ride(rows, road, title: str | None = None):
    """Comfort and road holding against speed for passes over one road."""
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r.get("status") == "ok"]
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.4), constrained_layout=True)
    v = np.array([r["speed_kmh"] for r in ok])
    if ok:
        ax = axes[0, 0]
        ax.plot(v, [r["a_w_seat"] for r in ok], "o-", label="a_w seat (Wk)")
        ax.plot(v, [r["mtvv_seat"] for r in ok], "s-", label="MTVV (1 s)")
        ax.plot(v, [r["a_v_total"] for r in ok], "^-", label="a_v total (with pitch)")
        ax.set_ylabel("[m/s^2]")
        ax.set_title("ISO 2631-1 comfort at the seat")
        ax.legend(fontsize=8)
        ax = axes[0, 1]
        ax.plot(v, [r["vdv_seat"] for r in ok], "o-", color="tab:purple")
        ax.set_ylabel("VDV [m/s^1.75]")
        ax.set_title("vibration dose value")
        ax = axes[1, 0]
        ax.plot(v, [r["min_load_ratio_front"] for r in ok], "o-", label="front")
        ax.plot(v, [r["min_load_ratio_rear"] for r in ok], "s-", label="rear")
        ax.axhline(0.0, color="tab:red", lw=0.8)
        ax.set_ylabel("min F_z / F_static")
        ax.set_title("road holding (0: the tyre leaves the road)")
        ax.legend(fontsize=8)
        ax = axes[1, 1]
        ax.plot(v, [r["peak_body_acceleration_g"] for r in ok], "o-", color="tab:green",
                label="peak body acceleration [g]")  # fmt: skip
        ax.plot(v, [r["dlc_front"] for r in ok], "s--", label="dynamic load coefficient, front")
        ax.plot(v, [r["dlc_rear"] for r in ok], "^--", label="dynamic load coefficient, rear")
        ax.set_title("peak acceleration and load variation")
        ax.legend(fontsize=8)
    for ax in axes.ravel():
        ax.set_xlabel("speed [km/h]")
        ax.grid(alpha=0.3)
    bad = [r["speed_kmh"] for r in rows if r.get("status") != "ok"]
    sub = f"; left the physical range at {', '.join(f'{b:g}' for b in bad)} km/h" if bad else ""
    fig.suptitle((title or f"passes over {road.name}") + sub, fontsize=10)
    return fig


def plot_plan(plan: dict, road, title: str | None = None):
    """Road, planned speed with its limit, body acceleration and tyre load along the road."""
    import matplotlib.pyplot as plt

    from ridechaos.units import ms_to_kmh

    fig, axes = plt.subplots(4, 1, figsize=(10, 8.6), sharex=True, constrained_layout=True)
    ax = axes[0]
    ax.plot(road.s, 1e3 * road.z, color="0.3", lw=0.9)
    ax.set_ylabel("road [mm]")
    ax = axes[1]
    ax.plot(plan["s"], ms_to_kmh(plan["v"]), color="tab:blue", label="planned (smoothed)")
    ax.plot(plan["boundaries_m"], plan["boundary_speed_kmh"], ".", ms=3, color="tab:cyan",
            label="grid optimum")  # fmt: skip
    ax.axhline(plan["limits"]["v_max_kmh"], color="tab:red", lw=0.8, ls="--", label="limit")
    ax.set_ylabel("speed [km/h]")
    ax.legend(fontsize=8, loc="lower left")
    trace = plan.get("trace")
    lim = plan["limits"]
    if trace is not None:
        ax = axes[2]
        ax.plot(trace["s"], trace["a_body"] / 9.81, lw=0.7, color="tab:green")
        for sgn in (1, -1):
            ax.axhline(sgn * lim["peak_accel_g"], color="tab:red", lw=0.8, ls="--")
        ax.set_ylabel("body accel. [g]")
        ax = axes[3]
        ax.plot(trace["s"], trace["load_ratio"][:, 0], lw=0.7, label="front")
        ax.plot(trace["s"], trace["load_ratio"][:, 1], lw=0.7, label="rear")
        ax.axhline(lim["min_load_ratio"], color="tab:red", lw=0.8, ls="--")
        ax.set_ylabel("F_z / F_static")
        ax.legend(fontsize=8, loc="lower left")
    axes[-1].set_xlabel("front axle position s [m]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fin = plan.get("final", {})
    sub = (f"; {fin['time_s']:.1f} s, a_w {fin['a_w_seat']:.2f} m/s^2, VDV "
           f"{fin['vdv_seat']:.2f}" if fin.get("status") == "ok" else "")  # fmt: skip
    axes[0].set_title((title or f"speed plan over {road.name}") + sub, fontsize=10)
    return fig
