"""Analysis: Lyapunov exponents on any system, and the half car's sections, bifurcation sweeps,
spectra, motion classes and regions. Names load on first use."""

from ridechaos._lazy import lazy
from ridechaos.analysis._names import MAP_PARAMETERS, MODES

_B, _C, _L = "ridechaos.analysis._bifurcation", "ridechaos.analysis._classify", "ridechaos.analysis._lyapunov"
_R, _S, _Y = "ridechaos.analysis._regions", "ridechaos.analysis._spectrum", "ridechaos.analysis._systems"
_O, _H = "ridechaos.analysis._orbits", "ridechaos.analysis._halfcar_orbits"
__getattr__, __dir__, _names = lazy(__name__, {
    "ode": _Y, "map": _Y, "stroboscopic": _Y, "ODESystem": _Y, "MapSystem": _Y, "rk4_flow": _Y,
    "lyapunov_spectrum": _L, "largest_lyapunov": _L, "halfcar_spectrum": _L,
    "extended_exponents": _L,
    "Thresholds": _C, "CLASSES": _C, "classify_one": _C, "closed_curve": _C,
    "default_floor": _C, "lle_estimate": _C, "return_period": _C, "scaled_displacements": _C,
    "section_drift": _C, "section_scales": _C,
    "classify_sweep": _B, "constant_sweep": _B, "constant_sweeps": _B, "sequential_sweeps": _B,
    "pass_sweep": _B,
    "regions": _R, "merge_classes": _R,
    "power_spectrum": _S, "zero_one_test": _S, "harmonics": _S,
    "chaos_map": "ridechaos.analysis._maps",
    "periodic_orbit": _O, "continue_orbit": _O,
    "switch_branch": "ridechaos.analysis._switching",
    "continue_bifurcation": "ridechaos.analysis._curves", "bifurcation_test_functions": _O,
    "Orbit": _O, "Branch": _O,
    "halfcar_orbits": _H, "halfcar_orbit": _H, "continue_halfcar": _H, "HalfCarMap": _H,
    "switch_halfcar_branch": _H,
    "CONTINUATION_PARAMETERS": _H, "stability_boundary": _H, "boundary_curves": _H,
    "continue_halfcar_bifurcation": _H,
    "basins": "ridechaos.analysis._basins", "wilson_interval": "ridechaos.analysis._basins",
})  # fmt: skip

__all__ = ["MODES", "MAP_PARAMETERS", *_names]
