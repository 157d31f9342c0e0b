"""The constant-speed kernel's Lyapunov tangent: the variational equations of the discrete RK4
map that the sweep's largest exponent rides on."""

import numpy as np

import ridechaos as rc


def test_rk4_tangent_step_is_the_derivative_of_the_rk4_step():
    """The sweep's Lyapunov tangent: one RK4 step's tangent map applied to a vector is the
    directional derivative of the step (central differences), for every force law, with the
    active gains and with unilateral tyres near and off the road; its state part is the step's
    own numbers, bit for bit."""
    from ridechaos.integrate._api import _pack_vehicles
    from ridechaos.model._equations import (
        _accelerations_tangent_called,
        accelerations_tangent,
        rk4_step,
        rk4_tangent_step,
    )

    rng = np.random.default_rng(11)
    road = (0.002, 0.003, 0.004, 0.2, -0.001, -0.0015, -0.002, -0.1)  # zf1, zf2, zf4, zfd, ...
    zf1, zf2, zf4, zfd, zr1, zr2, zr4, zrd = road
    cases = [(rc.Vehicle(force_law=law, c_f2u=800.0, c_r2d=200.0), None) for law in rc.FORCE_LAWS]
    cases.append((rc.Vehicle(c_f2u=800.0), rc.ActiveForces(rng.normal(0, 500, size=(2, 8)))))
    lifted = 0
    for veh, active in cases:
        p, fast, act = _pack_vehicles(veh, 1, active)
        pt = np.ascontiguousarray(p.T)
        t_f = veh.static_compressions()[2]  # the front tyre's static compression
        for _ in range(60):
            y = rng.normal(0, [0.02, 0.3, 0.05, 0.3, 0.01, 0.5, 0.01, 0.5])
            y[4] += t_f * rng.choice([0.0, 1.0, 1.5])  # near and beyond lift-off
            v = rng.normal(0, 1.0, 8)
            h = 1e-3

            def step(yy, pt=pt, fast=fast, act=act, h=h):
                return np.array(rk4_step(pt, 0, fast, act, *yy, h, zf1, zf2, zf2, zf4, zfd, zfd,
                                         zfd, zfd, zr1, zr2, zr2, zr4, zrd, zrd, zrd, zrd))  # fmt: skip

            r = np.array(rk4_tangent_step(accelerations_tangent, pt, 0, fast, act, *y, *v, h,
                                          *road))  # fmt: skip
            called = rk4_tangent_step(_accelerations_tangent_called, pt, 0, fast, act, *y, *v,
                                      h, *road)  # fmt: skip
            assert np.array_equal(r, np.array(called))
            assert np.array_equal(r[:8], step(y))
            eps = 1e-7
            fd = (step(y + eps * v) - step(y - eps * v)) / (2 * eps)
            # a step whose stages cross a kink (damper side, tyre lift-off) has no derivative
            if not np.allclose(r[8:], fd, rtol=1e-5, atol=1e-5 * np.max(np.abs(fd))):
                fd2 = (step(y + 0.1 * eps * v) - step(y - 0.1 * eps * v)) / (0.2 * eps)
                assert not np.allclose(fd, fd2, rtol=1e-6, atol=1e-6 * np.max(np.abs(fd)))
                continue
            lifted += int(veh.force_law == "preloaded" and y[4] - zf1 > t_f)
            np.testing.assert_allclose(r[8:], fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))
    assert lifted > 10
