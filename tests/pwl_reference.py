# ruff: noqa: B023, UP031, E501  (closures are called within their loop iteration; printf in the demo block)
"""Exact piecewise-linear reference solutions for two forced nonsmooth oscillators.

This module is a self-contained test oracle.  It depends only on numpy and
scipy and does not import the package under test.  Every "exact" result below
is obtained from the closed-form solution of a linear ODE with constant
coefficients and harmonic forcing in each region (no numerical ODE
integration); switching/impact times are roots of the exact solution, refined
to machine precision with ``scipy.optimize.brentq``.  Independent cross-checks
using ``scipy.integrate.solve_ivp`` (DOP853, rtol = atol = 1e-13, restarted at
events, with variational equations and saltation matrices) are provided as
``oscillator_orbit_dop853`` and ``impact_orbit_dop853``.

Conventions common to both systems
----------------------------------
* State ``y = (x, v)``, unit mass, time ``t``, forcing ``F cos(w t)`` with
  period ``T = 2 pi / w``.
* A periodic orbit is *sampled at* ``t = t0``: ``point`` is the state at time
  ``t0`` (equivalently at any ``t0 + n T``), and ``monodromy`` is the
  derivative of the stroboscopic map ``y(t0) -> y(t0 + T)`` at ``point``.
* ``multipliers`` are the eigenvalues of ``monodromy`` (complex dtype),
  sorted by decreasing modulus.
* Crossings are listed as ``(time, surface_index, direction)`` with
  ``time`` in ``[t0, t0 + T)`` and ``direction = +1`` when the switching
  function increases through zero, ``-1`` when it decreases.
* Saltation matrix at a crossing of ``g(y) = 0`` (normal ``n = grad g``),
  with reset ``y+ = R(y-)`` (identity for System 1), field ``f-`` just
  before and ``f+`` just after::

      S = R_y + (f+ - R_y f-) n^T / (n^T f-)

  and the monodromy is the ordered product of the exact state-transition
  matrices of the smooth segments and the saltation matrices.

System 1: asymmetric damper + one-sided spring (continuous, kinks only)
-----------------------------------------------------------------------
::

    x' = v
    v' = -k x - c(v) v - k2 max(x - d, 0) + F cos(w t)
    c(v) = c_r  if v > 0   (rebound damping)
           c_c  if v <= 0  (compression damping),   c_r = 5 c_c by default

Damping enters with a minus sign (c > 0 dissipates).  Switching functions
``g = (v, x - d)``: surface 0 is ``v = 0`` (damper switches), surface 1 is
``x = d`` (the extra spring ``k2`` acts only on the side ``x > d``).  The
vector field is continuous across both surfaces, so every saltation matrix
is the identity, but it is computed by the general formula anyway.

System 2: harmonically forced impact oscillator (rigid stop, restitution)
--------------------------------------------------------------------------
::

    x' = v
    v' = -x - 2 zeta v + F cos(w t)        (free flight, x < d)
    at x = d with v > 0:   v -> -e v       (0 < e < 1), x unchanged

Surface ``g = x - d`` (normal ``n = (1, 0)``), reset ``R(x, v) = (x, -e v)``.
With ``v-`` the (positive) pre-impact velocity and ``a-``, ``a+`` the
accelerations just before/after the impact (``a+ - a- = 2 zeta (1 + e) v-``)::

    S = [[ -e,                  0 ],
         [ (a+ + e a-) / v-,   -e ]]        det S = e**2

so ``det(monodromy) = e**2 exp(-2 zeta T)`` for a one-impact orbit.  (For
``zeta = 0`` the lower-left entry is ``+(1 + e) a / v-``.)
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

__all__ = [
    "oscillator_params",
    "oscillator_rhs",
    "oscillator_jac",
    "oscillator_switches",
    "oscillator_period_map",
    "oscillator_orbit",
    "oscillator_orbit_dop853",
    "oscillator_grazing",
    "impact_params",
    "impact_rhs",
    "impact_jac",
    "impact_surface",
    "impact_reset",
    "impact_reset_jac",
    "impact_period_map",
    "impact_orbit_candidates",
    "impact_orbit",
    "impact_orbit_dop853",
    "impact_grazing",
]

_TWO_PI = 2.0 * math.pi
_SAMPLES_PER_PERIOD = 400  # bracketing grid for crossing detection
_XTOL = 1e-16
_RTOL = 4.0 * np.finfo(float).eps


# ---------------------------------------------------------------------------
# Exact solution of one linear mode  y' = A y + u + fc cos(w t)
# ---------------------------------------------------------------------------
class _LinearMode:
    """Exact flow of ``y' = A y + u + fc cos(w t)`` for a constant 2x2 ``A``.

    ``y(t) = yp(t) + expm(A (t - s)) (y(s) - yp(s))`` with the periodic
    particular solution ``yp(t) = -A^{-1} u + Re(Y exp(i w t))``,
    ``(i w I - A) Y = fc``.  The 2x2 matrix exponential is evaluated in
    closed form: with ``m = tr(A)/2`` and ``q = m**2 - det(A)``,
    ``(A - m I)**2 = q I`` (Cayley-Hamilton), hence
    ``expm(A tau) = exp(m tau) [C(tau) I + Sn(tau) (A - m I)]`` with
    ``C = cos(sqrt(-q) tau)``, ``Sn = sin(sqrt(-q) tau)/sqrt(-q)`` for
    ``q < 0`` (cosh/sinh for ``q > 0``, ``1``/``tau`` for ``q = 0``).
    """

    def __init__(self, A, u, fc, w):
        self.A = np.asarray(A, dtype=float)
        self.u = np.asarray(u, dtype=float)
        self.fc = np.asarray(fc, dtype=float)
        self.w = float(w)
        self.yc = -np.linalg.solve(self.A, self.u)
        self.Y = np.linalg.solve(1j * self.w * np.eye(2) - self.A, self.fc.astype(complex))
        self.m = 0.5 * (self.A[0, 0] + self.A[1, 1])
        det = self.A[0, 0] * self.A[1, 1] - self.A[0, 1] * self.A[1, 0]
        self.q = self.m * self.m - det
        self.B = self.A - self.m * np.eye(2)
        self.om = math.sqrt(abs(self.q))

    def _cs(self, tau):
        tau = np.asarray(tau, dtype=float)
        if self.q < 0.0:
            return np.cos(self.om * tau), np.sin(self.om * tau) / self.om
        if self.q > 0.0:
            return np.cosh(self.om * tau), np.sinh(self.om * tau) / self.om
        return np.ones_like(tau), tau

    def expm(self, tau):
        """State-transition matrix ``expm(A tau)`` (scalar ``tau``)."""
        c, s = self._cs(tau)
        return math.exp(self.m * tau) * (c * np.eye(2) + s * self.B)

    def yp(self, t):
        """Periodic particular solution at times ``t`` (shape ``t.shape + (2,)``)."""
        t = np.asarray(t, dtype=float)
        z = np.exp(1j * self.w * t)[..., None] * self.Y
        return self.yc + z.real

    def flow(self, s, ys, t):
        """Exact state at times ``t`` starting from ``ys`` at time ``s``."""
        t = np.asarray(t, dtype=float)
        w0 = np.asarray(ys, dtype=float) - self.yp(s)
        tau = t - s
        c, sn = self._cs(tau)
        hom = np.exp(self.m * tau)[..., None] * (c[..., None] * w0 + sn[..., None] * (self.B @ w0))
        return self.yp(t) + hom

    def field(self, t, y):
        return self.A @ y + self.u + self.fc * math.cos(self.w * t)


def _sorted_eigs(M):
    ev = np.linalg.eigvals(np.asarray(M, dtype=float)).astype(complex)
    return ev[np.argsort(-np.abs(ev), kind="stable")]


def _saltation(f_minus, f_plus, n, R_y=None):
    """``S = R_y + (f+ - R_y f-) n^T / (n^T f-)``."""
    R_y = np.eye(len(f_minus)) if R_y is None else np.asarray(R_y, dtype=float)
    f_minus = np.asarray(f_minus, dtype=float)
    f_plus = np.asarray(f_plus, dtype=float)
    n = np.asarray(n, dtype=float)
    return R_y + np.outer(f_plus - R_y @ f_minus, n) / float(n @ f_minus)


def _refine_root(fun, a, b):
    fa, fb = fun(a), fun(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if fa * fb > 0.0:
        raise RuntimeError("root bracket lost (near-grazing crossing?)")
    return brentq(fun, a, b, xtol=_XTOL, rtol=_RTOL, maxiter=200)


# ---------------------------------------------------------------------------
# System 1: asymmetric damper + one-sided spring
# ---------------------------------------------------------------------------
def oscillator_params():
    """Default parameters of System 1.

    ``k = 1, c_c = 0.1, c_r = 0.5 (= 5 c_c), k2 = 4, d = 0.5, F = 1, w = 1.3``.

    The stable period-1 orbit (multipliers 0.5757, 0.4122, real) crosses
    ``v = 0`` twice and ``x = d`` twice (enters ``x > d`` once) per period,
    all transversally: ``|a| = 5.76, 3.67`` at the ``v = 0`` crossings and
    ``|v| = 2.74, 2.64`` at the ``x = d`` crossings; crossing times (``t0 = 0``)
    0.825 (x = d, up), 1.445 (v = 0, down), 2.076 (x = d, down),
    3.891 (v = 0, up).  Iterating the exact map for 100 periods from a grid of
    15 initial states in ``[-3, 3]^2`` always gives this orbit.

    Note: with the lighter damping ``c_c = 0.04, c_r = 0.2`` (same k, k2, d,
    F, w) the attractor is a large-amplitude resonant orbit (``|v|`` up to
    about 7.7) on a branch that folds (saddle-node) near ``d ~ 1.49`` and is
    disconnected from the grazing orbit; the heavier damping keeps a single
    branch from ``d = 0.5`` through grazing.
    """
    return dict(k=1.0, c_c=0.1, c_r=0.5, k2=4.0, d=0.5, F=1.0, w=1.3)


def _osc_c(v, p):
    return p["c_r"] if v > 0 else p["c_c"]


def oscillator_rhs(t, y, p):
    """``[v, -k x - c(v) v - k2 max(x - d, 0) + F cos(w t)]``, ``c = c_r if v > 0 else c_c``."""
    x, v = float(y[0]), float(y[1])
    return np.array([v, -p["k"] * x - _osc_c(v, p) * v - p["k2"] * max(x - p["d"], 0.0)
                     + p["F"] * math.cos(p["w"] * t)])


def oscillator_jac(t, y, p):
    """Region Jacobian ``[[0, 1], [-k - k2 [x > d], -c(v)]]``."""
    x, v = float(y[0]), float(y[1])
    return np.array([[0.0, 1.0], [-p["k"] - (p["k2"] if x > p["d"] else 0.0), -_osc_c(v, p)]])


def oscillator_switches(t, y, p):
    """Switching functions ``[v, x - d]`` (surface 0: damper, surface 1: spring)."""
    return np.array([float(y[1]), float(y[0]) - p["d"]])


def _osc_mode(p, sv, sx):
    """Linear mode for region ``sign(v) = sv``, ``sign(x - d) = sx``."""
    c = p["c_r"] if sv > 0 else p["c_c"]
    K = p["k"] + (p["k2"] if sx > 0 else 0.0)
    u = [0.0, p["k2"] * p["d"] if sx > 0 else 0.0]
    return _LinearMode([[0.0, 1.0], [-K, -c]], u, [0.0, p["F"]], p["w"])


def _osc_region(t, y, p):
    """Region signs at ``(t, y)``; on a surface, the side the flow moves into."""
    x, v = float(y[0]), float(y[1])
    gx = x - p["d"]
    sx = 1 if gx > 0 else -1
    if gx == 0.0:
        sx = 1 if v > 0 else -1
    if v != 0.0:
        sv = 1 if v > 0 else -1
    else:
        a = -p["k"] * x - p["k2"] * max(gx, 0.0) + p["F"] * math.cos(p["w"] * t)
        sv = 1 if a > 0 else -1
    return sv, sx


def _osc_flow(p, t0, y0, duration):
    """Exact flow of System 1 over ``[t0, t0 + duration]``.

    Returns ``(y_end, Phi, crossings, modes)`` where ``Phi`` is the
    derivative of the flow map (products of exact state-transition matrices
    and saltation matrices) and ``modes`` lists ``(t_start, t_stop, sv, sx)``.
    """
    T = _TWO_PI / p["w"]
    dt_max = T / _SAMPLES_PER_PERIOD
    t_end = t0 + duration
    t = float(t0)
    y = np.array(y0, dtype=float)
    sv, sx = _osc_region(t, y, p)
    Phi = np.eye(2)
    crossings, modes = [], []
    normals = (np.array([0.0, 1.0]), np.array([1.0, 0.0]))
    for _ in range(10000):
        lm = _osc_mode(p, sv, sx)
        signs = (sv, sx)
        nsamp = max(int(math.ceil((t_end - t) / dt_max)), 2)
        ts = np.linspace(t, t_end, nsamp + 1)[1:]
        Ys = lm.flow(t, y, ts)
        g_fun = (lambda tt: sv * lm.flow(t, y, tt)[1],
                 lambda tt: sx * (lm.flow(t, y, tt)[0] - p["d"]))
        best = None
        # Surface 0 (v = 0): first sign change of sv * v on the grid, refined.
        bad = np.nonzero(sv * Ys[:, 1] <= 0.0)[0]
        if bad.size:
            j = int(bad[0])
            a = t if j == 0 else float(ts[j - 1])
            if a == t and g_fun[0](a) <= 0.0:
                raise RuntimeError(f"non-transversal departure from v = 0 at t={t!r}")
            best = (_refine_root(g_fun[0], a, float(ts[j])), 0)
        # Surface 1 (x = d): inside a region sign(v) is fixed, so x is
        # monotone and x - d has at most one zero, which is possible only in
        # the regions (v > 0, x < d) and (v < 0, x > d).  It is bracketed
        # exactly by the sign of x - d at the end of the segment, so even a
        # shallow (near-grazing) excursion cannot be missed.
        te = t_end if best is None else best[0]
        if sv * sx < 0 and g_fun[1](te) <= 0.0:
            if g_fun[1](t) <= 0.0:
                raise RuntimeError(f"corner/non-transversal point on x = d at t={t!r}")
            best = (_refine_root(g_fun[1], t, te), 1)
        if best is None:
            Phi = lm.expm(t_end - t) @ Phi
            modes.append((t, t_end, sv, sx))
            y = lm.flow(t, y, t_end)
            break
        tc, i = best
        yc = lm.flow(t, y, tc)
        if i == 0:
            yc[1] = 0.0
        else:
            yc[0] = p["d"]
        Phi = lm.expm(tc - t) @ Phi
        modes.append((t, tc, sv, sx))
        f_minus = lm.field(tc, yc)
        if i == 0:
            sv = -sv
        else:
            sx = -sx
        lm_new = _osc_mode(p, sv, sx)
        f_plus = lm_new.field(tc, yc)
        n = normals[i]
        old_sign = -signs[i]  # sign of the new region along surface i
        if not (old_sign * (n @ f_minus) > 0.0 and old_sign * (n @ f_plus) > 0.0):
            raise RuntimeError("non-transversal crossing of surface %d at t=%r" % (i, tc))
        Phi = _saltation(f_minus, f_plus, n) @ Phi
        crossings.append((tc, i, old_sign))
        t, y = tc, yc
        if t >= t_end:
            break
    else:  # pragma: no cover
        raise RuntimeError("too many crossings")
    return y, Phi, crossings, modes


def oscillator_period_map(p, y, t0=0.0):
    """Exact stroboscopic map ``y(t0) -> y(t0 + T)`` of System 1.

    Returns ``(y(t0 + T), DP, crossings)``.
    """
    T = _TWO_PI / p["w"]
    yT, Phi, cr, _ = _osc_flow(p, t0, y, T)
    return yT, Phi, cr


def oscillator_orbit(p=None, y_guess=None, t0=0.0, tol=1e-13, maxiter=60):
    """Period-1 orbit of System 1 by Newton on the exact period map.

    Newton uses the exact derivative (the monodromy matrix).  Without
    ``y_guess`` the exact flow is first iterated for 40 periods from rest.

    Returns ``dict(point, multipliers, monodromy, crossings, residual,
    period)``; ``point`` is the state at ``t = t0`` and ``crossings`` lists
    ``(time, surface, direction)`` in ``[t0, t0 + T)`` (surface 0: ``v = 0``,
    surface 1: ``x = d``).
    """
    p = oscillator_params() if p is None else p
    T = _TWO_PI / p["w"]
    if y_guess is None:
        y = np.zeros(2)
        for _ in range(40):
            y = oscillator_period_map(p, y, t0)[0]
    else:
        y = np.array(y_guess, dtype=float)
    converged = 0
    for _ in range(maxiter):
        yT, M, _cr = oscillator_period_map(p, y, t0)
        r = yT - y
        step = np.linalg.solve(M - np.eye(2), -r)
        y = y + step
        if np.max(np.abs(step)) < tol * max(1.0, np.max(np.abs(y))):
            converged += 1
            if converged >= 2:
                break
    else:
        raise RuntimeError("Newton did not converge")
    yT, M, cr = oscillator_period_map(p, y, t0)
    return dict(point=y, multipliers=_sorted_eigs(M), monodromy=M, crossings=cr,
                residual=float(np.max(np.abs(yT - y))), period=T, t0=float(t0))


def _osc_piece_rhs(p, sv, sx):
    c = p["c_r"] if sv > 0 else p["c_c"]
    K = p["k"] + (p["k2"] if sx > 0 else 0.0)
    kd = p["k2"] * p["d"] if sx > 0 else 0.0
    F, w = p["F"], p["w"]

    def rhs(t, z):
        x, v = z[0], z[1]
        P = z[2:].reshape(2, 2)
        J = np.array([[0.0, 1.0], [-K, -c]])
        dP = J @ P
        return np.concatenate(([v, -K * x + kd - c * v + F * math.cos(w * t)], dP.ravel()))

    return rhs


def oscillator_orbit_dop853(p, point, t0=0.0, rtol=1e-13, atol=1e-13):
    """Independent check of System 1 with ``solve_ivp(method='DOP853')``.

    Integrates one period from ``(t0, point)`` region by region (the active
    region's smooth field, terminal direction-filtered events on ``v`` and
    ``x - d``, restart at each event), with variational equations and the
    saltation matrix applied at each event.  Returns ``dict(image,
    monodromy, multipliers, crossings, point)`` where ``image`` is the
    computed ``y(t0 + T)`` and ``point`` is ``point`` after one Newton
    correction with the DOP853 map and monodromy.
    """
    T = _TWO_PI / p["w"]
    t_end = t0 + T
    t = float(t0)
    y = np.array(point, dtype=float)
    P = np.eye(2)
    sv, sx = _osc_region(t, y, p)
    crossings = []
    normals = (np.array([0.0, 1.0]), np.array([1.0, 0.0]))
    while t < t_end:
        def ev_v(tt, z):
            return z[1]
        ev_v.terminal, ev_v.direction = True, -sv
        sol = solve_ivp(_osc_piece_rhs(p, sv, sx), (t, t_end), np.concatenate((y, P.ravel())),
                        method="DOP853", rtol=rtol, atol=atol, events=ev_v, dense_output=True)
        if sol.status == 1:
            i, tc, z = 0, float(sol.t_events[0][0]), sol.y_events[0][0]
        else:
            i, tc, z = None, t_end, sol.y[:, -1]
        # x = d: x is monotone inside a region (fixed sign of v), so x - d can
        # change sign only in the regions (v > 0, x < d), (v < 0, x > d), at
        # most once; the sign at the end of the segment brackets it (this also
        # catches shallow excursions that fit inside one integrator step).
        if sv * sx < 0 and sx * (z[0] - p["d"]) <= 0.0:
            tc = brentq(lambda tt: sol.sol(tt)[0] - p["d"], t, tc, xtol=_XTOL, rtol=_RTOL)
            i, z = 1, sol.sol(tc)
        if i is None:
            y, P = z[:2], z[2:].reshape(2, 2)
            t = t_end
            break
        y = np.array(z[:2])
        P = z[2:].reshape(2, 2)
        if i == 0:
            y[1] = 0.0
        else:
            y[0] = p["d"]
        f_minus = _osc_piece_rhs(p, sv, sx)(tc, np.concatenate((y, np.zeros(4))))[:2]
        direction = -(sv if i == 0 else sx)
        if i == 0:
            sv = -sv
        else:
            sx = -sx
        f_plus = _osc_piece_rhs(p, sv, sx)(tc, np.concatenate((y, np.zeros(4))))[:2]
        P = _saltation(f_minus, f_plus, normals[i]) @ P
        crossings.append((tc, i, direction))
        t = tc
    point = np.asarray(point, dtype=float)
    corrected = point + np.linalg.solve(P - np.eye(2), -(y - point))
    return dict(image=y, monodromy=P, multipliers=_sorted_eigs(P), crossings=crossings,
                point=corrected)


def _osc_state_at(p, orbit, t):
    """State of the periodic orbit at time ``t`` (flowing from its sample point)."""
    T = orbit["period"]
    ts = orbit.get("t0", 0.0)
    dt = (t - ts) % T
    y, _, _, _ = _osc_flow(p, ts, orbit["point"], dt) if dt > 0 else (orbit["point"], None, None, None)
    return np.array(y, dtype=float)


def _osc_free_orbit_max(p, t0=0.0):
    """Max of x on the period-1 orbit of the system without the spring (k2 = 0)."""
    q = dict(p)
    q["k2"] = 0.0
    orb = oscillator_orbit(q, t0=t0)
    xs = []
    for (tc, i, direction) in orb["crossings"]:
        if i == 0 and direction < 0:
            xs.append(_osc_state_at(q, orb, tc)[0])
    return max(xs), orb


def oscillator_grazing(p=None, param="d"):
    """Parameter value at which the period-1 orbit of System 1 grazes ``x = d``.

    For ``d`` above the grazing value the orbit never reaches ``x > d`` and
    therefore coincides with the period-1 orbit of the system with
    ``k2 = 0``; hence the grazing value is exact:

    * ``param="d"``: ``d* = max_t x(t)`` of the ``k2 = 0`` orbit (the value of
      ``x`` at its downward ``v = 0`` crossing, a machine-precision root of
      the exact solution).
    * ``param="F"``: the ``k2 = 0`` system is positively homogeneous of degree
      one in ``(y, F)`` (``c(v)`` depends only on the sign of ``v``), so
      ``max x`` is proportional to ``F`` and ``F* = F d / max_x(F)``
      (requires ``d > 0``).

    For ``d`` slightly below ``d*`` the orbit crosses ``x = d`` twice per
    period (enters once); above ``d*`` it does not cross it at all.

    Defaults (``k=1, c_c=0.1, c_r=0.5, k2=4, F=1, w=1.3``):
    ``d* = 1.0187736459940882`` and, for ``d = 0.5``,
    ``F* = 0.4907861544770480`` (see ``__main__``).  The orbit at ``d*`` is
    the ``k2 = 0`` orbit, multipliers a complex pair of modulus 0.48354.
    Newton continuation in ``d`` (step 0.01 to 0.05) from the default
    ``d = 0.5``: the period-1 orbit exists and is stable for all ``d`` from
    ``-1.16207`` (a multiplier passes through -1 at ``d = -1.1620704353``)
    up to and beyond ``d*`` (scanned to ``d = 2.5``; for ``d >= d*`` it
    no longer depends on ``d``), with ``max |mu| <= 0.63`` on
    ``[-1.1, 2.5]``; the crossing count of ``x = d`` is 2 for ``d < d*``
    (checked down to ``d* - 1e-10``, where the excursion lasts ~2e-5) and 0
    for ``d > d*``.  The multipliers are continuous through grazing (the
    field is continuous, only its derivative jumps).  From a grid of initial
    states the same orbit is reached at ``d* - 0.01`` and ``d* + 0.01``.
    """
    p = oscillator_params() if p is None else p
    m0, _ = _osc_free_orbit_max(p)
    if param == "d":
        return float(m0)
    if param == "F":
        if p["d"] <= 0:
            raise ValueError("param='F' grazing needs d > 0")
        return float(p["F"] * p["d"] / m0)
    raise ValueError("param must be 'd' or 'F'")


# ---------------------------------------------------------------------------
# System 2: impact oscillator
# ---------------------------------------------------------------------------
def impact_params():
    """Default parameters of System 2.

    ``zeta = 0.05, F = 1, w = 2.5, d = 0.05, e = 0.8``: a stable period-1
    orbit with exactly one impact per period (impact at ``t = 1.17877`` with
    ``v- = 0.47157``; multipliers ``-0.4563 +- 0.5381 i``, modulus
    ``e exp(-zeta T) = 0.70553``).  Iterating the exact map for 80 periods
    from 9 initial states gives this orbit.
    """
    return dict(zeta=0.05, F=1.0, w=2.5, d=0.05, e=0.8)


def impact_rhs(t, y, p):
    """Free-flight field ``[v, -x - 2 zeta v + F cos(w t)]``."""
    x, v = float(y[0]), float(y[1])
    return np.array([v, -x - 2.0 * p["zeta"] * v + p["F"] * math.cos(p["w"] * t)])


def impact_jac(t, y, p):
    """``[[0, 1], [-1, -2 zeta]]``."""
    return np.array([[0.0, 1.0], [-1.0, -2.0 * p["zeta"]]])


def impact_surface(t, y, p):
    """Impact surface ``x - d`` (impact when it reaches 0 from below, v > 0)."""
    return float(y[0]) - p["d"]


def impact_reset(t, y, p):
    """Impact law ``(x, v) -> (x, -e v)``."""
    return np.array([float(y[0]), -p["e"] * float(y[1])])


def impact_reset_jac(t, y, p):
    """``diag(1, -e)``."""
    return np.array([[1.0, 0.0], [0.0, -p["e"]]])


def _impact_mode(p):
    return _LinearMode([[0.0, 1.0], [-1.0, -2.0 * p["zeta"]]], [0.0, 0.0], [0.0, p["F"]], p["w"])


def _impact_saltation(p, t, v_minus):
    """Saltation matrix of an impact at ``(t, (d, v_minus))``."""
    lm = _impact_mode(p)
    ym = np.array([p["d"], v_minus])
    yp_ = impact_reset(t, ym, p)
    return _saltation(lm.field(t, ym), lm.field(t, yp_), [1.0, 0.0], impact_reset_jac(t, ym, p))


def _impact_flow(p, t0, y0, duration):
    """Exact flow of System 2 over ``[t0, t0 + duration]`` with impacts.

    Returns ``(y_end, Phi, impacts)``, ``impacts`` = list of
    ``(time, pre-impact velocity)``.
    """
    lm = _impact_mode(p)
    T = _TWO_PI / p["w"]
    dt_max = T / _SAMPLES_PER_PERIOD
    t_end = t0 + duration
    t = float(t0)
    y = np.array(y0, dtype=float)
    Phi = np.eye(2)
    impacts = []
    d = p["d"]
    for _ in range(10000):
        nsamp = max(int(math.ceil((t_end - t) / dt_max)), 2)
        ts = np.linspace(t, t_end, nsamp + 1)[1:]
        Ys = lm.flow(t, y, ts)
        def gfun(tt):
            return lm.flow(t, y, tt)[0] - d
        bad = np.nonzero(Ys[:, 0] - d >= 0.0)[0]
        jmax = int(bad[0]) if bad.size else nsamp
        # Shallow impacts between grid points: check every local maximum of x
        # (downward zero of v) before the first sample found beyond the stop.
        vs = np.concatenate(([y[1]], Ys[:jmax, 1]))
        tt_all = np.concatenate(([t], ts[:jmax]))
        tc = None
        for m in np.nonzero((vs[:-1] > 0.0) & (vs[1:] <= 0.0))[0]:
            tm = brentq(lambda s_: lm.flow(t, y, s_)[1], tt_all[m], tt_all[m + 1],
                        xtol=_XTOL, rtol=_RTOL)
            if gfun(tm) >= 0.0:
                tc = _refine_root(gfun, float(tt_all[m]), tm)
                break
        if tc is None and bad.size:
            j = int(bad[0])
            a = t if j == 0 else float(ts[j - 1])
            b = float(ts[j])
            if a == t and gfun(a) >= 0.0:
                if y[1] > 0.0:
                    tc = t  # starts on the stop moving in: immediate impact
                else:
                    raise RuntimeError("orbit leaves the stop into x > d")
            else:
                tc = _refine_root(gfun, a, b)
        if tc is None:
            Phi = lm.expm(t_end - t) @ Phi
            y = lm.flow(t, y, t_end)
            break
        yc = lm.flow(t, y, tc)
        yc[0] = d
        if yc[1] <= 0.0:
            raise RuntimeError(f"grazing / non-transversal impact at t={tc!r}")
        Phi = lm.expm(tc - t) @ Phi
        Phi = _impact_saltation(p, tc, yc[1]) @ Phi
        impacts.append((tc, float(yc[1])))
        y = impact_reset(tc, yc, p)
        t = tc
        if t >= t_end:
            break
    else:  # pragma: no cover
        raise RuntimeError("too many impacts (chattering?)")
    return y, Phi, impacts


def impact_period_map(p, y, t0=0.0):
    """Exact stroboscopic map of System 2: ``(y(t0 + T), DP, impacts)``."""
    return _impact_flow(p, t0, y, _TWO_PI / p["w"])


def _impact_free_flight_ok(p, ti, v):
    """True if the flight from the post-impact state at ``ti`` stays in x < d for one period."""
    lm = _impact_mode(p)
    T = _TWO_PI / p["w"]
    d = p["d"]
    y0 = np.array([d, -p["e"] * v])
    ts = ti + np.linspace(0.0, T, 4 * _SAMPLES_PER_PERIOD + 1)[1:-1]
    Ys = lm.flow(ti, y0, ts)
    if np.any(Ys[:, 0] - d >= 0.0):
        return False
    # local maxima of x: downward zeros of v
    s = Ys[:, 1]
    idx = np.nonzero((s[:-1] > 0.0) & (s[1:] <= 0.0))[0]
    for j in idx:
        tm = brentq(lambda tt: lm.flow(ti, y0, tt)[1], ts[j], ts[j + 1], xtol=_XTOL, rtol=_RTOL)
        if lm.flow(ti, y0, tm)[0] - d >= 0.0:
            return False
    return True


def impact_orbit_candidates(p=None):
    """All solutions of the closed-form period-1 one-impact equations.

    With ``yp(t) = (xp, vp)`` the periodic free-flight response
    (``xp = Re(X exp(i w t))``, ``X = F / (1 - w**2 + 2 i zeta w)``) and
    ``Phi = expm(A T)`` the free-flight transition matrix over one period,
    an orbit leaving the stop at ``t_i`` with ``(d, -e v)`` and returning to
    ``(d, v)`` at ``t_i + T`` satisfies

        (I - Phi) z(t_i) + v (e2 + e Phi e2) = 0,    z = (d - xp(t_i), -vp(t_i)).

    Eliminating ``v`` (2x2 determinant with ``e2 + e Phi e2``) gives
    ``alpha + beta cos(w t_i) + gamma sin(w t_i) = 0``, solved explicitly;
    ``v`` then follows linearly.  Returns a list of dicts with ``phase``
    (``t_i`` in ``[0, T)``), ``velocity`` (pre-impact ``v``), ``physical``
    (``v > 0`` and free flight stays in ``x < d``), ``monodromy_post``
    (the monodromy sampled just after the impact, ``S Phi``), its
    ``multipliers`` and ``residual`` (of the two linear equations).
    """
    p = impact_params() if p is None else p
    lm = _impact_mode(p)
    w, e, d = p["w"], p["e"], p["d"]
    T = _TWO_PI / w
    Phi = lm.expm(T)
    X = lm.Y[0]  # complex amplitude of xp; vp = Re(i w X exp(i w t))
    IP = np.eye(2) - Phi
    q = np.array([0.0, 1.0]) + e * Phi[:, 1]
    # z(theta) = z0 + zc cos(theta) + zs sin(theta)
    # xp = Re(X) cos - Im(X) sin ; vp = -w Re(X) sin - w Im(X) cos
    z0 = np.array([d, 0.0])
    zc = np.array([-X.real, w * X.imag])
    zs = np.array([X.imag, w * X.real])

    def cross(a):
        return a[0] * q[1] - a[1] * q[0]

    alpha, beta, gamma = cross(IP @ z0), cross(IP @ zc), cross(IP @ zs)
    R = math.hypot(beta, gamma)
    out = []
    if R == 0.0 or abs(alpha) > R:
        return out
    phi = math.atan2(gamma, beta)
    ac = math.acos(max(-1.0, min(1.0, -alpha / R)))
    for th in sorted({(phi + ac) % _TWO_PI, (phi - ac) % _TWO_PI}):
        z = z0 + zc * math.cos(th) + zs * math.sin(th)
        rz = IP @ z
        # least-squares v from the two (consistent) equations
        v = -float(rz @ q) / float(q @ q)
        ti = th / w
        ok = v > 0.0 and _impact_free_flight_ok(p, ti, v)
        S = _impact_saltation(p, ti, v) if v != 0.0 else np.full((2, 2), np.nan)
        Mpost = S @ Phi
        out.append(dict(phase=ti, velocity=v, physical=bool(ok), monodromy_post=Mpost,
                        multipliers=_sorted_eigs(Mpost) if v != 0 else None,
                        residual=float(np.max(np.abs(rz + v * q)))))
    return out


def impact_orbit(p=None, t0=0.0, which="stable"):
    """Period-1 one-impact orbit of System 2 from the closed form.

    Among the physical solutions of ``impact_orbit_candidates`` the stable
    one is returned (``which="stable"``; if none is stable, the one of
    smallest spectral radius), or the other one (``which="unstable"``).

    Returns ``dict(point, multipliers, monodromy, impact_time,
    impact_velocity, saltation, residual, period)``: ``point`` is the
    state at ``t0`` (if the impact falls exactly on ``t0``, the pre-impact
    state ``(d, v-)``), ``impact_time`` in ``[t0, t0 + T)``, ``impact_velocity`` the
    pre-impact velocity ``v- > 0``, and ``monodromy =
    Phi(T - tau) S Phi(tau)`` with ``tau = impact_time - t0``.
    ``residual`` is ``|P(point) - point|`` for the exact period map.
    """
    p = impact_params() if p is None else p
    cands = [c for c in impact_orbit_candidates(p) if c["physical"]]
    if not cands:
        raise RuntimeError("no period-1 one-impact orbit for these parameters")
    cands.sort(key=lambda c: abs(c["multipliers"][0]))
    c = cands[0] if which == "stable" else cands[-1]
    lm = _impact_mode(p)
    T = _TWO_PI / p["w"]
    tau = (c["phase"] - t0) % T
    ti = t0 + tau
    v = c["velocity"]
    ypost = impact_reset(ti, np.array([p["d"], v]), p)  # post-impact state at ti
    # state at t0 + T (= t0 mod T) from the post-impact state at ti
    point = lm.flow(ti, ypost, t0 + T) if tau > 0 else np.array([p["d"], v])
    S = _impact_saltation(p, ti, v)
    M = lm.expm(T - tau) @ S @ lm.expm(tau)
    yT, DP, _imp = impact_period_map(p, point, t0)
    return dict(point=np.array(point), multipliers=_sorted_eigs(M), monodromy=M,
                impact_time=ti, impact_velocity=v, saltation=S, period=T,
                residual=float(np.max(np.abs(yT - point))),
                monodromy_map_diff=float(np.max(np.abs(DP - M))))


def impact_orbit_dop853(p, point, t0=0.0, rtol=1e-13, atol=1e-13):
    """Independent check of System 2 with ``solve_ivp(method='DOP853')``.

    Integrates one period from ``(t0, point)`` with a terminal event on
    ``x - d`` (direction +1), applies the reset and the saltation matrix at
    each impact and restarts; variational equations give the monodromy.
    Returns ``dict(image, monodromy, multipliers, impacts, point)`` with
    ``impacts`` = list of ``(time, pre-impact velocity)`` and ``point`` the
    one-step Newton correction of ``point``.
    """
    T = _TWO_PI / p["w"]
    z2, F, w, d = 2.0 * p["zeta"], p["F"], p["w"], p["d"]

    def rhs(t, z):
        P = z[2:].reshape(2, 2)
        J = np.array([[0.0, 1.0], [-1.0, -z2]])
        return np.concatenate(([z[1], -z[0] - z2 * z[1] + F * math.cos(w * t)], (J @ P).ravel()))

    def ev(t, z):
        return z[0] - d
    ev.terminal, ev.direction = True, 1
    def ev_min(t, z):
        return z[1]  # minima of x (upward zeros of v)
    ev_min.direction = 1
    def ev_max(t, z):
        return z[1]  # maxima of x (downward zeros of v)
    ev_max.direction = -1
    t_end = t0 + T
    t = float(t0)
    y = np.array(point, dtype=float)
    P = np.eye(2)
    impacts = []
    while t < t_end:
        sol = solve_ivp(rhs, (t, t_end), np.concatenate((y, P.ravel())), method="DOP853",
                        rtol=rtol, atol=atol, events=(ev, ev_min, ev_max), dense_output=True)
        if sol.status == 1:
            tc, z = float(sol.t_events[0][0]), sol.y_events[0][0]
        else:
            tc, z = None, sol.y[:, -1]
        # A shallow impact can fall inside one step: check the maxima of x.
        for tm, zm in zip(sol.t_events[2], sol.y_events[2], strict=False):
            if (tc is None or tm < tc) and zm[0] >= d:
                t_a = max([t] + [s_ for s_ in sol.t_events[1] if s_ < tm])
                tc = brentq(lambda tt: sol.sol(tt)[0] - d, t_a, tm, xtol=_XTOL, rtol=_RTOL)
                z = sol.sol(tc)
                break
        if tc is None:
            y, P = z[:2], z[2:].reshape(2, 2)
            break
        vm = float(z[1])
        P = _impact_saltation(p, tc, vm) @ z[2:].reshape(2, 2)
        y = impact_reset(tc, np.array([d, vm]), p)
        impacts.append((tc, vm))
        t = tc
    point = np.asarray(point, dtype=float)
    corrected = point + np.linalg.solve(P - np.eye(2), -(y - point))
    return dict(image=y, monodromy=P, multipliers=_sorted_eigs(P), impacts=impacts,
                point=corrected)


def impact_grazing(p=None, param="d"):
    """Parameter value at which the one-impact orbit's impact velocity vanishes.

    At zero impact velocity the reset is the identity, so the grazing orbit is
    the periodic free response ``xp(t) = Re(X exp(i w t))``,
    ``|X| = F / sqrt((1 - w**2)**2 + (2 zeta w)**2)``, touching ``x = d`` at
    its maximum.  Hence, exactly:

    * ``param="d"``: ``d* = |X|`` (impacting orbits exist for ``d < d*``);
    * ``param="F"``: ``F* = d sqrt((1 - w**2)**2 + (2 zeta w)**2)`` (``d > 0``;
      impacting for ``F > F*``).

    Behaviour approaching grazing (``d -> d*-``, other defaults fixed): the
    impact velocity of the grazing branch goes to zero linearly,
    ``v- ~ C (d* - d)`` (``C ~ 3.412`` for the defaults), and the saltation entry
    ``S21 = (a+ + e a-)/v-`` diverges like ``1/v-``.  Since ``det M =
    e**2 exp(-2 zeta T)`` is fixed, one multiplier diverges like
    ``1/(d* - d)`` (negative real, for the defaults) and the other tends to
    zero: the period-1 orbit loses stability (period doubling, multiplier
    through -1) before grazing is reached.  This is the trace of the
    square-root (Nordmark) singularity of the impact map, whose Jacobian
    ``d v+ / d x-`` scales like ``1/v-``.  Numbers for the defaults:
    ``d* = 0.1902605976617976``, ``F*`` (at ``d = 0.05``) ``=
    0.2627974505203580``; at ``d* - 1e-2, 1e-3, 1e-4``: ``v- = 3.408e-2,
    3.412e-3, 3.412e-4`` and leading multiplier ``-31.29, -325.6, -3268.6``.
    The stable one-impact orbit exists for ``d`` in ``(-0.96206, 0.0779433)``:
    it is born at a saddle-node near ``d = -0.9620594`` (together with an
    unstable one-impact orbit that stays physical up to ``d ~ -0.4``) and
    loses stability at a period-doubling (multiplier -1) at
    ``d = 0.07794327472146``; on ``(0.0779433, d*)`` the one-impact orbit
    exists but is unstable.  Between those two points its multipliers are a
    complex pair of modulus ``e exp(-zeta T)`` until shortly before the flip.
    """
    p = impact_params() if p is None else p
    w, z = p["w"], p["zeta"]
    den = math.hypot(1.0 - w * w, 2.0 * z * w)
    if param == "d":
        return p["F"] / den
    if param == "F":
        if p["d"] <= 0:
            raise ValueError("param='F' grazing needs d > 0")
        return p["d"] * den
    raise ValueError("param must be 'd' or 'F'")


# ---------------------------------------------------------------------------
if __name__ == "__main__":
    import time

    np.set_printoptions(precision=16)
    t_start = time.perf_counter()

    p1 = oscillator_params()
    print("System 1 params:", p1)
    o1 = oscillator_orbit(p1)
    print("  point        :", repr(o1["point"]))
    print("  multipliers  :", o1["multipliers"], " |mu| =", np.abs(o1["multipliers"]))
    print("  monodromy    :", o1["monodromy"].tolist())
    print("  residual     : {:.3e}".format(o1["residual"]))
    for c in o1["crossings"]:
        print("  crossing     : t=%.16f surface=%d dir=%+d" % c)
    c1 = oscillator_orbit_dop853(p1, o1["point"])
    print("  DOP853: |image-point| = {:.3e}, |point diff| = {:.3e}, |M diff| = {:.3e}, "
          "|mu diff| = {:.3e}, |t_cross diff| = {:.3e}".format(
              np.max(np.abs(c1["image"] - o1["point"])),
              np.max(np.abs(c1["point"] - o1["point"])),
              np.max(np.abs(c1["monodromy"] - o1["monodromy"])),
              np.max(np.abs(c1["multipliers"] - o1["multipliers"])),
              max(abs(a[0] - b[0]) for a, b in zip(c1["crossings"], o1["crossings"], strict=False))))
    dg = oscillator_grazing(p1, "d")
    Fg = oscillator_grazing(p1, "F")
    print("  grazing d* = {:.16f}   grazing F* (d={:.2f}) = {:.16f}".format(dg, p1["d"], Fg))
    for dd in (dg - 1e-3, dg + 1e-3):
        q = dict(p1, d=dd)
        oq = oscillator_orbit(q)
        n1 = sum(1 for c in oq["crossings"] if c[1] == 1)
        print("  d = d* %+.0e: crossings of x=d per period = %d, |mu| = %s"
              % (dd - dg, n1, np.abs(oq["multipliers"])))

    p2 = impact_params()
    print("System 2 params:", p2)
    o2 = impact_orbit(p2)
    print("  point        :", repr(o2["point"]))
    print("  impact time  : {:.16f}   impact velocity v- = {:.16f}".format(o2["impact_time"], o2["impact_velocity"]))
    print("  multipliers  :", o2["multipliers"], " |mu| =", np.abs(o2["multipliers"]))
    print("  monodromy    :", o2["monodromy"].tolist())
    print("  saltation    :", o2["saltation"].tolist())
    print("  det M = {:.16f}  vs e^2 exp(-2 zeta T) = {:.16f}".format(
        np.linalg.det(o2["monodromy"]), p2["e"] ** 2 * math.exp(-2 * p2["zeta"] * o2["period"])))
    print("  exact-map residual = {:.3e}, |DP - M| = {:.3e}".format(o2["residual"], o2["monodromy_map_diff"]))
    c2 = impact_orbit_dop853(p2, o2["point"])
    print("  DOP853: |image-point| = {:.3e}, |point diff| = {:.3e}, |M diff| = {:.3e}, "
          "|mu diff| = {:.3e}, |t_i diff| = {:.3e}, |v- diff| = {:.3e}".format(
              np.max(np.abs(c2["image"] - o2["point"])),
              np.max(np.abs(c2["point"] - o2["point"])),
              np.max(np.abs(c2["monodromy"] - o2["monodromy"])),
              np.max(np.abs(c2["multipliers"] - o2["multipliers"])),
              abs(c2["impacts"][0][0] - o2["impact_time"]),
              abs(c2["impacts"][0][1] - o2["impact_velocity"])))
    dg2 = impact_grazing(p2, "d")
    Fg2 = impact_grazing(p2, "F")
    print("  grazing d* = {:.16f}   grazing F* (d={:.2f}) = {:.16f}".format(dg2, p2["d"], Fg2))
    for eps in (1e-2, 1e-3, 1e-4):
        q = dict(p2, d=dg2 - eps)  # grazing branch (smallest physical v-)
        cs = [c for c in impact_orbit_candidates(q) if c["physical"]]
        cs.sort(key=lambda c: c["velocity"])
        c = cs[0]
        print("  d = d* - {:.0e}: v- = {:.6e}, multipliers = {}".format(eps, c["velocity"], c["multipliers"]))
    print("elapsed %.2f s" % (time.perf_counter() - t_start))
