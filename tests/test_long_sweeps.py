"""Long sweeps: property tests over configurations, bad configs, kill -9 and resume, Dask."""

import json
import os
import signal
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ridechaos as rc
from ridechaos.analysis import constant_sweep
from ridechaos.cli import main
from ridechaos.distributed import chunked_sweep

NUM = rc.Numerics(transient=3.0, periods=20)


@settings(max_examples=15, deadline=None)
# no hump, or at least 1 um: a subnormal height such as 5e-324 m moves nothing a double can hold
@given(h=st.one_of(st.just(0.0), st.floats(1e-6, 0.03)), s1=st.floats(0.3, 1.0),
       s2=st.floats(0.1, 1.0),
       ramp=st.floats(0.05, 0.5), mass=st.floats(0.7, 1.4), k2=st.floats(0.7, 1.4),
       law=st.sampled_from(rc.FORCE_LAWS), n=st.sampled_from([16, 24, 64]),
       speeds=st.lists(st.floats(5.0, 30.0), min_size=1, max_size=5))  # fmt: skip
def test_random_valid_configurations_give_finite_deterministic_results(h, s1, s2, ramp, mass, k2,
                                                                       law, n, speeds):
    veh = rc.Vehicle(m_b=1180 * mass, k_f2=36952 * k2, k_r2=30130 * k2, force_law=law)
    road = rc.HumpField(h=h, S1=s1, S2=s2, a=ramp * s1)
    num = rc.Numerics(steps_per_period=n, transient=0.5, periods=4)
    a = rc.strobe_sweep(speeds, veh, road, num)
    b = rc.strobe_sweep(speeds, veh, road, num)
    assert a["section"].shape == (len(speeds), 4, 8)
    # humps up to 30 mm, steps fine enough for the wheel hop: every lane must run to the end
    assert np.all(a["status"].values == 0)
    assert np.all(np.isfinite(a["section"].values))
    assert np.any(a["section"].values != 0.0) or h == 0.0
    np.testing.assert_array_equal(a["section"].values, b["section"].values)


@pytest.mark.parametrize("text, words", [
    ("[vehicle]\nm_b = -1.0\n", "m_b must be"),
    ("[vehicle]\nn_f1 = 0.5\n", "exponent >= 1"),
    ("[vehicle]\nforce_law = 'cubic'\n", "force_law must be one of"),
    ("[vehicle]\nmass = 3.0\n", "unknown key vehicle.mass"),
    ("[road]\na = 0.4\n", "ramp length"),
    ("[road]\nh = nan\n", "hump height"),
    ("[numerics]\nperiods = 0\n", "periods must be"),
    ("[numerics]\nsteps_per_period = 12.5\n", "must be a int"),
    ("[numerics]\ntransient = true\n", "must be a float"),
    ("[output]\ndir = 'x'\n", "unknown section [output]"),
])  # fmt: skip
def test_bad_configs_exit_2_with_one_line(text, words, tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    assert main(["simulate", "--speed", "50", "--config", str(cfg), "--no-files"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err and "Traceback" not in err


def test_defaults_file_is_complete_and_loads(tmp_path, capsys):
    assert main(["config", "--defaults"]) == 0
    text = capsys.readouterr().out
    data = tomllib.loads(text)
    assert data["vehicle"]["m_b"] == 1180.0 and data["road"]["h"] == 0.015
    assert data["numerics"]["steps_per_period"] == 256
    (tmp_path / "d.toml").write_text(text)
    assert main(["simulate", "--speed", "50", "--config", str(tmp_path / "d.toml"),
                 "--no-files", "--transient", "1", "--periods", "3"]) == 0  # fmt: skip


def test_chunked_sweep_equals_unchunked_and_refuses_other_configs(tmp_path):
    v = rc.kmh_to_ms(np.linspace(30.0, 100.0, 23))
    whole = constant_sweep(v, numerics=NUM)
    chunked = chunked_sweep(v, numerics=NUM, store=tmp_path / "s", chunk=5)
    for name in whole.data_vars:
        np.testing.assert_array_equal(whole[name].values, chunked[name].values)
    with pytest.raises(ValueError, match="refusing to resume"):
        chunked_sweep(v, numerics=NUM.replace(periods=21), store=tmp_path / "s", chunk=5,
                      resume=True)  # fmt: skip
    up = constant_sweep(v[:6], numerics=NUM, mode="up")
    up_chunked = chunked_sweep(v[:6], numerics=NUM, mode="up", store=tmp_path / "u", chunk=4)
    np.testing.assert_array_equal(up["section"].values, up_chunked["section"].values)


@pytest.mark.slow  # 12-23 s; in the slow stage to keep the default suite near 5 minutes
def test_sweep_killed_and_resumed_equals_uninterrupted(tmp_path):
    args = ["--from", "30", "--to", "100", "--step", "1", "--chunk", "4", "--transient", "20",
            "--periods", "100", "--quiet"]  # fmt: skip
    ref = tmp_path / "ref"
    assert main(["sweep", *args, "--out", str(ref)]) == 0
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "ridechaos", "sweep", *args, "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    deadline = time.time() + 120
    while time.time() < deadline and len(list((out / "chunks").glob("chunk_*.nc"))) < 3:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    n_chunks = len(list((out / "chunks").glob("chunk_*.nc")))
    assert 3 <= n_chunks < 18 and not (out / "sweep.nc").exists()
    assert main(["sweep", *args, "--out", str(out), "--resume"]) == 0
    a, b = rc.io.load_dataset(ref / "sweep.nc"), rc.io.load_dataset(out / "sweep.nc")
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values)


def test_dask_cluster_equals_in_process_even_when_a_worker_dies(tmp_path):
    from distributed import Client, LocalCluster

    v = rc.kmh_to_ms(np.linspace(30.0, 100.0, 24))
    whole = constant_sweep(v, numerics=NUM)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:  # fmt: skip
        killed = []

        def progress(done, total):
            if done and not killed:  # after the first chunk: kill a worker abruptly
                victim = sorted(client.scheduler_info()["workers"])[0]
                pid = client.run(os.getpid, workers=[victim])[victim]
                os.kill(pid, signal.SIGKILL)
                killed.append(victim)

        ds = chunked_sweep(v, numerics=NUM, store=tmp_path / "d", chunk=3, client=client,
                           progress=progress)  # fmt: skip
    assert killed
    for name in whole.data_vars:
        np.testing.assert_array_equal(whole[name].values, ds[name].values)


def test_info_prints_provenance(tmp_path, capsys):
    assert main(["simulate", "--speed", "40", "--transient", "1", "--periods", "3", "--out",
                 str(tmp_path)]) == 0  # fmt: skip
    capsys.readouterr()
    assert main(["info", str(tmp_path / "simulate.nc"), "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["ridechaos_version"] == rc.__version__ and obj["created_utc"].endswith("Z")
    assert obj["configuration"]["numerics"]["periods"] == 3
    (tmp_path / "junk.nc").write_text("not netcdf")
    assert main(["info", str(tmp_path / "junk.nc")]) == 2


def test_command_options_from_the_config_file(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[road]\nh = 0.02\n[simulate]\nspeed = 45.0\nprofile = 'constant'\n"
                   "no_files = true\njson = true\n[numerics]\ntransient = 1.0\nperiods = 3\n")
    assert main(["simulate", "--config", str(cfg)]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["speed_kmh"] == 45.0 and obj["configuration"]["road"]["h"] == 0.02
    cfg.write_text("[simulate]\nprofile = 'sideways'\n")
    assert main(["simulate", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert "simulate.profile" in err and err.count("\n") == 1
    # the commented template uncomments into a valid file
    text = "\n".join(line[2:] if line.startswith("# resume") else line
                      for line in __import__("ridechaos.cli._info", fromlist=["x"]).defaults_toml()
                      .splitlines())
    assert tomllib.loads(text)["vehicle"]["m_b"] == 1180.0
