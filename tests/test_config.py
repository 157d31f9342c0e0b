"""One configuration schema for every command (docs/configuration.md).

For each command that takes ``--config``: every key of every table it reads reaches the run
(``resolve``: what the command would run with), a file of non-default values shows in the
command's JSON output or saved dataset, an unknown key, a misplaced key and another command's
table are refused with one line naming the file, the table and the key, flags win over the
file, and the docs page lists exactly the schema the commands use.
"""

import json
import math
import re
from pathlib import Path

import click
import pytest

import ridechaos as rc
from ridechaos.cli import main
from ridechaos.cli._info import _command, config_commands
from ridechaos.cli._options import _SECTIONS, MODEL_TABLES, config_schema, resolve
from ridechaos.model._presets import vehicle_preset

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = ("simulate", "sweep", "analyze", "reproduce", "advise", "map", "orbit", "continue",
            "ride", "plan", "basins", "bumps")  # fmt: skip
NO_ROAD = ("bumps",)  # its road is the map's
# what a command needs besides the file to run at all (its required options)
NEEDS = {"analyze": ["--speed", "50"], "orbit": ["--speed", "50"], "basins": ["--speed", "50"],
         "bumps": ["town.osm"],
         "continue": ["--parameter", "speed", "--from", "40", "--to", "50"]}  # fmt: skip

# a non-default value for every model key (valid physics: the runs below use them)
VEHICLE = {"m_b": 1239.0, "J": 665.3, "m_f": 52.5, "m_r": 47.25, "l_f": 1.179, "l_r": 1.446,
           "k_f1": 147000.0, "k_r1": 147000.0, "n_f1": 1.3125, "n_r1": 1.3125, "k_f2": 38799.6,
           "k_r2": 31636.5, "n_f2": 1.575, "n_r2": 1.575, "c_f1": 10.5, "c_r1": 10.5,
           "c_f2u": 525.0, "c_f2d": 377.685, "c_r2u": 525.0, "c_r2d": 377.685, "g": 9.80665,
           "stop_jounce": 0.2, "stop_rebound": 0.25, "x_max": 0.95, "theta_max": 0.45,
           "force_law": "equilibrium"}  # fmt: skip
ROAD = {"h": 0.02, "S1": 0.6, "S2": 0.45, "a": 0.12, "n_humps": 1_000_000, "start": -0.3}
NUMERICS = {"steps_per_period": 64, "transient": 3.0, "periods": 40}


def _toml(tables: dict) -> str:
    lines = []
    for table, keys in tables.items():
        lines.append(f"[{table}]")
        for k, v in keys.items():
            lines.append(f"{k} = {json.dumps(v)}")
    return "\n".join(lines) + "\n"


def _write(tmp_path, tables, name="c.toml") -> str:
    path = tmp_path / name
    path.write_text(_toml(tables))
    return str(path)


def _model(without=()) -> dict:
    """[vehicle] (preset passenger-car, every key but k_f1 ours: k_f1 is the preset's),
    [road] and [numerics] tables of non-default values."""
    veh = {"preset": "passenger-car", **{k: v for k, v in VEHICLE.items() if k != "k_f1"}}
    road = {k: v for k, v in ROAD.items() if k not in without}
    return {"vehicle": veh, "road": road, "numerics": dict(NUMERICS)}


def _check_model(cfg: dict, road=True, numerics=True, without=()):
    """The saved configuration holds the file's values (and the preset's k_f1)."""
    veh = cfg["vehicle"]
    for k, v in VEHICLE.items():
        if k != "k_f1":
            assert veh[k] == v, k
    assert veh["k_f1"] == 420e3  # the preset's, since the file does not set it
    if road:
        for k, v in ROAD.items():
            if k not in without:
                assert cfg["road"][k] == v, k
    if numerics:
        assert cfg["numerics"] == NUMERICS


def _json_out(argv, capsys):
    assert main(argv) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


# -- the schema ----------------------------------------------------------------------------


def test_the_commands_that_take_a_config_file():
    assert set(config_commands()) == set(COMMANDS)
    assert _SECTIONS is MODEL_TABLES  # the name the explorer reads


def _other_value(param: click.Parameter, tmp_path):
    """A valid value for ``param`` other than its default, as TOML would hold it."""
    t = param.type
    number = param.default if isinstance(param.default, int | float) else None
    if getattr(param, "is_flag", False):
        return True
    if param.multiple:
        return [c for c in t.choices if c not in (param.default or ())][:1] if isinstance(
            param.default, tuple | list) else [t.choices[-1]]  # fmt: skip
    if isinstance(t, click.Choice):
        return next(c for c in t.choices if c != param.default)
    if isinstance(t, click.Path):
        return str(tmp_path / "c.toml") if t.exists else str(tmp_path / "elsewhere")
    if isinstance(t, click.types.IntParamType):
        return (number or 1) + 2
    if isinstance(t, click.types.FloatParamType):
        return (number or 1.0) + 1.5
    return "40,45" if param.name == "speeds" else "0.01,0.02" if param.name == "values_text" else (
        "tcp://127.0.0.1:8786" if param.name == "scheduler" else "text")  # fmt: skip


def _model_values(name, table):
    if table == "vehicle":
        return {"preset": "passenger-car", **VEHICLE}
    if table == "numerics":
        return NUMERICS
    if name in ("plan", "ride"):
        return {"road": "watts:count=2,spacing=40"}
    return ROAD


@pytest.mark.parametrize("name", COMMANDS)
def test_every_key_of_every_table_reaches_the_run(name, tmp_path):
    """One file per table with a non-default value of each key (and one with road.road): what
    the command would run with holds every one of them."""
    schema = config_schema(_command(name), name)
    for table, keys in schema.items():
        if table in MODEL_TABLES:
            values = {k: v for k, v in _model_values(name, table).items() if k in keys}
        else:
            values = {k: _other_value(p, tmp_path) for k, p in keys.items()}
        assert set(values) == set(keys) - ({"road"} if name not in ("plan", "ride") else set())
        cfg = _write(tmp_path, {table: values})
        # the command's own table sets its required options too (a flag would win over it)
        got = resolve(name, [*(NEEDS.get(name, []) if table != name or name in NO_ROAD else []),
                             "--config", cfg])  # (a positional argument is not in a table)
        for key, value in values.items():
            param = keys[key]
            if table == "vehicle" and key == "preset":
                alone = resolve(name, [*NEEDS.get(name, []), "--config",
                                       _write(tmp_path, {"vehicle": {key: value}}, "p.toml")])
                assert alone["vehicle"] == vehicle_preset(value)
            elif table == "vehicle":
                assert getattr(got["vehicle"], key) == value, key
            elif table == "road" and name in ("plan", "ride"):
                assert got["road_text"] == value
            elif table == "road":
                assert getattr(got["road"], key) == value, key
            elif table == "numerics":
                assert getattr(got["numerics"], key) == value, key
            else:
                want = tuple(value) if param.multiple else value
                assert got[param.name] == want, key
    if name not in ("plan", "ride", *NO_ROAD):  # road.road: a periodic road of any shape
        cfg = _write(tmp_path, {"road": {"road": "uk-round-top:spacing=40"}})
        road = resolve(name, [*NEEDS.get(name, []), "--config", cfg])["road"]
        assert road.period == 40.0 and road.h == pytest.approx(0.075)


@pytest.mark.parametrize("name", COMMANDS)
def test_unknown_and_misplaced_keys_and_tables_are_refused(name, tmp_path, capsys):
    own_key = next(iter(config_schema(_command(name), name)[name]))
    model = name not in ("plan", "ride", *NO_ROAD)
    cases = [
        ({name: {"bogus": 1}}, f"unknown key {name}.bogus", f"allowed in [{name}]: {own_key}"),
        ({"vehicle": {"mass": 1.0}}, "unknown key vehicle.mass", "allowed in [vehicle]: m_b"),
        ({"tyres": {"k": 1}}, "unknown section [tyres]",
         f"allowed: [vehicle], [{name}]" if name in NO_ROAD else "allowed: [vehicle], [road]"),
        ({"simulate" if name != "simulate" else "sweep": {"out": "x"}}, "is read by 'ridechaos",
         f"not by {name}"),
    ]  # fmt: skip
    if name in NO_ROAD:
        cases += [({"road": {"h": 0.05}}, "unknown section [road] for bumps", "allowed: [vehicle]")]
    if model:  # a key of one table in another
        cases += [({"road": {"transient": 2.0}}, "unknown key road.transient",
                   "it belongs in [numerics]"),
                  ({name: {"m_b": 1000.0}}, f"unknown key {name}.m_b", "belongs in [vehicle]")]
    elif name not in NO_ROAD:  # model keys and tables the command does not use
        cases += [({"road": {"h": 0.02}}, f"key road.h is not used by {name}",
                   "allowed in [road]: road"),
                  ({"numerics": {"periods": 10}}, f"unknown section [numerics] for {name}",
                   "allowed: [vehicle], [road]"),
                  ({name: {"road": "watts"}}, f"unknown key {name}.road", "belongs in [road]")]
    out = tmp_path / "out"
    outs = ["--out", str(out)] if "out" in config_schema(_command(name), name)[name] else []
    for tables, *words in cases:
        cfg = _write(tmp_path, tables, "bad.toml")
        assert main([name, *NEEDS.get(name, []), "--config", cfg, *outs]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert "bad.toml" in err, err
        for w in words:
            assert w in err, (w, err)
        assert not out.exists()


@pytest.mark.parametrize("text, words", [
    ("[simulate]\nspeed = '40'\n", "simulate.speed = '40' must be a float"),
    ("[simulate]\nspeed = true\n", "simulate.speed = True must be a float"),
    ("[simulate]\ndecimate = 2.5\n", "simulate.decimate = 2.5 must be a int"),
    ("[simulate]\nno_files = 1\n", "simulate.no_files = 1 must be a boolean"),
    ("[simulate]\nprofile = 'sideways'\n", "simulate.profile = 'sideways': 'sideways' is not"),
    ("[vehicle]\nm_b = 'heavy'\n", "vehicle.m_b = 'heavy' must be a float"),
    ("[road]\nn_humps = 2.0\n", "road.n_humps = 2.0 must be a int"),
    ("simulate = 3\n", "top-level key 'simulate'"),
])  # fmt: skip
def test_values_are_type_checked(text, words, tmp_path, capsys):
    cfg = tmp_path / "t.toml"
    cfg.write_text(text)
    assert main(["simulate", "--speed", "50", "--config", str(cfg), "--no-files"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err, err


def test_typed_values_of_other_commands(tmp_path, capsys):
    for name, tables, words in (
        ("analyze", {"analyze": {"variable": "x_b"}}, "must be a list of strings"),
        ("analyze", {"analyze": {"variable": ["x_b", "q"]}}, "'q' is not one of"),
        ("sweep", {"sweep": {"chunk": 0}}, "sweep.chunk = 0: 0 is not in the range"),
        ("plan", {"plan": {"allow_stops": "yes"}}, "plan.allow_stops = 'yes' must be a boolean"),
        ("ride", {"ride": {"speeds": [30, 40]}}, "ride.speeds = [30, 40] must be a string"),
    ):  # fmt: skip
        cfg = _write(tmp_path, tables)
        assert main([name, *NEEDS.get(name, []), "--config", cfg]) == 2, name
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and words in err, err


def test_flags_win_over_the_file(tmp_path):
    plan = _write(tmp_path, {"vehicle": {"m_b": 1300.0}, "road": {"road": "watts"},
                             "plan": {"ds": 5.0, "v_min": 7.0}})  # fmt: skip
    got = resolve("plan", ["--config", plan, "--ds", "3", "--m-b", "1400", "--road", "paper"])
    assert got["ds"] == 3.0 and got["v_min"] == 7.0
    assert got["vehicle"].m_b == 1400.0 and got["road_text"] == "paper"
    sim = _write(tmp_path, {"vehicle": {"m_b": 1300.0}, "road": {"h": 0.02},
                            "numerics": {"periods": 50}, "simulate": {"speed": 45.0}})  # fmt: skip
    got = resolve("simulate", ["--config", sim, "--hump-height", "0.03", "--periods", "20",
                               "--speed", "50"])  # fmt: skip
    assert got["road"].h == 0.03 and got["numerics"].periods == 20 and got["speed"] == 50.0
    assert got["vehicle"].m_b == 1300.0


def test_a_required_option_may_come_from_the_file(tmp_path, capsys):
    cfg = _write(tmp_path, {"orbit": {"speed": 54.2, "json": True}})
    assert _json_out(["orbit", "--config", cfg], capsys)["speed_kmh"] == 54.2
    assert main(["orbit"]) == 2
    assert "Missing option '--speed'" in capsys.readouterr().err


def test_the_docs_page_lists_the_schema_of_every_command():
    text = (ROOT / "docs" / "configuration.md").read_text()
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| `(\w+)` \| (.*) \|$", text, re.M)}
    for name in COMMANDS:
        schema = config_schema(_command(name), name)
        cells = [c.strip() for c in rows[name].split(" | ")]
        for table, cell in zip(MODEL_TABLES, cells[:3], strict=True):
            keys = schema.get(table, {})
            want = ("all" if keys and set(keys) == set(MODEL_TABLES[table])
                    else "—" if not keys else ", ".join(f"`{k}`" for k in keys))  # fmt: skip
            assert cell == want, (name, table, cell)
        assert cells[3] == f"`[{name}]`: " + ", ".join(f"`{k}`" for k in schema[name]), name


# -- each command, end to end: the file's values in its output ---------------------------------


def test_simulate_takes_every_key(tmp_path, capsys):
    tables = _model()
    tables["simulate"] = {"speed": 45.5, "decimate": 4, "out": str(tmp_path / "s"), "json": True}
    obj = _json_out(["simulate", "--config", _write(tmp_path, tables)], capsys)
    _check_model(obj["configuration"])
    assert obj["speed_kmh"] == 45.5 and obj["files"][0].startswith(str(tmp_path / "s"))
    hist = rc.io.load_dataset(tmp_path / "s" / "simulate.nc", group="history")
    dt = float(hist["time"].values[1] - hist["time"].values[0])
    assert dt == pytest.approx(4 * (0.6 + 0.45) / rc.kmh_to_ms(45.5) / 64, rel=1e-9)
    # the profiles' keys
    ramp = {"simulate": {"profile": "ramp", "ramp_from": 40.0, "ramp_to": 50.0,
                         "ramp_duration": 2.0, "lead_in": 0.5, "no_files": True, "json": True},
            "numerics": {"steps_per_period": 64}}  # fmt: skip
    obj = _json_out(["simulate", "--config", _write(tmp_path, ramp)], capsys)
    s = obj["profile_settings"]
    assert obj["profile"] == "ramp" and s["duration_s"] == 2.0 and s["lead_in"] == 0.5
    assert (s["v0"], s["v1"]) == pytest.approx((rc.kmh_to_ms(40), rc.kmh_to_ms(50)))
    table = tmp_path / "speeds.csv"
    table.write_text("t_s,v_kmh\n0,40\n3,44\n")
    tab = {"simulate": {"profile": "table", "table": str(table), "no_files": True, "json": True}}
    obj = _json_out(["simulate", "--config", _write(tmp_path, tab)], capsys)
    assert obj["profile_settings"]["v"][-1] == pytest.approx(rc.kmh_to_ms(44))
    dec = {"simulate": {"profile": "decelerate", "k": 1.5, "no_files": True, "json": True},
           "numerics": {"steps_per_period": 32}}  # fmt: skip
    assert _json_out(["simulate", "--config", _write(tmp_path, dec)], capsys)[
        "profile_settings"]["k"] == 1.5


def test_sweep_takes_every_key(tmp_path, capsys):
    out = tmp_path / "sw"
    tables = _model()
    tables["sweep"] = {"from": 40.0, "to": 42.0, "step": 1.0, "mode": "up",
                       "compare_transient": 1.0, "out": str(out), "chunk": 2, "resume": True,
                       "section_dtype": "float32", "quiet": True}  # fmt: skip
    assert main(["sweep", "--config", _write(tmp_path, tables)]) == 0
    err = capsys.readouterr().err
    assert "sweep (" not in err  # quiet: no progress bar
    ds = rc.io.load_dataset(out / "sweep.nc")
    cfg = json.loads(ds.attrs["configuration"])
    _check_model(cfg)
    assert ds["speed_kmh"].values.tolist() == [40.0, 41.0, 42.0]
    assert ds.attrs["sweep_mode"] == "up" and ds["section"].dtype.name == "float32"
    short = rc.io.load_dataset(out / "sweep_short_transient.nc")
    assert json.loads(short.attrs["configuration"])["numerics"]["transient"] == 1.0
    # the pass keys
    out2 = tmp_path / "pass"
    passing = {"sweep": {"mode": "decelerate", "from": 30.0, "to": 40.0, "k": 1.5,
                         "lead_in": 0.5, "out": str(out2), "quiet": True},
               "numerics": {"steps_per_period": 32}}  # fmt: skip
    assert main(["sweep", "--config", _write(tmp_path, passing)]) == 0
    pcfg = json.loads(rc.io.load_dataset(out2 / "sweep.nc").attrs["configuration"])
    assert pcfg["profile"]["k"] == 1.5 and pcfg["profile"]["lead_in"] == 0.5
    assert (pcfg["profile"]["v_from_kmh"], pcfg["profile"]["v_to_kmh"]) == (40.0, 30.0)


def test_analyze_takes_every_key(tmp_path, capsys, monkeypatch):
    import ridechaos.reproduce._speed as speed_mod

    seen = {}

    def spy(vehicle, road, numerics, speed_kmh, variables, folder, figure_label=None, **kw):
        seen.update(variables=tuple(variables), folder=folder, figure_label=figure_label)
        return []

    monkeypatch.setattr(speed_mod, "write_four_panels", spy)
    tables = _model()
    tables["analyze"] = {"speed": 47.5, "variable": ["x_f", "theta"], "figure_label": "Fig. X",
                         "out": str(tmp_path / "a"), "json": True}  # fmt: skip
    obj = _json_out(["analyze", "--config", _write(tmp_path, tables)], capsys)
    _check_model(obj["configuration"])
    assert obj["speed_kmh"] == 47.5
    assert seen == {"variables": ("x_f", "theta"), "folder": tmp_path / "a",
                    "figure_label": "Fig. X"}  # fmt: skip
    seen.clear()
    tables["analyze"]["no_files"] = True
    _json_out(["analyze", "--config", _write(tmp_path, tables)], capsys)
    assert not seen


def test_advise_takes_every_key(tmp_path, capsys):
    tables = _model()
    tables["advise"] = {"from": 40.0, "to": 44.0, "step": 2.0, "max_total": 0.8,
                        "max_travel": 0.07, "max_lift_off": 0.1, "seat_offset": 0.3,
                        "out": str(tmp_path / "ad"), "json": True, "quiet": True}  # fmt: skip
    obj = _json_out(["advise", "--config", _write(tmp_path, tables)], capsys)
    _check_model(obj["configuration"])
    assert [s["speed_kmh"] for s in obj["speeds"]] == [40.0, 42.0, 44.0]
    assert obj["limits"] == {"max_total": 0.8, "max_travel": 0.07, "max_lift_off": 0.1,
                             "seat_offset": 0.3}  # fmt: skip
    assert (tmp_path / "ad" / "advice.json").is_file()
    assert "classifying" not in capsys.readouterr().err


def test_map_takes_every_key(tmp_path, capsys):
    out = tmp_path / "m"
    tables = _model()
    tables["map"] = {"parameter": "gap", "values": "0.4,0.5", "from": 40.0, "to": 42.0,
                     "step": 2.0, "out": str(out), "boundary_step": 2.0,
                     "boundary_curves": True, "quiet": True}  # fmt: skip
    tables["numerics"]["periods"] = 20
    assert main(["map", "--config", _write(tmp_path, tables)]) == 0, capsys.readouterr().err
    ds = rc.io.load_dataset(out / "map.nc")
    cfg = json.loads(ds.attrs["configuration"])
    assert cfg["vehicle"]["m_b"] == VEHICLE["m_b"] and cfg["numerics"]["periods"] == 20
    assert ds["value"].values.tolist() == [0.4, 0.5] and ds.attrs["map_parameter"] == "gap"
    assert ds["speed_kmh"].values.tolist() == [40.0, 42.0]
    assert ds["boundary_speed_kmh"].values.tolist() == [40.0, 42.0]
    assert "curve_speed" in ds  # the two-parameter continuation ran


def test_orbit_and_continue_take_every_key(tmp_path, capsys):
    tables = _model(without=("n_humps",))
    tables["orbit"] = {"speed": 54.2, "n": 2, "json": True}
    obj = _json_out(["orbit", "--config", _write(tmp_path, tables)], capsys)
    _check_model(obj["configuration"], without=("n_humps",))
    assert obj["speed_kmh"] == 54.2 and obj["configuration"]["n"] == 2
    tables["road"]["n_humps"] = 100  # the one key left: a periodic orbit needs no end
    assert main(["orbit", "--config", _write(tmp_path, tables)]) == 2
    assert "endless hump field" in capsys.readouterr().err
    out = tmp_path / "c"
    cont = _model(without=("n_humps",))
    cont["continue"] = {"parameter": "hump-height", "from": 0.02, "to": 0.021, "speed": 54.2,
                        "n": 1, "out": str(out), "json": True}  # fmt: skip
    obj = _json_out(["continue", "--config", _write(tmp_path, cont)], capsys)
    assert (obj["parameter"], obj["from"], obj["to"]) == ("hump-height", 0.02, 0.021)
    ds = rc.io.load_dataset(out / "branch.nc")
    cfg = json.loads(ds.attrs["configuration"])
    _check_model(cfg, without=("n_humps",))
    assert cfg["speed_kmh"] == 54.2 and cfg["n"] == 1


def test_basins_takes_every_key(tmp_path, capsys):
    tables = _model()
    tables["basins"] = {"speed": 52.0, "samples": 8, "seed": 3, "box_scale": 0.5,
                        "out": str(tmp_path / "b"), "json": True}  # fmt: skip
    obj = _json_out(["basins", "--config", _write(tmp_path, tables)], capsys)
    _check_model(obj["configuration"])
    assert (obj["speed_kmh"], obj["samples"], obj["seed"]) == (52.0, 8, 3)
    assert obj["box"][0] == pytest.approx(0.5 * 0.03)
    assert (tmp_path / "b" / "basins.json").is_file()


def test_ride_takes_every_key(tmp_path, capsys):
    out = tmp_path / "r"
    tables = {"vehicle": _model()["vehicle"], "road": {"road": "watts:count=1,run_in=10"},
              "ride": {"envelope": "average", "from": 30.0, "to": 40.0, "step": 10.0,
                       "seat_offset": 0.3, "settle": 1.0, "record_rate": 200.0, "out": str(out),
                       "json": True, "quiet": True}}  # fmt: skip
    obj = _json_out(["ride", "--config", _write(tmp_path, tables)], capsys)
    cfg = obj["configuration"]
    _check_model(cfg, road=False, numerics=False)
    assert obj["envelope"] == "average" and cfg["road"]["recipe"]["preset"] == "watts"
    assert [r["speed_kmh"] for r in obj["speeds"]] == [30.0, 40.0]
    assert (obj["seat_offset_m"], cfg["settle"], cfg["record_rate"]) == (0.3, 1.0, 200.0)
    assert (out / "ride.csv").is_file()
    tables["ride"] = {"speeds": "35,45", "no_files": True, "json": True, "quiet": True}
    obj = _json_out(["ride", "--config", _write(tmp_path, tables)], capsys)
    assert [r["speed_kmh"] for r in obj["speeds"]] == [35.0, 45.0]


def test_plan_takes_every_key(tmp_path, capsys):
    """The issue's case: v_min, peak_accel and ds in [plan] were read and then dropped."""
    out = tmp_path / "p"
    tables = {"vehicle": _model()["vehicle"], "road": {"road": "watts:count=1,run_in=30"},
              "plan": {"envelope": "average", "v_max": 45.0, "v_min": 20.0, "v_start": 40.0,
                       "a_max": 1.5, "jerk_max": 2.0, "peak_accel": 0.6, "min_load": 0.05,
                       "allow_stops": True, "time_weight": 2.0, "time_budget": 60.0, "ds": 5.0,
                       "dv": 2.5, "no_compare": True, "no_refine": True, "refine_sweeps": 2,
                       "limits": "autoware", "shape": "cosine", "out": str(out),
                       "json": True}}  # fmt: skip
    obj = _json_out(["plan", "--config", _write(tmp_path, tables)], capsys)
    assert "refinement" not in obj or not obj["refinement"]  # no_refine reached the run
    assert obj["limits_preset"] == "autoware"
    _check_model(obj["configuration"], road=False, numerics=False)
    lim = obj["limits"]
    assert (lim["v_max_kmh"], lim["v_min_kmh"], lim["a_max"], lim["jerk_max"]) == (
        45.0, 20.0, 1.5, 2.0)  # fmt: skip
    assert (lim["peak_accel_g"], lim["min_load_ratio"], lim["allow_stops"]) == (0.6, 0.05, True)
    assert obj["grid"]["ds_m"] == 5.0 and obj["grid"]["dv_kmh"] == 2.5
    assert obj["time_weight"] >= 2.0 and obj["time_budget_s"] == 60.0
    assert obj["configuration"]["envelope"] == "average" and "comparison" not in obj
    assert obj["configuration"]["road"]["recipe"]["preset"] == "watts"
    assert obj["v_start_kmh"] == 40.0
    assert (out / "plan.json").is_file()


def test_reproduce_takes_every_key(tmp_path, capsys, monkeypatch):
    """The study itself is minutes of work: what reaches it is checked, not its report."""
    import ridechaos.reproduce as rep

    seen = {}

    def run_study(folder, settings, vehicle, road, numerics, progress=None):
        seen.update(folder=folder, settings=settings, vehicle=vehicle, road=road,
                    numerics=numerics, bar=progress("x", 1).bar)  # fmt: skip
        raise SystemExit(0)

    monkeypatch.setattr(rep, "run_study", run_study)
    tables = _model()
    tables["reproduce"] = {"out": str(tmp_path / "rep"), "quick": True, "quiet": True}
    with pytest.raises(SystemExit):
        main(["reproduce", "--config", _write(tmp_path, tables)])
    assert seen["folder"] == tmp_path / "rep" and seen["bar"] is None
    assert seen["settings"] == rep.StudySettings.make(True)
    cfg = rc.integrate.configuration(seen["vehicle"], seen["road"], seen["numerics"])
    _check_model(cfg)
    assert not math.isnan(cfg["road"]["h"])
