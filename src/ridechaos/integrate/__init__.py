"""Integrators: batched constant-speed RK4 with stroboscopic sections, variable-speed passes,
time histories, and the DOP853 reference.

``Numerics`` and ``Status`` are plain dataclasses; the kernels (and Numba) load on first use of
the other names.
"""

from ridechaos._lazy import lazy
from ridechaos.integrate._numerics import Numerics, Status

__getattr__, __dir__, _names = lazy(__name__, {
    "strobe_sweep": "ridechaos.integrate._api",
    "run_strobe": "ridechaos.integrate._api",
    "strobe_dataset": "ridechaos.integrate._api",
    "section_times": "ridechaos.integrate._api",
    "simulate_pass": "ridechaos.integrate._api",
    "simulate_history": "ridechaos.integrate._api",
    "configuration": "ridechaos.integrate._api",
    "check_sweep_work": "ridechaos.integrate._api",
    "reference_section": "ridechaos.integrate._reference",
    "reference_solve": "ridechaos.integrate._reference",
    "jacobian": "ridechaos.integrate._reference",
    "modes": "ridechaos.integrate._reference",
})  # fmt: skip

__all__ = ["Numerics", "Status", *_names]
