"""``ridechaos sweep`` and ``ridechaos analyze``."""

import csv
import json

import pytest

import ridechaos as rc
from ridechaos.cli import main

FAST = ["--transient", "3", "--periods", "40", "--steps-per-period", "64"]


def test_analyze_json_explains_its_class(tmp_path, capsys):
    assert main(["analyze", "--speed", "54.2", "--json", "--out", str(tmp_path),
                 "--variable", "x_b"]) == 0  # fmt: skip
    obj = json.loads(capsys.readouterr().out)
    for key in ("class", "period", "lle", "lle_uncertainty", "section_drift", "section", "reason",
                "spectrum"):  # fmt: skip
        assert key in obj
    assert obj["class"] == "period-1" and obj["period"] == 1
    assert obj["lle"] < 0 and obj["lle"] + 3 * obj["lle_uncertainty"] < 0
    assert obj["section_drift"] < obj["thresholds"]["tol"]
    assert set(obj["section"]) == set(rc.STATE_NAMES) and len(obj["section"]["x_b"]) == 300
    # the spectrum's largest exponent (eight shadows) agrees with the tangent estimate
    assert obj["spectrum"][0] == pytest.approx(obj["lle"], abs=3 * obj["lle_uncertainty"])
    assert any(f.endswith(".png") for f in obj["files"]) and any(f.endswith(".svg")
                                                                 for f in obj["files"])


def test_analyze_short_transient_is_never_quasi_periodic_or_chaotic(capsys):
    assert main(["analyze", "--speed", "54.2", "--json", "--no-files", "--transient", "5"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["class"] in ("transient", "undetermined") and obj["period"] is None
    assert obj["section_drift"] > obj["thresholds"]["tol"]


def test_sweep_writes_dataset_figures_and_regions(tmp_path):
    out = tmp_path / "sw"
    code = main(["sweep", "--from", "40", "--to", "44", "--step", "1", "--out", str(out),
                 "--compare-transient", "1", "--quiet", *FAST])  # fmt: skip
    assert code == 0
    for name in ("sweep.nc", "bifurcation.png", "bifurcation.svg", "regions.csv", "regions.json",
                 "sweep_short_transient.nc", "bifurcation_short_transient.png"):  # fmt: skip
        assert (out / name).is_file(), name
    rows = list(csv.DictReader(open(out / "regions.csv")))
    assert {r["transient_s"] for r in rows} == {"3.0", "1.0"}
    assert sum(int(r["n_speeds"]) for r in rows) == 10
    ds = rc.io.load_dataset(out / "sweep.nc")
    assert ds.sizes["speed"] == 5 and "motion_class" in ds and "lle" in ds


def test_sweep_pass_mode(tmp_path):
    out = tmp_path / "p"
    assert main(["sweep", "--mode", "decelerate", "--out", str(out), "--quiet",
                 "--steps-per-period", "64"]) == 0  # fmt: skip
    ds = rc.io.load_dataset(out / "sweep.nc")
    assert ds.sizes["sample"] > 100
    assert json.loads((out / "regions.json").read_text())[0]["class"].startswith("not defined")


@pytest.mark.parametrize("argv, words", [
    (["sweep", "--from", "50", "--to", "40"], "--to"),
    (["sweep", "--step", "0"], "--step"),
    (["sweep", "--mode", "sideways"], "--mode"),
    (["analyze"], "--speed"),
    (["analyze", "--speed", "-1"], "--speed"),
    (["analyze", "--speed", "50", "--variable", "dx_b"], "--variable"),
])  # fmt: skip
def test_bad_input_exit_2(argv, words, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err


def _short_record_lle(speed_kmh, h, numerics):
    """The exponent of the ``numerics.periods`` record alone, as a sweep computes it."""
    from ridechaos.analysis import constant_sweep

    ds = constant_sweep([rc.kmh_to_ms(speed_kmh)], road=rc.HumpField(h=h), numerics=numerics)
    return float(ds["lle"].values[0]), float(ds["lle_uncertainty"].values[0])


def test_analyze_reports_the_extended_exponent_and_keeps_the_short_one(capsys):
    """Where the record extends itself, ``lle`` is the longer record's estimate, the class and
    its reason are read with it, and the short record's estimate stays beside it."""
    assert main(["analyze", "--speed", "29.5", "--hump-height", "0.09", "--json", "--no-files",
                 *FAST]) == 0  # fmt: skip
    obj = json.loads(capsys.readouterr().out)
    ext, short = obj["lle_extended"], obj["lle_short"]
    assert ext is not None and ext["periods"] > 40  # 40 periods were extended
    assert obj["lle"] == ext["lle"] and obj["lle_uncertainty"] == ext["uncertainty"]
    assert obj["lle_periods"] == ext["periods"]
    want = _short_record_lle(29.5, 0.09, rc.Numerics(transient=3, periods=40, steps_per_period=64))
    assert short["periods"] == 40
    assert short["lle"] == pytest.approx(want[0], rel=1e-12)
    assert short["uncertainty"] == pytest.approx(want[1], rel=1e-12)
    assert short["lle"] != obj["lle"]
    assert short["uncertainty"] > 10 * obj["lle_uncertainty"]  # the short record is far coarser
    # the reason cites the reported exponent, not the short one
    assert f"LLE {obj['lle']:.3g}" in obj["reason"]
    assert f"{short['lle']:.3g}" not in obj["reason"]
    # and the class is the same rules read with it: positive beyond its band is chaotic
    band = max(3 * obj["lle_uncertainty"], obj["thresholds"]["lle_floor_used"])
    assert obj["lle"] > band and obj["class"] == "chaotic"
    assert short["class"] == "undetermined" and "within" in short["reason"]


def test_analyze_text_names_the_record_of_its_exponent(capsys):
    assert main(["analyze", "--speed", "29.5", "--hump-height", "0.09", "--no-files",
                 *FAST]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "over 10240 periods" in out and "the 40-period record gave" in out


def test_analyze_without_extension_reports_the_short_record(capsys):
    assert main(["analyze", "--speed", "54.2", "--json", "--no-files"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["class"] == "period-1" and obj["lle_extended"] is None
    assert obj["lle_periods"] == 300
    assert obj["lle"] == obj["lle_short"]["lle"] and obj["reason"] == obj["lle_short"]["reason"]


def test_analyze_at_29_5_kmh_over_90_mm_humps_reports_the_long_run_exponent(capsys):
    """The issue's case: the 300-period record says 0.228 +- 0.064 1/s, the extended one about
    0.14-0.15 (independent long runs: 0.15 +- 0.01); ``lle`` and the reason are the latter."""
    assert main(["analyze", "--speed", "29.5", "--hump-height", "0.09", "--json",
                 "--no-files"]) == 0  # fmt: skip
    obj = json.loads(capsys.readouterr().out)
    assert obj["lle_short"]["lle"] > 0.2 and obj["lle_short"]["periods"] == 300
    assert 0.12 < obj["lle"] < 0.17 and obj["lle"] == obj["lle_extended"]["lle"]
    assert obj["class"] == "chaotic" and f"LLE {obj['lle']:.3g} 1/s" in obj["reason"]
