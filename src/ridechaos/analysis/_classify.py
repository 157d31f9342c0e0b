"""Motion classes per speed, from quantitative evidence (SPEC section 5).

Evidence per speed: the largest Lyapunov exponent with its standard error, the drift of the
section over the record, the smallest return period of the section, and whether the section
lies on a closed curve. The rules and thresholds are below; they come from the model's own
scales (hump height, decay rates), never from the paper's regions.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

CLASSES = ("period-n", "quasi-periodic", "chaotic", "transient", "undetermined", "diverged")
DISPLACEMENTS = (0, 2, 4, 6)  # x_b, theta, x_f, x_r in the state vector


@dataclass(frozen=True)
class Thresholds:
    """Decision thresholds of :func:`classify_section`.

    Parameters
    ----------
    z : float
        An exponent differs from zero when it is more than ``z`` times its uncertainty away
        (default 3).
    lle_floor : float, optional
        Exponents within ``±lle_floor`` (1/s) count as zero even when their standard error is
        smaller. Default (None): a tenth of the car's slowest linear decay rate
        ``min(zeta * omega)`` (0.021 1/s for Table 2): slower growth or decay than that cannot
        be told from zero on records of a few tens of seconds.
    tol : float
        Section tolerance, as a fraction of the hump height (pitch: of ``h / wheelbase``).
        Default 1e-3 (15 um for 15 mm humps): far above the integration error (about 1e-5 of
        the amplitude) and far below what a bifurcation diagram can show.
    n_max : int
        Largest period looked for. Default 12.
    roughness : float
        A section is a closed curve when, ordered by angle about its centre in its principal
        plane, the chain through its points is at most ``roughness`` times the perimeter of
        their convex hull, with no angular gap above ``max_gap`` (rad). Defaults 1.5, pi/3.
    """

    z: float = 3.0
    lle_floor: float | None = None
    tol: float = 1e-3
    n_max: int = 12
    roughness: float = 1.5
    max_gap: float = np.pi / 3

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def section_scales(h: float, wheelbase: float) -> np.ndarray:
    """Scales of ``(x_b, theta, x_f, x_r)`` for section tolerances: ``h`` and ``h/wheelbase``
    (1 mm when the road is flat)."""
    h = h if h > 0 else 1e-3
    return np.array([h, h / wheelbase, h, h])


def lle_estimate(log_stretch, period):
    """Largest Lyapunov exponent (1/s) and its uncertainty from per-period log stretches.

    Parameters
    ----------
    log_stretch : array_like, shape (M, P)
    period : array_like, shape (M,)
        Excitation period ``T`` (s) of each row.

    Returns
    -------
    lle, uncertainty : ndarray, shape (M,)
        ``lle = sum(log_stretch) / (P T)``. The uncertainty is how far the running estimate
        ``lambda(t)`` still moves over the second half of the record,
        ``max |lambda(t) - lambda(t_end)|`` for ``t`` in ``[t_end/2, t_end]``: it shrinks like
        ``1/t`` on a periodic orbit (bounded oscillation of the finite-time exponent) and like
        ``1/sqrt(t)`` on a chaotic one, and it is honest about short records. NaN where a
        stretch is not finite.
    """
    ls = np.atleast_2d(np.asarray(log_stretch, dtype=float))
    period = np.atleast_1d(np.asarray(period, dtype=float))
    m, p = ls.shape
    elapsed = np.arange(1, p + 1)[None, :] * period[:, None]
    running = np.cumsum(ls, axis=1) / elapsed
    lle = running[:, -1].copy()
    half = running[:, p // 2 :]
    with np.errstate(invalid="ignore"):
        unc = np.max(np.abs(half - lle[:, None]), axis=1)
    bad = np.any(~np.isfinite(ls), axis=1)
    lle[bad], unc[bad] = np.nan, np.nan
    return lle, unc


def scaled_displacements(section, scales) -> np.ndarray:
    """The half car's ``(x_b, theta, x_f, x_r)`` columns of a section ``(..., 8)`` over
    ``scales``: the samples the generic tests below look at."""
    return np.asarray(section, dtype=float)[..., DISPLACEMENTS] / scales


def section_drift(samples) -> np.ndarray:
    """How far a section still moves over its record: the Hausdorff distance (max norm)
    between the point sets of its first and its last quarter.

    ``samples`` has shape ``(..., P, d)`` (scaled); the result has shape ``(...)``. Zero for a
    converged period-n orbit (every late point has its twin among the early ones, whatever the
    phase), large for a slow transient, small but not zero for a dense quasi-periodic or
    chaotic set.
    """
    sec = np.asarray(samples, dtype=float)
    q = max(1, sec.shape[-2] // 4)
    first = sec[..., :q, :]
    last = sec[..., -q:, :]
    lead = sec.shape[:-2]
    out = np.empty(lead)
    for idx in np.ndindex(*lead):
        d = np.max(np.abs(first[idx][:, None, :] - last[idx][None, :, :]), axis=-1)
        out[idx] = max(d.min(axis=0).max(), d.min(axis=1).max())
    return out


def return_period(samples, tol: float, n_max: int) -> int:
    """Smallest ``n <= n_max`` with ``max |y_{k+n} - y_k| < tol`` over the whole record of
    ``samples`` (shape (P, d), scaled); 0 if none. Asking it of the whole record, not only of
    its end, keeps a slowly decaying transient that nearly repeats from passing as periodic."""
    sec = np.asarray(samples, dtype=float)
    if sec.ndim == 1:
        sec = sec[:, None]
    for n in range(1, min(n_max, sec.shape[0] - 1) + 1):
        if np.max(np.abs(sec[n:] - sec[:-n])) < tol:
            return n
    return 0


def closed_curve(samples, roughness: float = 1.5, max_gap: float = np.pi / 3):
    """Whether the points ``samples`` (shape (P, d), scaled, d >= 2) lie on a closed curve;
    returns ``(bool, score)``.

    The points are projected on their two principal axes and ordered by angle about their
    centre; ``score`` is the length of the closed chain through them over the perimeter of their
    convex hull (1 for points on a convex closed curve, large for a cloud). Limits: a curve that
    winds around its centre more than once, or folds over itself in projection, is not seen as
    closed.
    """
    sec = np.asarray(samples, dtype=float)
    sec = sec[np.all(np.isfinite(sec), axis=1)]
    if sec.shape[0] < 20 or sec.shape[1] < 2:
        return False, np.nan
    x = sec - sec.mean(axis=0)
    _, sv, vt = np.linalg.svd(x, full_matrices=False)
    if sv[1] <= 1e-12 * max(sv[0], 1e-300):
        return False, np.nan
    xy = x @ vt[:2].T
    ang = np.sort(np.arctan2(xy[:, 1], xy[:, 0]))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))
    order = np.argsort(np.arctan2(xy[:, 1], xy[:, 0]))
    ring = xy[order]
    chain = np.sum(np.linalg.norm(np.diff(np.vstack([ring, ring[:1]]), axis=0), axis=1))
    from scipy.spatial import ConvexHull, QhullError  # 0.17 s of import: only for a ring

    try:
        hull = ConvexHull(xy)
    except QhullError:
        return False, np.nan
    pts = xy[hull.vertices]
    perimeter = np.sum(np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1))
    score = chain / perimeter
    return bool(score <= roughness and gaps.max() <= max_gap), float(score)


def classify_one(status, lle, stderr, drift, period, closed, floor, th: Thresholds):
    """The class of one speed and the reason, from its evidence (see :class:`Thresholds`).

    Rules, in order: diverged; ``chaotic`` if the exponent is positive beyond its band
    ``max(z * uncertainty, floor)``; ``period-n`` if the section returns after ``n`` samples and no
    longer drifts; ``quasi-periodic`` if the exponent is zero within its band and the section
    is a closed curve; ``transient`` if the exponent is negative (the motion is attracted to
    something it has not reached); ``undetermined`` otherwise (an exponent that cannot be told
    from zero on a section that is no closed curve: a longer record is needed).
    """
    if status != 0 or not np.isfinite(lle):
        return "diverged", "trajectory left the physical range"
    band = max(th.z * (stderr if np.isfinite(stderr) else np.inf), floor)
    if lle > band:
        return "chaotic", f"LLE {lle:.3g} 1/s > band {band:.2g}"
    converged = drift < th.tol
    if period > 0 and converged:
        return f"period-{period}", f"section returns after {period} sample(s); drift {drift:.1e}"
    if abs(lle) <= band and closed:
        return "quasi-periodic", f"LLE {lle:.3g} within ±{band:.2g} and closed section curve"
    if lle < -band:
        return "transient", (f"LLE {lle:.3g} 1/s < 0 but section not converged "
                             f"(drift {drift:.1e}, period {period or 'none'})")  # fmt: skip
    return "undetermined", f"LLE {lle:.3g} within ±{band:.2g}, section no closed curve"


def default_floor(vehicle) -> float:
    """A tenth of the slowest decay rate ``min(zeta * omega)`` of the car about equilibrium."""
    from ridechaos.integrate import modes

    rates = [m["damping_ratio"] * 2 * np.pi * m["frequency_hz"] for m in modes(vehicle)]
    positive = [r for r in rates if r > 0]
    return 0.1 * min(positive) if positive else 0.01
