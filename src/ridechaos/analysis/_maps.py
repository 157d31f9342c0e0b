"""Chaos maps: speed against a second parameter, exponent and class on the grid."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ridechaos.analysis._bifurcation import constant_sweep
from ridechaos.analysis._classify import Thresholds
from ridechaos.analysis._names import MAP_PARAMETERS  # noqa: F401  (re-exported)
from ridechaos.integrate import Numerics
from ridechaos.model import Vehicle
from ridechaos.road import HumpField


def chaos_map(speeds, parameter: str, values, vehicle: Vehicle = Vehicle(),
              road: HumpField = HumpField(), numerics: Numerics = Numerics(),
              thresholds: Thresholds = Thresholds(), progress=None) -> xr.Dataset:  # fmt: skip
    """Largest exponent and motion class over ``speeds`` (m/s) x ``values`` of ``parameter``.

    Each value of the parameter is one batched sweep over all speeds (speeds run in parallel in
    the kernel). A value that makes the model invalid (e.g. a ramp longer than half the hump)
    raises before any work.

    Returns
    -------
    xarray.Dataset
        ``lle``, ``lle_uncertainty``, ``section_drift`` (value, speed), ``motion_class``
        (value, speed); coordinates ``value``, ``speed``, ``speed_kmh``.
    """
    if parameter not in MAP_PARAMETERS:
        raise ValueError(f"parameter must be one of {', '.join(MAP_PARAMETERS)}, got {parameter!r}")
    owner, field, unit = MAP_PARAMETERS[parameter]
    values = np.atleast_1d(np.asarray(values, dtype=float))
    models = []
    for x in values:  # build (and so validate) every model first
        if owner == "road":
            models.append((vehicle, road.replace(**{field: float(x)})))
        else:
            models.append((vehicle.replace(**{field: float(x)}), road))
    rows = []
    for i, (veh, rd) in enumerate(models):
        ds = constant_sweep(speeds, veh, rd, numerics, thresholds=thresholds)
        rows.append(ds[["lle", "lle_uncertainty", "section_drift", "motion_class", "period"]])
        if progress:
            progress(i + 1, len(models))
    out = xr.concat(rows, dim="value")
    out = out.assign_coords(value=("value", values, {"units": unit, "long_name": parameter}))
    out.attrs.update(rows[0].attrs if hasattr(rows[0], "attrs") else {})
    out.attrs["map_parameter"] = parameter
    return out
