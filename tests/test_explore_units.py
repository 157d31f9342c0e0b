"""The explorer's pure pieces, without a browser: the Poincaré map's scale, the field checks,
the downloads' writers, ``explore --config`` and ``explore --host`` refusals."""

from __future__ import annotations

import io
import tomllib

import numpy as np
import pytest

from ridechaos.explore import _compute as C
from ridechaos.explore import _fields as F
from ridechaos.explore import _files
from ridechaos.model import STATE_NAMES

TEXTS = {k: F.text_of(v) for k, v in F.DEFAULTS.items()}


def test_poincare_period_one_is_one_point_with_its_spread_stated():
    rng = np.random.default_rng(1)
    x = 0.005409375 + 2.6e-8 * rng.random(300)
    tol = 15e-6
    a = C.poincare_axis(x, tol)
    assert a["offset"] != 0 and abs(a["offset"] - 0.005409) < 1e-5
    assert a["spread"] == pytest.approx(np.ptp(x))
    lo, hi = a["range"]
    assert hi - lo >= C.MIN_SPAN_TOLERANCES * tol * (1 - 1e-12)
    # every point within the range, and all of them in the middle 1/1000 of it: one dot
    v = a["values"]
    assert lo < v.min() and v.max() < hi and np.ptp(v) < (hi - lo) / 1000
    assert a["one_point"]
    np.testing.assert_allclose(v + a["offset"], x, rtol=0, atol=1e-18)


def test_poincare_wide_spread_keeps_plain_values():
    x = np.linspace(-0.01, 0.02, 50)
    a = C.poincare_axis(x, 15e-6)
    assert a["offset"] == 0 and not a["one_point"]
    assert a["range"][0] <= -0.01 and a["range"][1] >= 0.02


def test_poincare_view_labels_carry_offset_and_unit():
    from ridechaos.model import vehicle_preset
    from ridechaos.road import HumpField

    sec = np.zeros((100, 8))
    sec[:, 0] = 0.005409375 + 1e-9 * np.arange(100)
    sec[:, 1] = 1e-9 * np.arange(100)
    pv = C.poincare_view(sec, 0, 1, vehicle_preset("paper"), HumpField(), 5.0)
    assert pv["x"]["label"].startswith("x_b − 0.0054") and pv["x"]["label"].endswith("[m]")
    assert pv["y"]["label"] == "dx_b [m/s]"
    assert "spread x_b 9.9e-08 m" in pv["note"] and "one point" in pv["note"]


def test_field_messages_name_the_page_field():
    _, errors = F.check({**TEXTS, "speed": "abc", "steps": "0", "h": "-0.01"})
    assert errors["speed"] == "speed: 'abc' is not a number"
    assert errors["steps"].startswith("steps per period must be a whole number >= 8")
    assert errors["h"].startswith("hump height h must be a finite number >= 0 m")
    _, errors = F.check({**TEXTS, "speed": "1e9"})
    assert "at most 1000 km/h" in errors["speed"]
    # the ramp is refused against this road's length, not the default one
    assert "a" in F.check({**TEXTS, "a": "0.4"})[1]
    assert F.check({**TEXTS, "a": "0.4", "S1": "1.0"})[1] == {}
    assert F.check(TEXTS)[1] == {}


def test_round_window_and_decimation():
    assert F.round_window(39.99999123, 20.000012) == (20.0, 40.0)
    assert F.round_window(54.1234, 54.3456) == (54.1234, 54.3456)
    assert C.decimation(256) == 8
    assert C.decimation(300) == 6  # 50 samples a period, the same phases every period
    assert C.decimation(257) == 1


def test_comfort_is_computed_when_steps_are_not_a_multiple_of_32():
    from ridechaos.integrate import Numerics
    from ridechaos.model import vehicle_preset
    from ridechaos.road import HumpField

    num = Numerics(steps_per_period=300, transient=5.0, periods=20)
    d = C.one_speed(54.2, vehicle_preset("paper"), HumpField(), num)
    assert d["status"] == "ok" and d["samples_per_period"] == 50
    assert d["comfort"]["status"] == "ok"
    assert np.median(np.diff(d["t"])) == pytest.approx(d["period_s"] / 50)


def _fake_one():
    sec = np.column_stack([np.float64(0.005) + np.zeros(5)] * 8)
    return {"speed_kmh": np.float64(29.5), "section": sec, "class": "chaotic",
            "lle": np.float64(0.228), "status": "ok", "f0": np.float64(8.19)}  # fmt: skip


def _toml():
    from ridechaos.explore._fields import build

    values = F.check({**TEXTS, "speed": "29.5", "h": "0.09", "from": "20.0", "to": "40.0"},
                     {"m_b": 700.0})[0]  # fmt: skip
    return values, _files.config_toml(values, *build(values, {"m_b": 700.0}), {"m_b": 700.0})


def _config_in(text):
    """The TOML file in a CSV's header: the comment lines after the one that announces it."""
    lines = [line for line in text.splitlines() if line.startswith("#")]
    start = next(i for i, line in enumerate(lines) if line.startswith("# the configuration"))
    return "\n".join(line[2:] for line in lines[start + 1:])


def _data(text):
    return [line for line in text.splitlines() if not line.startswith("#")]


def test_section_csv_plain_numbers_header_and_class():
    text = _files.section_csv(_fake_one(), _toml()[1])
    assert "np.float64" not in text and "float64" not in text
    head = [line for line in text.splitlines() if line.startswith("#")]
    assert "# speed_kmh = 29.5" in head and "# motion_class = chaotic" in head
    assert "# [road]" in head and "# h = 0.09" in head and "# m_b = 700.0" in head
    rows = _data(text)
    assert rows[0] == ",".join(["n", *STATE_NAMES, "motion_class"])
    assert all(r.endswith(",chaotic") for r in rows[1:])
    got = np.loadtxt(io.StringIO("\n".join(rows[1:])), delimiter=",", usecols=range(1, 9))
    np.testing.assert_array_equal(got, _fake_one()["section"])


def test_window_csv_plain_numbers_and_class_column():
    res = {"kmh": np.array([30.0, 30.5]), "classes": ["chaotic", "period-1"],
           "lle": np.array([0.33110292238695166, -0.2])}  # fmt: skip
    text = _files.window_csv(res, _toml()[1])
    assert "np.float64" not in text
    rows = _data(text)
    assert rows == ["speed_kmh,motion_class,lle_per_s", "30.0,chaotic,0.33110292238695166",
                    "30.5,period-1,-0.2"]  # fmt: skip
    # the header is the configuration: without its '# ' it is a TOML file
    conf = _config_in(text)
    assert tomllib.loads(conf)["explore"]["speed"] == 29.5


def test_toml_round_trips_through_explore_config(tmp_path):
    from ridechaos.cli._explore import _initial

    values, text = _toml()
    data = tomllib.loads(text)
    assert data["explore"] == {"speed": 29.5, "from": 20.0, "to": 40.0, "speeds": 141,
                               "variable": "x_b"}  # fmt: skip
    path = tmp_path / "view.toml"
    path.write_text(text)
    init = _initial(str(path))
    assert init.pop("overrides") == {"m_b": 700.0}
    for key, value in init.items():
        assert values[key] == value, key
    assert set(init) >= {"speed", "from", "to", "speeds", "h", "S1", "S2", "steps", "var"}


@pytest.mark.parametrize("toml, names", [
    ("[vehicle]\nmb = 1.0\n", "unknown key vehicle.mb; allowed: preset, force_law, m_b"),
    ("[road]\nn_humps = 3\n", "road.n_humps is not taken by the explorer; allowed in [road]: "
                              "h, S1, S2, a"),
    ("[numerics]\nsteps = 64\n", "unknown key numerics.steps; allowed in [numerics]: "
                                 "steps_per_period"),
    ("[view]\nspeed = 3.0\n", "unknown section [view]"),
    ("[explore]\nspeed = 0.0\n", "explore.speed: speed must be > 0"),
    ("[road]\nh = -1.0\n", "road.h: hump height h must be a finite number >= 0 m"),
    ("[numerics]\nperiods = 2.5\n", "numerics.periods = 2.5 must be a whole number"),
    ("[vehicle]\nm_b = -5.0\n", "[vehicle]"),
])  # fmt: skip
def test_config_refuses_every_key_it_does_not_apply(tmp_path, capsys, toml, names):
    pytest.importorskip("panel")  # the command asks for Panel before it reads the file
    from ridechaos.cli import main

    path = tmp_path / "c.toml"
    path.write_text(toml)
    assert main(["explore", "--no-browser", "--config", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and names in err and "Traceback" not in err


def test_config_applies_vehicle_parameters(tmp_path):
    from ridechaos.cli._explore import _initial

    path = tmp_path / "c.toml"
    path.write_text('[vehicle]\npreset = "paper"\nm_b = 700.0\nk_f2 = 20000.0\n')
    init = _initial(str(path))
    assert init["overrides"] == {"m_b": 700.0, "k_f2": 20000.0}
    veh = F.build(F.check({**TEXTS})[0], init["overrides"])[0]
    assert veh.m_b == 700.0 and veh.k_f2 == 20000.0


def test_host_that_does_not_resolve_is_one_line_before_any_network_call(capsys, monkeypatch):
    pytest.importorskip("panel")
    import ridechaos.cli._explore as E
    import ridechaos.explore._app as A

    def no(*_a, **_k):
        raise AssertionError("a network call after the failed resolution")

    monkeypatch.setattr(E, "_free_port", no)
    monkeypatch.setattr(A, "serve", no)
    from ridechaos.cli import main

    assert main(["explore", "--no-browser", "--host", "no-such-host.invalid"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "cannot resolve 'no-such-host.invalid'" in err
