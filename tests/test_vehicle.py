"""Vehicle presets and bump / rebound stops."""

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import ridechaos as rc
from ridechaos.integrate._api import _pack_vehicles
from ridechaos.model import CHRONO_STOP_TABLE, VEHICLE_PRESETS, vehicle_preset
from ridechaos.model._equations import forces_along


def _suspension_forces(veh, d):
    """``(F_f, F_r)`` with both suspensions extended by ``d`` (m; negative: compressed) from
    the static position, by lowering / raising the body with the wheels held."""
    y = np.zeros((d.size, 8))
    y[:, 0] = d
    p, fast, act = _pack_vehicles(veh, 1, None)
    out = np.empty((d.size, 6))
    z = np.zeros(d.size)
    forces_along(np.ascontiguousarray(p.T), fast, act, y, z, z, z, z, out)
    return out[:, 0], out[:, 1]


def test_stop_force_is_zero_inside_the_clearance_and_monotone_beyond():
    free = vehicle_preset("passenger-car", stop_jounce=np.inf, stop_rebound=np.inf)
    car = vehicle_preset("passenger-car")
    d = np.linspace(-0.16, 0.16, 3201)
    f_car, r_car = _suspension_forces(car, d)
    f_free, r_free = _suspension_forces(free, d)
    stop_f, stop_r = f_car - f_free, r_car - r_free
    inside = (d > -car.stop_jounce) & (d < car.stop_rebound)
    assert np.all(stop_f[inside] == 0) and np.all(stop_r[inside] == 0)
    jounce, rebound = d <= -car.stop_jounce, d >= car.stop_rebound
    # in compression the stop pushes body and wheel apart (negative tension), growing with it
    assert np.all(stop_f[jounce] <= 0) and np.all(np.diff(-stop_f[jounce][::-1]) >= 0)
    assert np.all(stop_f[rebound] >= 0) and np.all(np.diff(stop_f[rebound]) >= 0)
    assert np.max(-stop_f) > 1e5 and np.max(stop_f) > 1e4
    # and it is the shape-preserving interpolation of the published table
    x, f = np.array(CHRONO_STOP_TABLE).T
    over = -d[jounce] - car.stop_jounce
    mask = over <= x[-1]
    want = PchipInterpolator(x, f)(over[mask])
    np.testing.assert_allclose(-stop_f[jounce][mask], want, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(stop_r, stop_f, rtol=0, atol=1e-9)  # front and rear alike


def test_stop_table_knots_are_hit_exactly():
    car = vehicle_preset("passenger-car")
    x, f = np.array(CHRONO_STOP_TABLE).T
    fs, _ = _suspension_forces(car, -(car.stop_jounce + x[1:]))
    fs0, _ = _suspension_forces(vehicle_preset("passenger-car", stop_jounce=np.inf),
                                -(car.stop_jounce + x[1:]))  # fmt: skip
    np.testing.assert_allclose(fs0 - fs, f[1:], rtol=1e-12)


@pytest.mark.parametrize("name", list(VEHICLE_PRESETS))
def test_static_equilibrium_holds_with_every_preset(name):
    veh = vehicle_preset(name)
    road = rc.HumpField(h=0.0)
    ds = rc.strobe_sweep([rc.kmh_to_ms(40.0)], veh, road,
                         rc.Numerics(transient=1.0, periods=20))  # fmt: skip
    assert int(ds["status"].values[0]) == 0
    assert np.max(np.abs(ds["section"].values)) < 1e-12


def test_passenger_car_runs_twelve_cm_paper_humps_on_its_stops():
    """The paper's model leaves the physical range on 12 cm humps at 30 km/h; the physical car
    runs to the end with its bump stops taking the blows."""
    road = rc.HumpField(h=0.12)
    num = rc.Numerics(transient=10.0, periods=20)
    v = rc.kmh_to_ms(30.0)
    paper = rc.strobe_sweep([v], rc.Vehicle(), road, num)
    assert int(paper["status"].values[0]) == 1
    worst = {}
    for stops in (True, False):
        car = vehicle_preset("passenger-car") if stops else vehicle_preset(
            "passenger-car", stop_jounce=np.inf, stop_rebound=np.inf)  # fmt: skip
        hist = rc.simulate_history(v, car, road, num, decimate=4)
        assert hist.attrs["status"] == "ok"
        y = hist["state"].values
        d_f = y[:, 0] - car.l_f * np.sin(y[:, 2]) - y[:, 4]
        d_r = y[:, 0] + car.l_r * np.sin(y[:, 2]) - y[:, 6]
        worst[stops] = (max(-d_f.min(), -d_r.min()), max(d_f.max(), d_r.max()))
    car = vehicle_preset("passenger-car")
    # the 45-degree ramps throw the wheels up: the stops engage in jounce and in rebound ...
    assert worst[True][0] > car.stop_jounce and worst[True][1] > car.stop_rebound
    # ... and hold them: about 60 mm into the bumper, 5 cm less travel than without stops
    assert worst[True][0] < car.stop_jounce + 0.07
    assert worst[True][0] < worst[False][0] - 0.04


def test_vehicle_rejects_bad_stops_and_round_trips_through_json():
    with pytest.raises(ValueError, match="stop_jounce"):
        rc.Vehicle(stop_jounce=0.0)
    with pytest.raises(ValueError, match="stop_table"):
        rc.Vehicle(stop_table=((0.0, 0.0), (0.01, 100.0), (0.005, 200.0)))
    car = vehicle_preset("passenger-car")
    again = rc.Vehicle(**json.loads(json.dumps(car.to_dict())))
    assert again == car
    free = rc.Vehicle(**json.loads(json.dumps(rc.Vehicle().to_dict())))
    assert free == rc.Vehicle() and not free.has_stops


def test_orbit_tools_take_the_passenger_car():
    """Newton on the stroboscopic map with the passenger car (linear damped tyres that leave
    the road on 50 mm humps): the orbit of the constant-speed kernel's map is where a 60 s run
    from rest ends up, and stable. That kernel's steps straddle the touchdowns, where the tyre
    force jumps, so its map is only first-order accurate there; the orbit tools' own map (steps
    cut at the switches, the saltation at touchdown) is 1e-8 from 4096 steps at 256."""
    from ridechaos.analysis import halfcar_orbit

    car = vehicle_preset("passenger-car")
    road = rc.HumpField(h=0.05)
    v = rc.kmh_to_ms(40.0)
    orb = halfcar_orbit(v, car, road)
    assert orb.converged and max(abs(m) for m in orb.multipliers) < 1
    assert orb.events["lift_off_front"] == orb.events["lift_off_rear"] == 1
    plain = halfcar_orbit(v, car, road, split=False)
    sec = rc.strobe_sweep([v], car, road, rc.Numerics(periods=2))["section"].values[0, -1]
    scale = np.max(np.abs(orb.point))
    assert np.max(np.abs(sec - plain.point)) / scale < 1e-12
    fine = halfcar_orbit(v, car, road, rc.Numerics(steps_per_period=4096))
    coarse_error = np.max(np.abs(plain.point - fine.point)) / scale
    assert 1e-5 < coarse_error < 1e-3
    assert np.max(np.abs(orb.point - fine.point)) / scale < 1e-7


def test_vehicle_flag_and_config_preset(tmp_path):
    def run(*args):
        res = subprocess.run([sys.executable, "-m", "ridechaos", "simulate", "--speed", "40",
                              "--transient", "1", "--periods", "5", "--no-files", "--json",
                              *args], capture_output=True, text=True, check=True)  # fmt: skip
        return json.loads(res.stdout)["configuration"]["vehicle"]

    car = run("--vehicle", "passenger-car")
    assert car["m_b"] == 1200.0 and car["stop_jounce"] == 0.07
    assert run("--vehicle", "passenger-car", "--m-b", "1500")["m_b"] == 1500.0
    assert run()["stop_jounce"] is None and run()["m_b"] == 1180.0
    cfg = tmp_path / "c.toml"
    cfg.write_text('[vehicle]\npreset = "passenger-car"\nm_b = 1300.0\n')
    got = run("--config", str(cfg))
    assert got["m_b"] == 1300.0 and got["k_f1"] == 420e3
    assert run("--config", str(cfg), "--m-b", "1400")["m_b"] == 1400.0


def test_stop_engagement_splits_the_step_and_keeps_4th_order():
    """A 20 cm x 3 m cosine hump at 10 km/h drives the passenger car into its bump and rebound
    stops without lifting a tyre (dampers made symmetric: no kink there). The force's slope
    jumps where a stop engages; the path ends a step there, so halving the step still divides
    the error by about 16 (without the split: 1st to 2nd order, errors 10-100 times larger)."""
    from ridechaos import road as R
    from ridechaos.integrate._roads import road_runs

    car = vehicle_preset("passenger-car", c_f2d=3000.0, c_f2u=3000.0, c_r2u=3000.0,
                         c_r2d=3000.0)  # fmt: skip
    road = R.humps("cosine", 0.2, 3.0, count=1, run_in=1.0, run_out=1.0, dx=0.05)
    v = rc.kmh_to_ms(10.0)
    finals = []
    for step in (2e-3, 1e-3, 5e-4, 2.5e-5):
        ds = road_runs(road, [v], car, settle=0.3, max_step=step, record_rate=1 / 0.008)
        n = int(ds["n_samples"].values[0])
        y = ds["state"].values[0, :n]
        d_f = y[:, 0] - car.l_f * np.sin(y[:, 2]) - y[:, 4]
        assert -d_f.min() > car.stop_jounce and d_f.max() > car.stop_rebound
        finals.append(ds["final_state"].values[0])
    errs = [np.max(np.abs(f - finals[-1])) for f in finals[:-1]]
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(order > 3.6), (errs, order)
