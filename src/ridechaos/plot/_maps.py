"""Chaos maps and speed-advice figures."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from ridechaos.analysis import merge_classes  # noqa: E402
from ridechaos.plot._bifurcation import CLASS_COLORS  # noqa: E402

ORDER = ("periodic", "quasi-periodic", "chaotic", "transient", "undetermined", "diverged")


def plot_chaos_map(ds, title: str | None = None):
    """Two panels over speed x parameter: the largest exponent and the motion class."""
    speed = ds["speed_kmh"].values
    value = ds["value"].values
    unit = ds["value"].attrs.get("units", "")
    scale, unit_shown = (1e3, "mm") if unit == "m" else (1.0, unit)
    fig, ax = plt.subplots(1, 2, figsize=(13, 5), sharey=True)
    lle = ds["lle"].values
    lim = max(np.nanmax(np.abs(lle)), 1e-3)
    im = ax[0].pcolormesh(speed, value * scale, lle, cmap="RdBu_r", vmin=-lim, vmax=lim,
                          shading="nearest", rasterized=True)  # fmt: skip
    fig.colorbar(im, ax=ax[0], label="largest Lyapunov exponent [1/s]")
    classes = np.array([merge_classes(row) for row in ds["motion_class"].values])
    codes = np.vectorize(lambda c: ORDER.index(c) if c in ORDER else len(ORDER) - 1)(classes)
    cmap = ListedColormap([CLASS_COLORS[c] for c in ORDER])
    ax[1].pcolormesh(speed, value * scale, codes, cmap=cmap, vmin=-0.5, vmax=len(ORDER) - 0.5,
                     shading="nearest", rasterized=True)  # fmt: skip
    present = [c for c in ORDER if c in set(classes.ravel())]
    ax[1].legend(handles=[Patch(color=CLASS_COLORS[c], label=c) for c in present], fontsize=8,
                 loc="upper right")  # fmt: skip
    name = ds["value"].attrs.get("long_name", "parameter")
    if "loss_value" in ds:  # the continuation's stability boundary, over both panels
        bs = ds["boundary_speed_kmh"].values
        styles = {"torus": ("o", "k"), "period-doubling": ("^", "k"), "fold": ("s", "k")}
        for a in ax:
            a.plot(bs, ds["grazing_value"].values * scale, ":", color="0.25", lw=1.2,
                   label="a tyre leaves the road (grazing)")  # fmt: skip
            a.plot(bs, ds["loss_value"].values * scale, "-", color="k", lw=1.4,
                   label="period-1 orbit loses stability")  # fmt: skip
            for k, (marker, color) in styles.items():
                sel = ds["loss_kind"].values == k
                if sel.any():
                    a.plot(bs[sel], ds["loss_value"].values[sel] * scale, marker, color=color,
                           ms=3.5, label=k)  # fmt: skip
        if "curve_value" in ds:  # the same boundary traced by two-parameter continuation
            for a in ax:
                for i in range(ds.sizes["curve"]):
                    a.plot(ds["curve_speed"].values[i] * 3.6, ds["curve_value"].values[i] * scale,
                           "--", color="tab:red", lw=1.3,
                           label="boundary curve (two-parameter continuation)" if i == 0 else None)
        ax[0].legend(loc="upper left", fontsize=7)
    for a in ax:
        a.set_xlabel("speed [km/h]")
    ax[0].set_ylabel(f"{name} [{unit_shown}]")
    ax[0].set_title("largest Lyapunov exponent")
    ax[1].set_title("motion class")
    fig.suptitle(title or f"chaos map: speed x {name}")
    fig.tight_layout()
    return fig


def plot_advice(advice: dict, title: str | None = None):
    """Comfort, tyre load and the advised windows along the speed axis."""
    rows = advice["speeds"]
    v = np.array([r["speed_kmh"] for r in rows])
    ok = [r.get("status") == "ok" for r in rows]
    av = np.array([r["a_v_total"] if o else np.nan for r, o in zip(rows, ok, strict=True)])
    tl = np.array([max(r["tyre_load_peak"]) if o else np.nan for r, o in zip(rows, ok, strict=True)])
    fig, ax = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for w in advice["windows"]:
        for a in ax:
            a.axvspan(w["from_kmh"], w["to_kmh"], color="#cfe8cf", lw=0, zorder=0)
        ax[0].text(0.5 * (w["from_kmh"] + w["to_kmh"]), 0.98, f"#{w['rank']}", ha="center",
                   va="top", transform=ax[0].get_xaxis_transform(), fontsize=8)  # fmt: skip
    ax[0].semilogy(v, av, "o-", ms=3, color="C0", label="total vibration value a_v at the seat")
    for lo, label in ((0.315, "0.315"), (0.63, "0.63"), (1.0, "1.0")):
        ax[0].axhline(lo, color="grey", lw=0.7, ls="--")
        ax[0].text(v[0], lo, f" {label} m/s²", fontsize=7, va="bottom", color="grey")
    ax[0].set_ylabel("a_v [m/s²] (ISO 2631-1)")
    ax[0].legend(fontsize=8, loc="upper right")
    ax[1].plot(v, 100 * tl, "o-", ms=3, color="C1", label="peak dynamic tyre load / static load")
    ax[1].axhline(100, color="C3", lw=0.8, ls="--", label="lift-off")
    ax[1].set_ylabel("tyre load [%]")
    ax[1].set_xlabel("speed [km/h]")
    ax[1].legend(fontsize=8, loc="upper right")
    for a in ax:
        a.grid(alpha=0.25)
    fig.suptitle(title or "speed advice (green: advised windows, ranked by comfort)")
    fig.tight_layout()
    return fig
