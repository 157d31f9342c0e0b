"""Criticality of a map's period doubling and Neimark-Sacker (torus) bifurcation: the
normal-form coefficients of Kuznetsov's *Elements of Applied Bifurcation Theory* (ch. 4-5),
as MatCont and BifurcationKit give them.

At a fixed point ``y`` of a map ``P`` with Jacobian ``A``, write the map's Taylor series
``P(y + x) - y = A x + B(x, x) / 2 + C(x, x, x) / 6 + ...``; ``q`` is the critical
eigenvector (unit Euclidean length) and ``w`` the left one, normalised by ``w . q = 1``.

- Period doubling (``A q = -q``): the map on its centre manifold is ``eta -> -eta + c eta^3``
  with ``c = w.C(q,q,q) / 6 - w.B(q, (A - I)^-1 B(q,q)) / 2``. For ``c > 0`` the doubling is
  *supercritical*: a stable period-2 orbit is born on the side where the fixed point is
  unstable; for ``c < 0`` *subcritical*: an unstable period-2 orbit exists on the stable side.
- Neimark-Sacker (``A q = e^{i theta} q``): ``z -> e^{i theta} z (1 + d |z|^2)`` with
  ``d = e^{-i theta} / 2 [w.C(q,q,qbar) + 2 w.B(q, (I - A)^-1 B(q,qbar))
  + w.B(qbar, (e^{2 i theta} I - A)^-1 B(q,q))]``; its real part ``a`` is the first Lyapunov
  coefficient. For ``a < 0`` the bifurcation is *supercritical* (a stable invariant circle, a
  torus of the flow, is born); for ``a > 0`` subcritical.

The second and third derivatives come from differences of the map's exact Jacobian ``M``
(one order of differencing less than differences of ``P``), extrapolated (Richardson) from
steps ``eps`` and ``2 eps``: their error is ``O(eps^4)`` plus rounding, about 1e-9 relative
with the default step. The coefficient's value depends on the coordinates (``q`` has unit
length in the state's own units); its sign does not.
"""

from __future__ import annotations

import numpy as np


def _jac(evaluate, y, p):
    return np.asarray(evaluate(y, p)[1], dtype=float)


def _d1(evaluate, y, p, u, eps):
    """``d M / d y . u`` by central differences, Richardson-extrapolated."""

    def c(e):
        return (_jac(evaluate, y + e * u, p) - _jac(evaluate, y - e * u, p)) / (2 * e)

    return (4 * c(eps) - c(2 * eps)) / 3


def _d2(evaluate, y, p, u, m0, eps):
    """``d^2 M / d y^2 . (u, u)`` by second differences, Richardson-extrapolated."""

    def c(e):
        return (_jac(evaluate, y + e * u, p) - 2 * m0 + _jac(evaluate, y - e * u, p)) / e**2

    return (4 * c(eps) - c(2 * eps)) / 3


def _eig(a, target):
    """The eigenvalue of ``a`` nearest ``target``, its right eigenvector (unit length) and its
    left eigenvector ``w`` with ``w . q = 1``."""
    mu, vr = np.linalg.eig(a)
    i = int(np.argmin(np.abs(mu - target)))
    q = vr[:, i] / np.linalg.norm(vr[:, i])
    mul, vl = np.linalg.eig(a.T)
    j = int(np.argmin(np.abs(mul - mu[i])))
    w = vl[:, j] / (vl[:, j] @ q)
    return mu[i], q, w


def normal_form(evaluate, y, p, kind: str, *, eps: float | None = None) -> dict:
    """The normal-form coefficient of a located ``period-doubling`` or ``torus`` of the map
    ``evaluate(y, p) -> (P(y), M, ...)`` at its fixed point ``y``.

    Returns ``{"coefficient": float, "criticality": "supercritical" | "subcritical" |
    "degenerate", "multiplier": [re, im]}``; ``degenerate`` when the coefficient is zero to
    the differences' accuracy. ``eps`` is the differencing step along the unit eigenvector
    (default ``1e-3 (1 + max |y|)``)."""
    y = np.asarray(y, dtype=float)
    a = _jac(evaluate, y, p)
    n = y.size
    eps = 1e-3 * (1.0 + float(np.max(np.abs(y)))) if eps is None else float(eps)
    eye = np.eye(n)
    if kind == "period-doubling":
        mu, q, w = _eig(a, -1.0)
        q, w = q.real, w.real
        d1 = _d1(evaluate, y, p, q, eps)
        b_qq = d1 @ q
        c_qqq = _d2(evaluate, y, p, q, a, eps) @ q
        coef = float(w @ c_qqq / 6.0 - w @ (d1 @ np.linalg.solve(a - eye, b_qq)) / 2.0)
        scale = float(abs(w @ c_qqq) / 6.0 + abs(w @ (d1 @ np.linalg.solve(a - eye, b_qq))) / 2.0)
        sign = 1.0
    elif kind == "torus":
        mus = np.linalg.eigvals(a)
        upper = mus[mus.imag > 0]
        if upper.size == 0:
            raise ValueError("no complex pair of multipliers at this point")
        mu, q, w = _eig(a, upper[np.argmin(np.abs(np.abs(upper) - 1.0))])
        qr, qi = q.real, q.imag
        dr, di = _d1(evaluate, y, p, qr, eps), _d1(evaluate, y, p, qi, eps)
        drr = _d2(evaluate, y, p, qr, a, eps)
        dii = _d2(evaluate, y, p, qi, a, eps)
        dpp = _d2(evaluate, y, p, (qr + qi) / np.sqrt(2), a, eps)
        dmm = _d2(evaluate, y, p, (qr - qi) / np.sqrt(2), a, eps)
        dri = (dpp - dmm) / 2.0  # d^2 M (qr, qi), by polarisation

        def b(u_is_q, v):  # B(q, v) or B(qbar, v)
            return (dr + 1j * di) @ v if u_is_q else (dr - 1j * di) @ v

        d2q = drr - dii + 2j * dri  # d^2 M (q, q)
        qb = q.conj()
        theta = np.angle(mu)
        t1 = w @ (d2q @ qb)
        t2 = 2 * (w @ b(True, np.linalg.solve(eye - a, b(True, qb))))
        t3 = w @ b(False, np.linalg.solve(np.exp(2j * theta) * eye - a, b(True, q)))
        d = np.exp(-1j * theta) / 2 * (t1 + t2 + t3)
        coef = float(d.real)
        scale = float(abs(t1) + abs(t2) + abs(t3)) / 2
        sign = -1.0
    else:
        raise ValueError(f"kind must be 'period-doubling' or 'torus', got {kind!r}")
    if abs(coef) <= 1e-7 * max(scale, 1e-300) or coef == 0:
        crit = "degenerate"
    else:
        crit = "supercritical" if sign * coef > 0 else "subcritical"
    return {"coefficient": coef, "criticality": crit,
            "multiplier": [float(np.real(mu)), float(np.imag(mu))]}
