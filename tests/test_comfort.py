"""Comfort (ISO 2631-1), road holding, speed advice, chaos maps, config files."""

import json

import numpy as np
import pytest

import ridechaos as rc
from ridechaos.cli import main
from ridechaos.comfort import (
    AdviceLimits,
    comfort_band,
    ride_measures,
    vdv,
    vibration_measures,
    weighting,
)

# ISO 2631-1:1997 Table 3, weighting factors x 1000 at one-third-octave centre frequencies
TABLE3_WK = {0.1: 31.2, 0.5: 418, 1.0: 482, 2.0: 531, 4.0: 967, 5.0: 1039, 6.3: 1054,
             8.0: 1036, 10.0: 988, 16.0: 768, 31.5: 405, 63.0: 186, 80.0: 132}  # fmt: skip
TABLE3_WD = {0.1: 62.4, 0.5: 853, 1.0: 1011, 2.0: 890, 4.0: 512, 5.0: 409, 6.3: 323,
             8.0: 253, 16.0: 125, 31.5: 63.2, 63.0: 29.5, 80.0: 21.1}  # fmt: skip


@pytest.mark.parametrize("name, table", [("Wk", TABLE3_WK), ("Wd", TABLE3_WD)])
def test_weightings_match_the_standards_table(name, table):
    f = np.array(list(table))
    got = np.abs(weighting(f, name)) * 1000
    # the table is rounded to three figures; ISO 8041 allows far more (+-1 dB in band)
    np.testing.assert_allclose(got, list(table.values()), rtol=0.01)


def test_weightings_at_the_iso8041_reference_frequency():
    f = 100 / (2 * np.pi)  # 100 rad/s
    assert abs(weighting(f, "Wd")) == pytest.approx(0.1261, abs=2e-4)
    assert abs(weighting(f, "We")) == pytest.approx(0.06287, abs=2e-5)


def test_weighted_rms_of_a_sine_is_weighted_amplitude_over_root_two():
    fs, f0, amp = 512.0, 4.0, 1.3
    t = np.arange(int(20 * fs)) / fs  # a whole number of periods
    m = vibration_measures(amp * np.sin(2 * np.pi * f0 * t), fs, "Wk")
    assert m["a_w"] == pytest.approx(abs(weighting(f0, "Wk")) * amp / np.sqrt(2), rel=1e-9)
    assert m["crest_factor"] == pytest.approx(np.sqrt(2), rel=1e-3)


def test_vdv_of_a_known_signal():
    fs, amp, duration = 1000.0, 2.0, 8.0
    t = np.arange(int(duration * fs)) / fs
    # integral of sin^4 over whole periods is 3/8 of the duration
    assert vdv(amp * np.sin(2 * np.pi * 5 * t), fs) == pytest.approx(amp * (3 * duration / 8) ** 0.25,
                                                                     rel=1e-6)
    assert vdv(np.full(1000, 1.0), 1000.0) == pytest.approx(1.0)


def test_comfort_bands():
    assert comfort_band(0.2) == ["not uncomfortable"]
    assert comfort_band(0.55) == ["a little uncomfortable", "fairly uncomfortable"]
    assert comfort_band(3.0) == ["extremely uncomfortable"]


def test_static_car_has_no_dynamic_load_and_no_lift_off():
    m = ride_measures(rc.kmh_to_ms(50.0), road=rc.HumpField(h=0.0),
                      numerics=rc.Numerics(transient=2.0, periods=20))  # fmt: skip
    assert m["status"] == "ok"
    assert max(m["tyre_load_rms"]) < 1e-12 and max(m["tyre_load_peak"]) < 1e-12
    assert m["lift_off_fraction"] == [0.0, 0.0]
    assert m["a_w_seat"] < 1e-12 and max(m["travel_peak"]) < 1e-12


def test_comfort_gets_worse_towards_the_wheel_hop_resonance():
    num = rc.Numerics(transient=30.0, periods=60)
    slow = ride_measures(rc.kmh_to_ms(30.0), numerics=num)
    fast = ride_measures(rc.kmh_to_ms(90.0), numerics=num)
    assert slow["a_v_total"] > fast["a_v_total"] > 0
    assert 0 < fast["tyre_load_peak"][0] < slow["tyre_load_peak"][0] < 1


def test_advise_json_agrees_with_sweep(tmp_path, capsys):
    args = ["--from", "30", "--to", "60", "--step", "5", "--transient", "30", "--periods", "60"]
    assert main(["advise", *args, "--json", "--no-files", "--quiet"]) == 0
    advice = json.loads(capsys.readouterr().out)
    assert main(["sweep", *args, "--out", str(tmp_path), "--quiet"]) == 0
    ds = rc.io.load_dataset(tmp_path / "sweep.nc")
    assert [r["class"] for r in advice["speeds"]] == [str(c) for c in ds["motion_class"].values]
    advised = {r["speed_kmh"] for r in advice["speeds"] if r["advised"]}
    in_windows = {r["speed_kmh"] for r in advice["speeds"]
                  if any(w["from_kmh"] <= r["speed_kmh"] <= w["to_kmh"] for w in advice["windows"])}
    assert advised == in_windows
    for r in advice["speeds"]:
        assert r["advised"] == (not r["reasons"])
    # docs/comfort.md: 35 km/h and up is advised; at 30 km/h the seat passes the a_v limit
    assert advised == {35.0, 40.0, 45.0, 50.0, 55.0, 60.0}
    slow = advice["speeds"][0]
    assert slow["speed_kmh"] == 30.0 and any("a_v" in why for why in slow["reasons"])


def test_advice_limits_validate():
    with pytest.raises(ValueError, match="max_total"):
        AdviceLimits(max_total=0.0)


def test_chaos_map_small(tmp_path):
    from ridechaos.analysis import chaos_map

    ds = chaos_map(rc.kmh_to_ms(np.array([40.0, 60.0])), "hump-height", [0.01, 0.02],
                   numerics=rc.Numerics(transient=5.0, periods=30))  # fmt: skip
    assert ds["lle"].dims == ("value", "speed") and ds["lle"].shape == (2, 2)
    assert main(["map", "--values", "0.01,0.03", "--from", "40", "--to", "50", "--step", "10",
                 "--transient", "5", "--periods", "30", "--out", str(tmp_path), "--quiet"]) == 0
    assert (tmp_path / "map.png").is_file() and (tmp_path / "map.nc").is_file()


def test_config_file_and_flags(tmp_path, capsys):
    cfg = tmp_path / "humps.toml"
    cfg.write_text("[road]\nh = 0.02\nS1 = 0.6\n[numerics]\ntransient = 2.0\nperiods = 10\n")
    assert main(["simulate", "--speed", "50", "--config", str(cfg), "--json", "--no-files"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["configuration"]["road"]["h"] == 0.02 and obj["configuration"]["road"]["S1"] == 0.6
    assert main(["simulate", "--speed", "50", "--config", str(cfg), "--hump-height", "0.01",
                 "--json", "--no-files"]) == 0  # fmt: skip
    assert json.loads(capsys.readouterr().out)["configuration"]["road"]["h"] == 0.01
    bad = tmp_path / "bad.toml"
    for text, words in (("[road]\nheight = 1\n", "unknown key road.height"),
                        ("[tyres]\nk = 1\n", "unknown section"),
                        ("[road]\nh = 'high'\n", "must be a float"),
                        ("[road\n", "not valid TOML")):  # fmt: skip
        bad.write_text(text)
        assert main(["simulate", "--speed", "50", "--config", str(bad)]) == 2
        err = capsys.readouterr().err
        assert words in err and err.count("\n") == 1


def test_mtvv_of_a_burst_is_its_running_rms():
    """One second of a 4 m/s^2 sine inside ten quiet seconds: the running r.m.s. over 1 s peaks
    at the burst's r.m.s. (4 / sqrt 2), while a_w over the record is diluted by sqrt(11)."""
    from ridechaos.comfort._iso2631 import mtvv, rms

    fs = 1000.0
    t = np.arange(int(11 * fs)) / fs
    a = np.where((t >= 5) & (t < 6), 4.0 * np.sin(2 * np.pi * 8 * t), 0.0)
    # the 1 s window that holds the burst holds 8 whole periods: sin^2 averages to 1/2 exactly
    assert mtvv(a, fs) == pytest.approx(4 / np.sqrt(2), rel=1e-9)
    assert rms(a) == pytest.approx(4 / np.sqrt(2) / np.sqrt(11), rel=1e-3)
    assert mtvv(np.full(500, 3.0), fs) == pytest.approx(3.0)  # a record shorter than 1 s
