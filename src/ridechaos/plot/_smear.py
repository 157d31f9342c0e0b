"""The smear a fixed time step gives a period-1 section when it does not divide the period."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np


def plot_sampling_smear(speed_kmh, widths: dict, diagram: tuple, tol: float,
                        title: str | None = None):  # fmt: skip
    """Left: the widest arc of the four displacements' sections (in the classifier's scales)
    against speed for each step (``widths``: dt [s] -> array), with the classifier's tolerance.
    Right: the front wheel's bifurcation diagram the largest step gives (``diagram``: speeds
    [km/h], x_f samples [m])."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    for dt, w in widths.items():
        a.semilogy(speed_kmh, w, lw=1.2, label=f"dt = {dt * 1e3:g} ms")
    a.axhline(tol, color="k", ls=":", lw=1, label=f"section tolerance ({tol:g} h)")
    a.set_xlabel("speed [km/h]")
    a.set_ylabel("widest section arc [hump heights]")
    a.legend(fontsize=8)
    a.grid(alpha=0.3, which="both")
    v, x = diagram
    b.plot(v, np.asarray(x) * 1e3, ",", color="k", alpha=0.6, rasterized=True)
    b.set_xlabel("speed [km/h]")
    b.set_ylabel("x_f on the section [mm]")
    b.set_title(f"section taken at the nearest step, dt = {max(widths) * 1e3:g} ms")
    fig.suptitle(title or "a fixed step that does not divide T smears a period-1 section")
    fig.tight_layout()
    return fig
