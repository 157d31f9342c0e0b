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
