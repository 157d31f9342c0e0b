"""``ridechaos orbit`` and ``ridechaos continue``."""

import json

import numpy as np
import pytest

from ridechaos.cli import main
from ridechaos.cli._orbit import PARAMETERS


def test_cli_parameters_are_the_libraries():
    from ridechaos.analysis import CONTINUATION_PARAMETERS

    assert set(PARAMETERS) == set(CONTINUATION_PARAMETERS)


def test_orbit_json(capsys):
    assert main(["orbit", "--speed", "54.2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["converged"] and out["stable"] and out["newton_iterations"] <= 5
    mu = np.array(out["multipliers"])
    assert mu.shape == (8, 2) and np.hypot(*mu.T).max() == pytest.approx(out["max_modulus"])
    assert set(out["point"]) == {"x_b", "dx_b", "theta", "dtheta", "x_f", "dx_f", "x_r", "dx_r"}
    assert out["events"]["damper_switch_front"] == 2 and out["saltations"] == 0
    assert out["liouville_residual"] < 1e-8
    assert max(out["floquet_exponents"]) == pytest.approx(-0.213, abs=0.005)


def test_continue_writes_branch_bifurcations_and_figure(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["continue", "--parameter", "hump-height", "--from", "0.03", "--to", "0.05",
                 "--speed", "29.5", "--out", str(out), "--json"]) == 0  # fmt: skip
    summary = json.loads(capsys.readouterr().out)
    kinds = [b["kind"] for b in summary["bifurcations"]]
    assert "torus" in kinds and not summary["stable_everywhere"]
    for name in ("branch.nc", "bifurcations.json", "branch.png", "branch.svg"):
        assert (out / name).stat().st_size > 500
    from ridechaos.io import load_dataset

    ds = load_dataset(out / "branch.nc")
    assert ds.sizes["point_index"] == summary["points"]
    assert json.loads((out / "bifurcations.json").read_text()) == summary["bifurcations"]
    torus = next(b for b in summary["bifurcations"] if b["kind"] == "torus")
    assert torus["criticality"] == "supercritical" and torus["coefficient"] < 0
    assert main(["continue", "--parameter", "hump-height", "--from", "0.03", "--to", "0.05",
                 "--speed", "29.5", "--out", str(out)]) == 0  # fmt: skip
    assert "torus" in capsys.readouterr().out.split("supercritical")[0]


@pytest.mark.parametrize("argv, words", [
    (["orbit", "--speed", "-3"], "must be a speed > 0"),
    (["orbit", "--speed", "50", "--humps", "5"], "endless hump field"),
    (["continue", "--parameter", "hump-height", "--from", "0.01", "--to", "0.02"],
     "must be a speed > 0"),
    (["continue", "--parameter", "speed", "--from", "40", "--to", "40"], "two different"),
    (["continue", "--parameter", "mass", "--from", "1", "--to", "2"], "Invalid value"),
    (["map", "--boundary-curves"], "needs --boundary-step"),
])  # fmt: skip
def test_bad_input_exit_2(argv, words, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path)] if argv[0] in ("continue", "map") else argv) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_map_draws_the_boundary_traced_by_two_parameter_continuation(tmp_path, capsys):
    """``map --boundary-step 1 --boundary-curves``: the traced curves pass through the per-speed
    boundary points and are saved and drawn with the map."""
    from ridechaos.io import load_dataset

    out = tmp_path / "m"
    assert main(["map", "--from", "28", "--to", "30", "--step", "1", "--values", "0.04:0.06:0.01",
                 "--transient", "2", "--periods", "30", "--boundary-step", "1",
                 "--boundary-curves", "--quiet", "--out", str(out)]) == 0  # fmt: skip
    ds = load_dataset(out / "map.nc")
    assert ds.sizes["curve"] >= 1 and set(ds["curve_kind"].values) == {"torus"}
    cs, cv = ds["curve_speed"].values, ds["curve_value"].values
    checked = 0
    for v, h in zip(ds["boundary_speed"].values, ds["loss_value"].values, strict=True):
        if not np.isfinite(h):
            continue
        # some segment of a traced curve crosses this speed within 0.2 mm of the boundary
        hits = []
        for c_s, c_v in zip(cs, cv, strict=True):
            ok = np.isfinite(c_s)
            a_s, a_v = c_s[ok], c_v[ok]
            for k in range(a_s.size - 1):
                lo, hi = sorted((a_s[k], a_s[k + 1]))
                if lo <= v <= hi and hi > lo:
                    f = (v - a_s[k]) / (a_s[k + 1] - a_s[k])
                    hits.append(abs(a_v[k] + f * (a_v[k + 1] - a_v[k]) - h))
        assert hits and min(hits) < 2e-4, (v, h, hits)
        checked += 1
    assert checked >= 2
    assert (out / "map.png").exists()
