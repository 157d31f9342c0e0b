"""``ridechaos reproduce --quick``: every file, the tables' columns, the paper's claims."""

import csv
import hashlib
import json

import pytest

from ridechaos.cli import main
from ridechaos.reproduce import CASES

pytestmark = pytest.mark.slow  # the whole --quick reproduction, about a minute

FIGURES = ["fig08_constant_bifurcation", "fig08_constant_bifurcation_short_transient",
           "fig08_fixed_step_smear",
           "fig09_constant_x_b_37p50kmh", "fig10_constant_x_b_54p20kmh",
           "fig11_constant_x_b_67p20kmh", "fig12_decelerate_pass", "fig12_decelerate_quasistatic",
           "fig13_decelerate_theta", "fig14_decelerate_theta", "fig15_decelerate_theta",
           "fig16_decelerate_theta", "fig17_accelerate_pass", "fig17_accelerate_quasistatic",
           "fig18_accelerate_theta", "fig19_accelerate_theta", "fig20_accelerate_theta"]  # fmt: skip
DATA = ["constant.nc", "constant_short_transient.nc", "orbits.nc", "decelerate_pass.nc",
        "decelerate_quasistatic.nc", "accelerate_pass.nc", "accelerate_quasistatic.nc"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--quick", "--quiet", "--out", str(out)]) == 0
    return out


def test_every_file_is_there(run):
    for stem in FIGURES:
        for ext in ("png", "svg"):
            assert (run / f"{stem}.{ext}").stat().st_size > 5_000, stem
    for name in DATA + ["report.html", "report.md", "manifest.json", "regions.csv",
                        "regions.json", "claims.csv", "claims.json", "sensitivity.csv"]:
        assert (run / name).is_file(), name


def test_manifest_lists_every_file_with_its_checksum(run):
    man = json.loads((run / "manifest.json").read_text())
    listed = {f["path"]: f for f in man["files"]}
    on_disk = {p.name for p in run.iterdir()} - {"manifest.json"}
    assert on_disk == set(listed)
    for name, entry in listed.items():
        assert hashlib.sha256((run / name).read_bytes()).hexdigest() == entry["sha256"]
    assert man["configuration"]["vehicle"]["m_b"] == 1180.0 and man["ridechaos_version"]


def test_claims_table_holds_every_claim_of_the_paper(run):
    rows = list(csv.DictReader(open(run / "claims.csv")))
    assert set(rows[0]) >= {"case", "claim", "verdict", "match", "found", "found_short_transient"}
    for case, meta in CASES.items():
        mine = [r for r in rows if r["case"] == case]
        assert len(mine) == len(meta["claims"])
        for r, (motion, lo, hi) in zip(mine, meta["claims"], strict=True):
            assert r["claim"] == f"{motion} {lo:.2f}-{hi:.2f} km/h"
            assert r["verdict"] in ("agrees", "partly", "differs")
    # README and docs/reproduction.md: the two periodic claims agree, the eight others differ
    verdicts = [(r["claim"].split()[0], r["verdict"]) for r in rows]
    assert sorted(v for _, v in verdicts) == ["agrees"] * 2 + ["differs"] * 8
    assert all((m == "periodic") == (v == "agrees") for m, v in verdicts)
    # the orbits' evidence beside each claim: certified stable, no bifurcation on the branch
    for r in rows:
        assert float(r["orbit_max_modulus"]) < 1 and r["orbit_all_stable"] == "True"
        assert r["nearest_bifurcation_kmh"] == ""


def test_regions_and_sensitivity_tables(run):
    rows = list(csv.DictReader(open(run / "regions.csv")))
    assert set(rows[0]) == {"case", "transient", "class", "from_kmh", "to_kmh", "n_speeds",
                            "boundary_kmh"}  # fmt: skip
    assert {r["case"] for r in rows} == set(CASES)
    sens = list(csv.DictReader(open(run / "sensitivity.csv")))
    settings = {r["setting"] for r in sens}
    assert settings >= {"baseline", "force law", "ramp length a [m]", "damper pairing",
                        "transient [s]", "steps per period"}  # fmt: skip


def test_report_labels_the_papers_figures(run):
    text = (run / "report.md").read_text()
    for n in range(8, 21):
        assert f"Fig. {n}" in text
    page = (run / "report.html").read_text()
    assert page.count("data:image/png;base64,") >= 16 and "<table>" in page
