"""Vehicle model: parameters (Table 2), force laws, equations of motion."""

from ridechaos.model._layout import N_STATE, STATE_NAMES, STATE_UNITS
from ridechaos.model._params import CHRONO_STOP_TABLE, FORCE_LAWS, ActiveForces, Vehicle
from ridechaos.model._presets import VEHICLE_PRESET_HELP, VEHICLE_PRESETS, vehicle_preset

__all__ = ["Vehicle", "ActiveForces", "FORCE_LAWS", "STATE_NAMES", "STATE_UNITS", "N_STATE",
           "CHRONO_STOP_TABLE", "VEHICLE_PRESETS", "VEHICLE_PRESET_HELP", "vehicle_preset"]

from ridechaos.model._energy import linear_matrices, mechanical_energy  # noqa: E402

__all__ += ["mechanical_energy", "linear_matrices"]
