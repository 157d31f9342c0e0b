"""Vehicle model: parameters (Table 2), force laws, equations of motion."""

from ridechaos._lazy import lazy
from ridechaos.model._layout import N_STATE, STATE_NAMES, STATE_UNITS
from ridechaos.model._params import CHRONO_STOP_TABLE, FORCE_LAWS, ActiveForces, Vehicle
from ridechaos.model._presets import VEHICLE_PRESET_HELP, VEHICLE_PRESETS, vehicle_preset

__all__ = ["Vehicle", "ActiveForces", "FORCE_LAWS", "STATE_NAMES", "STATE_UNITS", "N_STATE",
           "CHRONO_STOP_TABLE", "VEHICLE_PRESETS", "VEHICLE_PRESET_HELP", "vehicle_preset"]

# the energy functions need numpy, the parameters not (every command's --help reads them)
__getattr__, __dir__, _names = lazy(__name__, {
    "mechanical_energy": "ridechaos.model._energy",
    "linear_matrices": "ridechaos.model._energy",
})  # fmt: skip
__all__ += _names
