"""A branch of periodic orbits: the section against the parameter (stable solid, unstable
dashed) and the multipliers' moduli, with the located bifurcations marked."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ridechaos.plot._bifurcation import CLASS_COLORS  # noqa: F401  (one palette for the package)

_MARK = {"fold": ("s", "tab:red"), "period-doubling": ("^", "tab:purple"),
         "torus": ("o", "tab:orange"), "grazing": ("x", "tab:gray")}  # fmt: skip


def plot_branch(ds, variable: str = "x_b", title: str | None = None):
    """Two panels from a branch dataset (``ridechaos continue``): ``variable`` of the section
    point against the parameter, and every multiplier's modulus with the unit circle's 1."""
    p = ds["parameter"].values
    scale = float(ds.attrs.get("parameter_display_scale", 1.0))
    x = p * scale
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    y = ds["point"].sel(variable=variable).values
    stable = ds["stable"].values.astype(bool)
    for mask, style, label in ((stable, "-", "stable"), (~stable, "--", "unstable")):
        yy = np.where(mask, y, np.nan)
        ax1.plot(x, yy * (1e3 if variable != "theta" else 1e3), style, color="k", lw=1.2,
                 label=label)  # fmt: skip
    unit = "mrad" if variable == "theta" else ("mm" if not variable.startswith("d") else "mm/s")
    ax1.set_ylabel(f"{variable} on the section [{unit}]")
    mod = np.hypot(ds["multipliers_re"].values, ds["multipliers_im"].values)
    for k in range(mod.shape[1]):
        ax2.plot(x, mod[:, k], lw=0.8, color="tab:blue" if k == 0 else "tab:gray")
    ax2.axhline(1.0, color="k", lw=0.8, ls=":")
    ax2.set_ylabel("|multiplier|")
    ax2.set_xlabel(ds.attrs.get("parameter_label", "parameter"))
    bifs = ds.attrs.get("bifurcations_json")
    if bifs:
        import json

        seen = set()
        for b in json.loads(bifs):
            marker, color = _MARK[b["kind"]]
            xb = b["parameter"] * scale
            lab = b["kind"] if b["kind"] not in seen else None
            seen.add(b["kind"])
            for ax in (ax1, ax2):
                ax.axvline(xb, color=color, lw=0.8, alpha=0.6)
            ax2.plot([xb], [1.0], marker, color=color, label=lab)
        if seen:
            ax2.legend(loc="best", fontsize=8)
    ax1.legend(loc="best", fontsize=8)
    ax1.grid(alpha=0.3)
    ax2.grid(alpha=0.3)
    fig.suptitle(title or "branch of periodic orbits")
    fig.tight_layout()
    return fig
