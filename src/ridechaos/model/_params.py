"""Vehicle parameters (paper Table 2), force laws and active forces."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ridechaos.model import _layout as L

# numpy is imported where it is used: the dataclasses (and every command's --help, which reads
# their defaults) need none
if TYPE_CHECKING:
    import numpy as np

FORCE_LAWS = ("preloaded", "equilibrium", "linear")

# Force (N) against stop compression (m): the progressive jounce-bumper curve of the Adams/Car
# example data that Project Chrono ships (linear to 1 kN at 10 mm, 125 kN at 60 mm).
CHRONO_STOP_TABLE = ((0.0, 0.0), (0.010, 1000.0), (0.020, 2500.0), (0.030, 4500.0),
                     (0.040, 7500.0), (0.050, 12500.0), (0.060, 125000.0))  # fmt: skip


def _check_positive(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def _check_nonnegative(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True)
class Vehicle:
    """Nonlinear 4-DOF half car (paper section 2.1, Table 2), SI units.

    Stiffnesses ``k`` are in N/m**n for the exponent ``n`` that goes with them. ``c_f2u`` /
    ``c_r2u`` act while the suspension extends (rebound), ``c_f2d`` / ``c_r2d`` while it
    compresses. ``force_law`` is one of ``preloaded`` (default), ``equilibrium``, ``linear``
    (see ``docs/model.md``).

    Raises
    ------
    ValueError
        If a mass, inertia, length, stiffness or ``g`` is not positive, a damping is negative,
        an exponent is below 1, or the force law is unknown.
    """

    m_b: float = 1180.0
    J: float = 633.615
    m_f: float = 50.0
    m_r: float = 45.0
    l_f: float = 1.123
    l_r: float = 1.377
    k_f1: float = 140000.0
    k_r1: float = 140000.0
    n_f1: float = 1.25
    n_r1: float = 1.25
    k_f2: float = 36952.0
    k_r2: float = 30130.0
    n_f2: float = 1.5
    n_r2: float = 1.5
    c_f1: float = 10.0
    c_r1: float = 10.0
    c_f2u: float = 500.0
    c_f2d: float = 359.7
    c_r2u: float = 500.0
    c_r2d: float = 359.7
    g: float = 9.81
    force_law: str = "preloaded"
    stop_jounce: float = math.inf
    stop_rebound: float = math.inf
    stop_table: tuple = CHRONO_STOP_TABLE
    x_max: float = 1.0
    theta_max: float = L.THETA_VALID

    def __post_init__(self) -> None:
        for name in ("stop_jounce", "stop_rebound"):
            if getattr(self, name) is None:  # None: no stop (JSON has no infinity)
                object.__setattr__(self, name, math.inf)
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0 and not math.isnan(value)):
                raise ValueError(f"{name} (the clearance before the stop engages) must be > 0 m "
                                 f"or inf for no stop, got {value!r}")  # fmt: skip
        if not (isinstance(self.x_max, int | float) and math.isfinite(self.x_max)
                and self.x_max > 0):  # fmt: skip
            raise ValueError(f"x_max (the displacement that leaves the physical range) must be a "
                             f"finite number > 0 m, got {self.x_max!r}")  # fmt: skip
        if not (isinstance(self.theta_max, int | float) and 0 < self.theta_max <= L.THETA_VALID):
            raise ValueError(f"theta_max must be in (0, {L.THETA_VALID}] rad (beyond it the "
                             f"kernels' sine and cosine are not exact), got {self.theta_max!r}")
        table = tuple(tuple(float(v) for v in row) for row in self.stop_table)
        xs = [r[0] for r in table]
        fs = [r[1] for r in table]
        ok = 2 <= len(table) <= L.N_STOP_KNOTS and all(len(r) == 2 for r in table)
        ok = ok and xs[0] == 0.0 and fs[0] == 0.0 and all(math.isfinite(v) for v in xs + fs)
        ok = ok and all(b > a for a, b in zip(xs, xs[1:], strict=False))
        ok = ok and all(b >= a for a, b in zip(fs, fs[1:], strict=False))
        if not ok:
            raise ValueError(f"stop_table must be 2 to {L.N_STOP_KNOTS} (compression m, force N) "
                             "rows from (0, 0), compressions increasing, forces not decreasing")
        object.__setattr__(self, "stop_table", table)
        for name in ("m_b", "J", "m_f", "m_r", "l_f", "l_r", "k_f1", "k_r1", "k_f2", "k_r2", "g"):
            _check_positive(name, getattr(self, name))
        for name in ("c_f1", "c_r1", "c_f2u", "c_f2d", "c_r2u", "c_r2d"):
            _check_nonnegative(name, getattr(self, name))
        for name in ("n_f1", "n_r1", "n_f2", "n_r2"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 1):
                raise ValueError(f"{name} must be a finite exponent >= 1, got {value!r}")
        if self.force_law not in FORCE_LAWS:
            raise ValueError(
                f"force_law must be one of {', '.join(FORCE_LAWS)}, got {self.force_law!r}"
            )

    # -- derived quantities -------------------------------------------------------------
    @property
    def has_stops(self) -> bool:
        return math.isfinite(self.stop_jounce) or math.isfinite(self.stop_rebound)

    @property
    def wheelbase(self) -> float:
        """Distance from the front to the rear axle, ``l_f + l_r`` (m)."""
        return self.l_f + self.l_r

    @property
    def static_loads(self) -> tuple[float, float]:
        """Static loads ``(W_f, W_r)`` (N) that the body puts on the front and rear suspension."""
        wb = self.wheelbase
        return self.m_b * self.g * self.l_r / wb, self.m_b * self.g * self.l_f / wb

    @property
    def exponents(self) -> tuple[float, float, float, float]:
        """``(n_f1, n_r1, n_f2, n_r2)`` as the force law uses them (all 1 for ``linear``)."""
        if self.force_law == "linear":
            return 1.0, 1.0, 1.0, 1.0
        return self.n_f1, self.n_r1, self.n_f2, self.n_r2

    def static_compressions(self) -> tuple[float, float, float, float]:
        """Static compressions ``(s_f, s_r, t_f, t_r)`` (m) of springs and tyres (preloaded law)."""
        w_f, w_r = self.static_loads
        n_f1, n_r1, n_f2, n_r2 = self.exponents
        s_f = (w_f / self.k_f2) ** (1.0 / n_f2)
        s_r = (w_r / self.k_r2) ** (1.0 / n_r2)
        t_f = ((w_f + self.m_f * self.g) / self.k_f1) ** (1.0 / n_f1)
        t_r = ((w_r + self.m_r * self.g) / self.k_r1) ** (1.0 / n_r1)
        return s_f, s_r, t_f, t_r

    def replace(self, **changes) -> Vehicle:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        for name in ("stop_jounce", "stop_rebound"):
            if math.isinf(d[name]):
                d[name] = None
        d["stop_table"] = [list(r) for r in self.stop_table]
        return d

    # -- kernel interface ---------------------------------------------------------------
    def pow_code(self) -> int:
        if self.force_law == "linear":
            return L.POW_LINEAR
        if (self.n_f1, self.n_r1, self.n_f2, self.n_r2) == (1.25, 1.25, 1.5, 1.5):
            return L.POW_FAST
        return L.POW_GENERAL

    def pack(self, active: ActiveForces | None = None) -> np.ndarray:
        """The flat parameter vector, shape ``(N_PARAM,)``, that the kernels read."""
        import numpy as np

        p = np.zeros(L.N_PARAM)
        for i, name in enumerate(L.PHYSICAL):
            p[i] = float(getattr(self, name))
        n_f1, n_r1, n_f2, n_r2 = self.exponents
        p[L.N_F1], p[L.N_R1], p[L.N_F2], p[L.N_R2] = n_f1, n_r1, n_f2, n_r2
        if self.force_law == "preloaded":
            p[L.G] = self.g
            p[L.S_F], p[L.S_R], p[L.T_F], p[L.T_R] = self.static_compressions()
            p[L.UNILATERAL] = 1.0
        p[L.INV_MB], p[L.INV_J] = 1.0 / self.m_b, 1.0 / self.J
        p[L.INV_MF], p[L.INV_MR] = 1.0 / self.m_f, 1.0 / self.m_r
        if active is not None:
            p[L.GAIN0 : L.GAIN0 + 2 * L.N_STATE] = active.gains.ravel()
        p[L.X_LIMIT], p[L.THETA_LIMIT] = self.x_max, self.theta_max
        p[L.STOP_JOUNCE], p[L.STOP_REBOUND] = self.stop_jounce, self.stop_rebound
        if self.has_stops:  # (SciPy's PCHIP only where a stop can engage)
            p[L.STOP_X : L.STOP_X + L.N_STOP_KNOTS], p[L.STOP_F : L.STOP_F + L.N_STOP_KNOTS], \
                p[L.STOP_M : L.STOP_M + L.N_STOP_KNOTS] = stop_knots(self.stop_table)
        return p


def stop_knots(table) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The stop table as the kernel reads it: ``N_STOP_KNOTS`` compressions, forces and
    shape-preserving slopes (Fritsch-Carlson PCHIP, via SciPy); a shorter table is extended
    along its last secant, which the kernel also uses beyond the last knot."""
    import numpy as np
    from scipy.interpolate import PchipInterpolator

    x = np.array([r[0] for r in table], dtype=float)
    f = np.array([r[1] for r in table], dtype=float)
    m = PchipInterpolator(x, f).derivative()(x)
    last = (f[-1] - f[-2]) / (x[-1] - x[-2])
    m[-1] = max(m[-1], 0.0)
    n_more = L.N_STOP_KNOTS - x.size
    if n_more:
        dx = x[-1] - x[-2]
        x = np.concatenate([x, x[-1] + dx * np.arange(1, n_more + 1)])
        f = np.concatenate([f, f[-1] + last * dx * np.arange(1, n_more + 1)])
        m = np.concatenate([m, np.full(n_more, last)])
    return x, f, m


def _zero_gains():
    import numpy as np

    return np.zeros((2, L.N_STATE))


@dataclass(frozen=True)
class ActiveForces:
    """Active forces between body and wheels as linear state feedback.

    ``u_f = -gains[0] @ y`` and ``u_r = -gains[1] @ y`` (N) act like suspension forces,
    positive in tension (pulling body and wheel together), and are added to ``F_f`` and ``F_r``.
    Zero gains (the default everywhere) mean a passive suspension. This is the hook for
    controllers; a gain matrix covers skyhook, groundhook and LQR state feedback.

    Parameters
    ----------
    gains : array_like, shape (2, 8)
        Rows for the front and rear actuator, columns in the state order ``STATE_NAMES``.
    """

    gains: np.ndarray = field(default_factory=_zero_gains)

    def __post_init__(self) -> None:
        import numpy as np

        g = np.asarray(self.gains, dtype=float)
        if g.shape != (2, L.N_STATE):
            raise ValueError(f"active-force gains must have shape (2, 8), got {g.shape}")
        if not np.all(np.isfinite(g)):
            raise ValueError("active-force gains must be finite")
        g = g.copy()
        g.setflags(write=False)
        object.__setattr__(self, "gains", g)

    def to_dict(self) -> dict:
        return {"gains": self.gains.tolist()}
