"""Ride comfort (ISO 2631-1), road holding, suspension travel and speed advice."""

from ridechaos.comfort._iso2631 import (
    COMFORT_BANDS,
    WEIGHTINGS,
    comfort_band,
    msdv,
    rms,
    vdv,
    vibration_measures,
    weighted_signal,
    weighting,
)
from ridechaos.comfort._ride import AdviceLimits, advise_speeds, ride_measures, steady_state

__all__ = ["WEIGHTINGS", "COMFORT_BANDS", "weighting", "weighted_signal", "rms", "vdv", "msdv",
           "vibration_measures", "comfort_band", "AdviceLimits", "ride_measures",
           "advise_speeds", "steady_state"]  # fmt: skip
