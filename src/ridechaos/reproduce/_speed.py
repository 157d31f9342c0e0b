"""One constant speed, analysed: the evidence for its class, and the four-panel figures."""

from __future__ import annotations

import json
from pathlib import Path

from ridechaos.analysis import constant_sweep, halfcar_spectrum, zero_one_test
from ridechaos.io import jsonable, section_json
from ridechaos.model import STATE_NAMES
from ridechaos.model._layout import DISPLACEMENT_NAMES as FOUR  # noqa: F401  (re-exported)
from ridechaos.units import kmh_to_ms


def analyze_speed(vehicle, road, numerics, speed_kmh: float) -> dict:
    """The JSON-able evidence and class of one speed."""
    v = kmh_to_ms(speed_kmh)
    ds = constant_sweep([v], vehicle, road, numerics)
    sec = ds["section"].values[0]
    cls = str(ds["motion_class"].values[0])
    spectrum, _ = halfcar_spectrum(v, vehicle, road, numerics)
    k01 = zero_one_test(sec[:, 0]) if sec.shape[0] >= 100 and cls != "diverged" else None
    extended = None
    if cls in ("chaotic", "undetermined", "quasi-periodic") and road.n_humps is None:
        # a finite-time exponent of 300 periods can be far from the long-run one: the record
        # grows fourfold until the uncertainty is a tenth of the exponent, or the cap
        from ridechaos.analysis._lyapunov import extended_exponents

        e = extended_exponents([v], vehicle, road, numerics)
        extended = {"lle": jsonable(e["lle"][0]), "uncertainty": jsonable(e["uncertainty"][0]),
                    "periods": int(e["periods"][0]), "converged": bool(e["converged"][0]),
                    "stopped_by": "uncertainty below a tenth of |lle|" if e["converged"][0]
                    else "the cap on the record's length"}  # fmt: skip
    return {
        "speed_kmh": speed_kmh,
        "class": cls,
        "period": int(ds["period"].values[0]) if cls.startswith("period-") else None,
        "reason": str(ds["reason"].values[0]),
        "lle": jsonable(ds["lle"].values[0]),
        "lle_uncertainty": jsonable(ds["lle_uncertainty"].values[0]),
        "section_drift": jsonable(ds["section_drift"].values[0]),
        "closed_curve_score": jsonable(ds["closed_curve_score"].values[0]),
        "spectrum": [jsonable(x) for x in spectrum],
        "zero_one_K": None if k01 is None else jsonable(k01),
        "lle_extended": extended,
        "status": "ok" if int(ds["status"].values[0]) == 0 else "diverged",
        "first_period": int(ds["first_period"].values[0]),
        "section": section_json(sec, STATE_NAMES),
        "thresholds": json.loads(ds.attrs["thresholds"]),
        "configuration": json.loads(ds.attrs["configuration"]),
    }


def write_four_panels(vehicle, road, numerics, speed_kmh, variables, folder: Path,
                      figure_label=None, section=None, history=None,
                      stem: str | None = None):  # fmt: skip
    """Four-panel figures of one constant speed for each of ``variables``; returns paths."""
    from ridechaos.integrate import simulate_history, strobe_sweep
    from ridechaos.plot import plot_four_panel, save_figure

    v = kmh_to_ms(speed_kmh)
    if history is None:
        history = simulate_history(v, vehicle, road, numerics,
                                   decimate=max(1, numerics.steps_per_period // 32))  # fmt: skip
    if section is None:
        section = strobe_sweep([v], vehicle, road, numerics)["section"].values[0]
    paths = []
    for var in variables:
        head = f"{var} at {speed_kmh:.2f} km/h (constant speed)"
        if figure_label:
            head = f"{figure_label}: {head}"
        fig = plot_four_panel(history, section, var, v / road.period, title=head)
        name = (stem or "four_panel") + f"_{var}_{speed_kmh:.2f}kmh".replace(".", "p")
        paths += save_figure(fig, folder / name, formats=("png", "svg"))
    return paths
