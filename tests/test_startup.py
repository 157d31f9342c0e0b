"""Start-up and edges: help without the numerics, work bounds, output checks, exact grid values
in JSON, Ctrl-C leaves only complete files."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ridechaos.cli import main
from ridechaos.cli._common import kmh_grid
from ridechaos.cli._registry import COMMANDS

HEAVY = ("numpy", "numba", "scipy", "xarray", "matplotlib", "dask", "h5netcdf")

_HELP_PROBE = """
import contextlib, io, json, sys
from ridechaos.cli import main
out = {}
for argv in [["--help"]] + [[c, "--help"] for c in sys.argv[1:]]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        try:
            rc = main(argv)
        except SystemExit as exc:
            rc = exc.code
    out[" ".join(argv)] = [rc, len(buf.getvalue())]
out["heavy"] = sorted(m for m in HEAVY if m in sys.modules)
print(json.dumps(out))
""".replace("HEAVY", repr(HEAVY))


def test_every_help_works_without_loading_the_numerics():
    r = subprocess.run([sys.executable, "-c", _HELP_PROBE, *COMMANDS], capture_output=True,
                       text=True, check=True)  # fmt: skip
    out = json.loads(r.stdout)
    assert out.pop("heavy") == []
    assert len(out) == len(COMMANDS) + 1
    for argv, (rc, size) in out.items():
        assert rc in (0, None) and size > 200, argv


def test_registry_short_help_is_the_commands_own():
    import importlib

    for name, (module, attr, short) in COMMANDS.items():
        cmd = getattr(importlib.import_module(module), attr)
        assert cmd.name == name
        text = " ".join(cmd.help.split())
        assert text.startswith(short.rstrip(".")), (name, short, text[:120])


def test_help_defaults_are_the_models_own():
    """The flags' defaults are read without numpy (no model object is made for a --help): they
    must still be the model's."""
    import dataclasses

    import click

    from ridechaos.cli._options import model_options
    from ridechaos.integrate import Numerics
    from ridechaos.model import Vehicle
    from ridechaos.road import HumpField

    cmd = click.command()(model_options(lambda **kw: None))
    shown = {p.name: p.default for p in cmd.params}
    veh, road, num = Vehicle(), HumpField(), Numerics()
    for f in dataclasses.fields(Vehicle):
        if f.name != "stop_table":
            assert shown[f.name] == getattr(veh, f.name), f.name
    assert (shown["hump_height"], shown["hump_length"], shown["gap"]) == (road.h, road.S1, road.S2)
    for f in dataclasses.fields(Numerics):
        assert shown[f.name] == getattr(num, f.name), f.name


def test_registry_is_a_leaf():
    src = Path(__file__).parents[1] / "src/ridechaos/cli/_registry.py"
    code = [ln for ln in src.read_text().splitlines() if ln.startswith(("import ", "from "))]
    assert code == []


@pytest.mark.parametrize("argv, words", [
    (["simulate", "--speed", "1e9", "--json"], "at most 277.8 m/s"),
    (["simulate", "--speed", "900", "--transient", "1e9", "--no-files", "--json"],
     "would take"),
    (["sweep", "--from", "30", "--to", "100", "--step", "0.01", "--transient", "1e7",
      "--out", "OUT"], "would take"),
    (["simulate", "--speed", "50", "--out", "FILE/sub"], "cannot write to"),
    (["analyze", "--speed", "50", "--out", "FILE/sub"], "cannot write to"),
    (["advise", "--out", "FILE/sub"], "cannot write to"),
    (["map", "--out", "FILE/sub"], "cannot write to"),
    (["reproduce", "--quick", "--out", "FILE/sub"], "cannot write to"),
    (["sweep", "--out", "FILE/sub"], "cannot write to"),
])  # fmt: skip
def test_refused_before_any_work_with_one_line(argv, words, tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("keep me")
    argv = [a.replace("FILE", str(afile)).replace("OUT", str(tmp_path / "out")) for a in argv]
    t0 = time.perf_counter()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err
    assert time.perf_counter() - t0 < 60  # refused, not run (generous: may include a compile)
    assert afile.read_text() == "keep me"


def test_grid_values_are_the_decimals_a_person_writes():
    grid = kmh_grid(30.0, 100.0, 0.01)
    assert grid.size == 7001
    assert [repr(float(x)) for x in grid[:4]] == ["30.0", "30.01", "30.02", "30.03"]
    assert all(float(repr(float(x))) == round(30 + 0.01 * i, 2) for i, x in enumerate(grid))
    assert repr(float(kmh_grid(29.5, 31.0, 0.1)[3])) == "29.8"


def test_advise_json_speeds_round_trip_to_the_grid(capsys):
    assert main(["advise", "--from", "30", "--to", "30.3", "--step", "0.1", "--transient", "1",
                 "--periods", "8", "--no-files", "--json", "--quiet"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    speeds = [r["speed_kmh"] for r in json.loads(text)["speeds"]]
    assert speeds == [30.0, 30.1, 30.2, 30.3]
    assert "30.100000" not in text and "30.299999" not in text


@pytest.mark.slow  # 12-23 s; in the slow stage to keep the default suite near 5 minutes
def test_ctrl_c_leaves_only_complete_files(tmp_path):
    """SIGINT to a running sweep: exit 130, one line, no traceback; the chunks already written
    are whole NetCDF files and nothing half-written is left."""
    out = tmp_path / "sweep"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "ridechaos", "sweep", "--from", "30",
                             "--to", "100", "--step", "0.01", "--chunk", "500", "--quiet",
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env,
                            # a background job inherits SIGINT ignored, and Python then keeps it
                            # ignored: give the child the default, as a terminal would
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    chunks = out / "chunks"
    deadline = time.time() + 300
    while time.time() < deadline and not list(chunks.glob("*.nc")):
        time.sleep(0.2)
    assert list(chunks.glob("*.nc")), "no chunk written in time"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    assert not (out / "sweep.nc").exists()
    from ridechaos.io import load_dataset

    for f in out.rglob("*"):
        assert not f.name.endswith(".tmp"), f
        if f.suffix == ".nc":
            assert load_dataset(f).sizes["speed"] == 500


def test_kernels_compiled_ahead_are_the_ones_the_calls_use():
    """The reproduction compiles the orbit, pass and constant-speed kernels in a thread without
    running them; that is only worth it when the compiled signature is the one the real call
    dispatches to (a call with other argument types would compile again)."""
    import ridechaos as rc
    from ridechaos.analysis import HalfCarMap, halfcar_orbits
    from ridechaos.integrate._api import compile_pass_kernel
    from ridechaos.integrate._path import pass_kernel
    from ridechaos.integrate._tangent import orbit_kernel
    from ridechaos.reproduce._study import _Background

    short = rc.Numerics(transient=0.5, periods=2)
    HalfCarMap(rc.Vehicle(), rc.HumpField(), short).compile()
    before = set(orbit_kernel.signatures)
    halfcar_orbits(rc.kmh_to_ms(np.array([40.0, 60.0])), numerics=short)
    halfcar_orbits(rc.kmh_to_ms(np.array([50.0])), numerics=short)
    assert set(orbit_kernel.signatures) == before
    profile = rc.PaperPass("decelerate", v_from_kmh=40.0, v_to_kmh=39.0)
    compile_pass_kernel(profile)
    before = set(pass_kernel.signatures)
    rc.simulate_pass(profile, numerics=short)
    assert set(pass_kernel.signatures) == before
    from ridechaos.analysis import constant_sweep
    from ridechaos.integrate._api import compile_strobe_kernel
    from ridechaos.integrate._strobe import strobe_kernel

    for veh in (rc.Vehicle(), rc.Vehicle(force_law="linear")):  # common and general path
        compile_strobe_kernel(veh, numerics=short)
        before = set(strobe_kernel.signatures)
        constant_sweep(rc.kmh_to_ms(np.array([45.0, 70.0])), veh, numerics=short)
        assert set(strobe_kernel.signatures) == before
    # a failure in the background is dropped: the kernel then compiles at its first call
    bg = _Background(lambda: 1 / 0)
    bg.start_on_first(lambda n, m: None)(1, 1)
    bg.join()
