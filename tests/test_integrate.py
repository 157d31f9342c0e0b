"""Integrators: order of convergence, agreement with DOP853, batching, status, passes."""

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import rel_err

import ridechaos as rc

SYMMETRIC_DAMPER = dict(c_f2d=500.0, c_r2d=500.0)  # no kink in the damper law: a smooth problem


def _fitted_order(ns, errs):
    return -np.polyfit(np.log(ns), np.log(errs), 1)[0]


def test_rk4_order_four_at_constant_speed():
    """Error of y(t) on the humps against N: slope 4 (the road's corners are handled)."""
    veh = rc.Vehicle(**SYMMETRIC_DAMPER)
    v = rc.kmh_to_ms(54.2)
    ref = rc.strobe_sweep([v], veh, numerics=rc.Numerics(steps_per_period=4096, transient=2.0,
                                                          periods=4))["section"].values[0]
    ns = np.array([32, 64, 128, 256])
    errs = []
    for n in ns:
        sec = rc.strobe_sweep([v], veh, numerics=rc.Numerics(steps_per_period=int(n),
                                                             transient=2.0, periods=4))
        errs.append(np.max(rel_err(sec["section"].values[0], ref)))
    assert abs(_fitted_order(ns, errs) - 4.0) < 0.3, errs


def test_rk4_order_four_at_variable_speed():
    """Steps split at the corners keep 4th order although corners do not fall on steps."""
    veh = rc.Vehicle(**SYMMETRIC_DAMPER)
    prof = rc.PaperPass("accelerate", k=1.0)
    duration = 2.0

    def final(n):
        h = rc.simulate_history(prof, veh, numerics=rc.Numerics(steps_per_period=n),
                                decimate=10**9, duration=duration)  # fmt: skip
        return h["final_state"].values

    ref = final(2048)
    ns = np.array([32, 64, 128])
    errs = [np.max(np.abs(final(int(n)) - ref) / np.abs(ref).max()) for n in ns]
    assert abs(_fitted_order(ns, errs) - 4.0) < 0.35, errs


@pytest.mark.parametrize("law", rc.FORCE_LAWS)
def test_rk4_agrees_with_dop853_on_the_section(law, short):
    veh = rc.Vehicle(force_law=law)
    v = rc.kmh_to_ms(54.2)
    sec = rc.strobe_sweep([v], veh, numerics=short)["section"].values[0]
    ref = rc.reference_section(v, veh, numerics=short)
    amplitude = np.max(np.abs(ref), axis=0)
    assert np.all(np.abs(sec - ref).max(axis=0) <= 1e-4 * amplitude)


def test_rk4_agrees_with_dop853_on_a_pass():
    prof = rc.PaperPass("decelerate")
    t_eval = np.linspace(0.25, 2.0, 8)
    hist = rc.simulate_history(prof, numerics=rc.Numerics(steps_per_period=256), decimate=1,
                               duration=2.0)  # fmt: skip
    ours = np.array([hist["state"].values[np.argmin(np.abs(hist["time"].values - t))]
                     for t in t_eval])  # fmt: skip
    times = np.array([hist["time"].values[np.argmin(np.abs(hist["time"].values - t))]
                      for t in t_eval])  # fmt: skip
    ref = rc.reference_solve(prof, times)
    assert np.all(rel_err(ours, ref) < 1e-4)


def test_batched_kernel_equals_single_runs_bit_for_bit(short):
    speeds = rc.kmh_to_ms(np.linspace(30.0, 100.0, 37))  # more than one block of lanes
    batch = rc.strobe_sweep(speeds, numerics=short)
    for i in (0, 5, 31, 32, 36):
        single = rc.strobe_sweep(speeds[i : i + 1], numerics=short)
        assert np.array_equal(batch["section"].values[i], single["section"].values[0])
        assert np.array_equal(batch["final_state"].values[i], single["final_state"].values[0])


def test_several_transients_in_one_run_equal_separate_runs_bit_for_bit(short):
    """One run recording after 0.5 s, 1 s and 2 s of transient gives, for each, exactly the
    sections, exponents' stretches, final states and classes of a run with that transient
    alone (sweeps of 37 speeds: more than one block of lanes, with shadows)."""
    speeds = rc.kmh_to_ms(np.linspace(30.0, 100.0, 37))
    shared = rc.analysis.constant_sweeps(speeds, (2.0, 0.5, 1.0), numerics=short, chunk=20)
    for t, ds in zip((2.0, 0.5, 1.0), shared, strict=True):
        alone = rc.analysis.constant_sweep(speeds, numerics=short.replace(transient=t))
        for name in ("section", "log_stretch", "final_state", "status", "first_period",
                     "section_time", "lle", "motion_class"):  # fmt: skip
            assert np.array_equal(ds[name].values, alone[name].values), (t, name)
        assert ds.attrs["configuration"] == alone.attrs["configuration"]
    # the windows differ: the 0.5 s record starts 1.5 s of periods before the 2 s one
    assert not np.array_equal(shared[0]["section"].values, shared[1]["section"].values)


def test_sequential_chains_in_lockstep_equal_separate_sweeps_bit_for_bit(short):
    """The down and up quasi-static chains run as lanes of one kernel call per step give each
    chain's own sweep exactly (each speed from its own chain's previous final state)."""
    from ridechaos.analysis import constant_sweep, sequential_sweeps

    speeds = rc.kmh_to_ms(np.array([30.0, 47.5, 61.0, 82.0, 100.0]))
    both = sequential_sweeps(speeds, ("down", "up"), numerics=short)
    for mode, ds in zip(("down", "up"), both, strict=True):
        alone = constant_sweep(speeds, numerics=short, mode=mode)
        for name in ("speed", "section", "log_stretch", "final_state", "status", "lle",
                     "motion_class"):  # fmt: skip
            assert np.array_equal(ds[name].values, alone[name].values), (mode, name)
    # a chain carries its own state: the down chain's 61 km/h starts from its 82 km/h
    assert not np.array_equal(both[0]["section"].values[2], both[1]["section"].values[2])



    from ridechaos.integrate import run_strobe

    vehicles = [rc.Vehicle(k_f2=k) for k in (30000.0, 36952.0, 45000.0)]
    v = np.full(3, rc.kmh_to_ms(60.0))
    sec, _, status, _, _ = run_strobe(v, vehicles, numerics=short)
    assert np.all(status == 0)
    for i, veh in enumerate(vehicles):
        alone = rc.strobe_sweep(v[:1], veh, numerics=short)["section"].values[0]
        assert np.array_equal(sec[i], alone)
    assert not np.array_equal(sec[0], sec[2])


def test_a_diverged_trajectory_does_not_stop_the_others(short):
    speeds = rc.kmh_to_ms(np.array([40.0, 50.0, 60.0]))
    y0 = np.zeros((3, 8))
    y0[1, 0], y0[1, 1] = 0.9, 80.0  # flung upwards: leaves the physical range at once
    ds = rc.strobe_sweep(speeds, numerics=short, y0=y0)
    assert ds["status"].values.tolist() == [rc.Status.OK, rc.Status.DIVERGED, rc.Status.OK]
    assert np.all(np.isnan(ds["section"].values[1]))
    ok = rc.strobe_sweep(speeds[[0, 2]], numerics=short)
    np.testing.assert_array_equal(ds["section"].values[[0, 2]], ok["section"].values)


def test_sample_times_and_dataset(short):
    speeds = rc.kmh_to_ms(np.array([37.5, 67.2]))
    ds = rc.strobe_sweep(speeds, numerics=short)
    period = 1.0 / speeds
    n0 = np.ceil(short.transient / period)
    np.testing.assert_allclose(ds["section_time"].values[:, 0], n0 * period)
    assert ds["section"].dims == ("speed", "sample", "variable")
    assert list(ds["variable"].values) == list(rc.STATE_NAMES)
    cfg = json.loads(ds.attrs["configuration"])
    assert cfg["vehicle"]["k_f2"] == 36952.0 and cfg["numerics"]["periods"] == short.periods
    assert ds.attrs["ridechaos_version"] == rc.__version__


def test_history_path_matches_strobe_kernel(short):
    v = rc.kmh_to_ms(54.2)
    sec = rc.strobe_sweep([v], numerics=short)
    hist = rc.simulate_history(v, numerics=short)
    n0 = int(sec["first_period"].values[0])
    # the history's hump-start section is y(nT) for n = 1, 2, ...
    np.testing.assert_allclose(hist["section"].values[n0 - 1 : n0 - 1 + short.periods],
                               sec["section"].values[0], rtol=0, atol=1e-12)  # fmt: skip


_MEMORY_PROBE = """
import resource, numpy as np, ridechaos as rc
def peak():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # MiB
speeds = np.linspace(5.0, 30.0, 256)
rc.strobe_sweep(speeds, numerics=rc.Numerics(steps_per_period=16, periods=5, transient=1.0))
before = peak()
rc.strobe_sweep(speeds, numerics=rc.Numerics(steps_per_period=2048, periods=5, transient=10.0))
print(before, peak())
"""


def test_memory_does_not_grow_with_steps():
    """256 trajectories x about 2.5e5 steps: stored states would take 4 GiB; the peak resident
    memory of a fresh process must not grow by more than 64 MiB over a 16-step run."""
    out = subprocess.run([sys.executable, "-c", _MEMORY_PROBE], capture_output=True, text=True,
                         check=True)  # fmt: skip
    before, after = map(float, out.stdout.split())
    assert after - before < 64.0, (before, after)


@pytest.mark.parametrize("direction", ["accelerate", "decelerate"])
def test_pass_sections_at_each_hump_start(direction):
    prof = rc.PaperPass(direction)
    ds = rc.simulate_pass(prof)
    assert ds.attrs["status"] == "ok"
    n = ds.sizes["sample"]
    travel = prof.position(prof.duration)
    assert n == int(np.floor(travel))  # one sample per hump start reached after t = 0
    # the sample's speed is the profile's at the moment the front axle is at s = n L_p
    t = ds["section_time"].values
    np.testing.assert_allclose(ds["section_speed"].values, prof(t), rtol=1e-12)
    np.testing.assert_allclose(prof.position(t), np.arange(1, n + 1), atol=1e-9)
    v = ds["section_speed_kmh"].values
    assert np.all(np.diff(v) > 0) if direction == "accelerate" else np.all(np.diff(v) < 0)


def test_bad_numerics_raise():
    with pytest.raises(ValueError, match="steps_per_period"):
        rc.Numerics(steps_per_period=4)
    with pytest.raises(ValueError, match="transient"):
        rc.Numerics(transient=-1.0)
    with pytest.raises(ValueError, match="periods"):
        rc.Numerics(periods=0)
    with pytest.raises(ValueError, match="speeds must be > 0 and at most"):
        rc.strobe_sweep([-1.0])


def test_common_path_kernel_is_the_general_kernel(monkeypatch):
    """The paper's model runs a kernel compiled for the common path alone (``general=None``:
    exponents 1.25 / 1.5, no active forces or stops); it must be the general kernel's path,
    bit for bit: sections, states, exponents and the Lyapunov spectrum."""
    import ridechaos.integrate._api as api
    import ridechaos.integrate._strobe as strobe
    from ridechaos.analysis import halfcar_spectrum

    v = rc.kmh_to_ms(np.array([31.0, 54.2, 97.0]))
    num = rc.Numerics(transient=2.0, periods=6)

    def forced(kernel, seen):
        def call(*args):
            seen.append(args[-1])
            return kernel(*args[:-1], True)

        return call

    for lyap in (False, True):
        common = api.run_strobe(v, rc.Vehicle(), numerics=num, lyapunov=lyap)
        seen = []
        with monkeypatch.context() as m:
            m.setattr(api, "strobe_kernel", forced(strobe.strobe_kernel, seen))
            general = api.run_strobe(v, rc.Vehicle(), numerics=num, lyapunov=lyap)
        assert seen == [None]
        for a, b in zip(common, general, strict=True):
            np.testing.assert_array_equal(a, b)
    spec = halfcar_spectrum(v[1], rc.Vehicle(), numerics=num)
    seen = []
    with monkeypatch.context() as m:
        m.setattr(strobe, "spectrum_kernel", forced(strobe.spectrum_kernel, seen))
        spec_general = halfcar_spectrum(v[1], rc.Vehicle(), numerics=num)
    assert seen == [None]
    np.testing.assert_array_equal(spec[0], spec_general[0])
    np.testing.assert_array_equal(spec[1], spec_general[1])
