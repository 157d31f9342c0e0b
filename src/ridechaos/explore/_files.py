"""The explorer's downloads as text: a TOML file that reproduces the view, CSV files whose
``#`` header carries that configuration. Plain numbers only (``repr`` of Python floats)."""

from __future__ import annotations

import math

from ridechaos.model import STATE_NAMES

# the [explore] table's keys and the fields they set
EXPLORE_KEYS = {"speed": "speed", "from": "from", "to": "to", "speeds": "speeds",
                "variable": "var"}  # fmt: skip


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, int):
        return str(v)
    v = float(v)
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def config_toml(values: dict, vehicle, road, numerics, overrides: dict | None = None) -> str:
    """The view as a TOML file ``ridechaos explore --config FILE`` opens again: ``[vehicle]``
    (preset, force law, the parameters that differ from the preset), ``[road]``,
    ``[numerics]`` and ``[explore]`` (speed, window, variable) from the checked field
    ``values``; ``vehicle``, ``road``, ``numerics`` are the objects built from them."""
    lines = [
        "# ridechaos explorer view: `ridechaos explore --config FILE` opens this view again.",
        "# [vehicle], [road], [numerics] are what `ridechaos simulate --config FILE --speed "
        "SPEED` reads;",
        "# [explore] holds the view (speed in km/h, window, variable): delete it for the other "
        "commands.",
        "[vehicle]",
        f"preset = {_toml_value(values['vehicle'])}",
        f"force_law = {_toml_value(vehicle.force_law)}",
    ]  # fmt: skip
    for k, v in sorted((overrides or {}).items()):
        lines.append(f"{k} = {_toml_value(v)}")
    lines.append("[road]")
    lines += [f"{k} = {_toml_value(getattr(road, k))}" for k in ("h", "S1", "S2")]
    if values.get("a"):
        lines.append(f"a = {_toml_value(road.a)}")
    lines.append("[numerics]")
    lines += [f"{k} = {_toml_value(v)}" for k, v in numerics.to_dict().items()]
    lines.append("[explore]")
    for key, field in EXPLORE_KEYS.items():
        if values.get(field) is not None:
            lines.append(f"{key} = {_toml_value(values[field])}")
    return "\n".join(lines) + "\n"


def _header(title: str, facts: list[str], toml: str) -> str:
    out = [f"# {title}"] + [f"# {f}" for f in facts]
    out.append("# the configuration (the lines below without '# ' are a file for "
               "`ridechaos explore --config`):")  # fmt: skip
    out += ["# " + line if line else "#" for line in toml.splitlines()]
    return "\n".join(out) + "\n"


def section_csv(d: dict, toml: str) -> str:
    """The stroboscopic section of one speed (``d`` from :func:`_compute.one_speed`): one row a
    period, the state in SI units (``docs/model.md``), the motion class in every row."""
    facts = [f"speed_kmh = {float(d['speed_kmh'])!r}", f"motion_class = {d['class']}",
             f"lle_per_s = {float(d['lle'])!r}", f"status = {d['status']}",
             f"excitation_hz = {float(d['f0'])!r}",
             "columns: period index n, y(nT) per state variable (m, m/s, rad, rad/s), class"]
    rows = [",".join(["n", *STATE_NAMES, "motion_class"])]
    for n, y in enumerate(d["section"]):
        rows.append(",".join([str(n), *(repr(float(v)) for v in y), d["class"]]))
    return _header("ridechaos explorer: stroboscopic section y(nT)", facts, toml) + "\n".join(
        rows) + "\n"


def window_csv(res: dict, toml: str) -> str:
    """A bifurcation window's speeds (km/h), motion class and largest exponent (1/s), one
    row a speed (``res`` from :func:`_compute.window`)."""
    kmh = res["kmh"]
    facts = [f"window_kmh = {float(kmh[0])!r} to {float(kmh[-1])!r}, {len(kmh)} speeds",
             "columns: speed (km/h), motion class, largest Lyapunov exponent (1/s)"]
    rows = ["speed_kmh,motion_class,lle_per_s"]
    for x, c, y in zip(kmh, res["classes"], res["lle"], strict=True):
        rows.append(f"{float(x)!r},{c},{float(y)!r}")
    return _header("ridechaos explorer: bifurcation window", facts, toml) + "\n".join(rows) + "\n"
