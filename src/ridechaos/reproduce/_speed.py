"""One constant speed, analysed: the evidence for its class, and the four-panel figures."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ridechaos.analysis import halfcar_spectrum, zero_one_test
from ridechaos.io import jsonable, section_json
from ridechaos.model import STATE_NAMES
from ridechaos.model._layout import DISPLACEMENT_NAMES as FOUR  # noqa: F401  (re-exported)
from ridechaos.units import kmh_to_ms


def analyze_speed(vehicle, road, numerics, speed_kmh: float) -> dict:
    """The JSON-able evidence and class of one speed (the classifier of ``constant_sweep`` on
    its arrays: no dataset is made, so no xarray is imported).

    ``lle`` and ``lle_uncertainty`` (1/s) are the best estimate computed: the extended record's
    (``lle_extended``) where the short one was extended, else the short record's; ``lle_periods``
    says over how many periods. ``class`` and ``reason`` are the classifier's rules read with that
    estimate. ``lle_short`` keeps the ``numerics.periods`` record's exponent, uncertainty, class
    and reason as evidence.
    """
    from ridechaos.analysis._bifurcation import classify_arrays, thresholds_json
    from ridechaos.analysis._classify import Thresholds
    from ridechaos.integrate import configuration, run_strobe

    v = kmh_to_ms(speed_kmh)
    section, _, status, n0, stretch = run_strobe([v], vehicle, road, numerics, lyapunov=True)
    thresholds = Thresholds()
    c = classify_arrays([v], stretch, section, status, vehicle, road, thresholds)
    sec = section[0]
    cls = str(c["motion_class"][0])
    spectrum, _ = halfcar_spectrum(v, vehicle, road, numerics)
    k01 = zero_one_test(sec[:, 0]) if sec.shape[0] >= 100 and cls != "diverged" else None
    extended, record = None, int(numerics.periods)
    short = {"lle": jsonable(c["lle"][0]), "uncertainty": jsonable(c["lle_uncertainty"][0]),
             "periods": int(numerics.periods), "class": cls, "reason": str(c["reason"][0])}
    if cls in ("chaotic", "undetermined", "quasi-periodic") and road.n_humps is None:
        # a finite-time exponent of 300 periods can be far from the long-run one: the record
        # grows fourfold until the uncertainty is a tenth of the exponent, or the cap
        from ridechaos.analysis._lyapunov import extended_exponents

        e = extended_exponents([v], vehicle, road, numerics)
        extended = {"lle": jsonable(e["lle"][0]), "uncertainty": jsonable(e["uncertainty"][0]),
                    "periods": int(e["periods"][0]), "converged": bool(e["converged"][0]),
                    "stopped_by": "uncertainty below a tenth of |lle|" if e["converged"][0]
                    else "the cap on the record's length"}  # fmt: skip
        if np.isfinite(e["lle"][0]) and np.isfinite(e["uncertainty"][0]):
            # the longer record's exponent is the better one: the class and its reason are
            # the same rules read with it, the short record's stays beside it as evidence
            c = classify_arrays([v], stretch, section, status, vehicle, road, thresholds,
                                exponents=(e["lle"][:1], e["uncertainty"][:1]))  # fmt: skip
            cls, record = str(c["motion_class"][0]), extended["periods"]
    cfg = configuration(vehicle, road, numerics, None, lyapunov=True, sweep_mode="independent")
    return {
        "speed_kmh": speed_kmh,
        "class": cls,
        "period": int(c["period"][0]) if cls.startswith("period-") else None,
        "reason": str(c["reason"][0]),
        "lle": jsonable(c["lle"][0]),
        "lle_uncertainty": jsonable(c["lle_uncertainty"][0]),
        "lle_periods": record,
        "lle_short": short,
        "section_drift": jsonable(c["section_drift"][0]),
        "closed_curve_score": jsonable(c["closed_curve_score"][0]),
        "spectrum": [jsonable(x) for x in spectrum],
        "zero_one_K": None if k01 is None else jsonable(k01),
        "lle_extended": extended,
        "status": "ok" if int(status[0]) == 0 else "diverged",
        "first_period": int(n0[0]),
        "section": section_json(sec, STATE_NAMES),
        "thresholds": json.loads(thresholds_json(thresholds, c["lle_floor"])),
        "configuration": json.loads(json.dumps(cfg, sort_keys=True)),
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
