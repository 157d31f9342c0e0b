"""The numbers the README and the docs state, as tests: if the model changes, they must change.

The long ones are marked ``slow``; ``.ci/run`` runs them after the default suite.
"""

import json

import numpy as np
import pytest

import ridechaos as rc
from ridechaos.cli import main
from ridechaos.integrate import modes

# docs/model.md, the mode table of the preloaded law: (frequency in Hz, damping ratio), as
# printed there (the last digit is the precision the docs give)
MODE_TABLE = [(0.96, 0.035), (1.63, 0.061), (8.03, 0.09), (8.14, 0.10)]


def test_mode_table_of_the_docs():
    found = modes(rc.Vehicle())
    assert len(found) == 4
    for m, (f, zeta) in zip(found, MODE_TABLE, strict=True):
        assert m["frequency_hz"] == pytest.approx(f, rel=0.01)
        assert m["damping_ratio"] == pytest.approx(zeta, abs=0.005)


def test_slowest_decay_time_of_the_docs():
    """docs/reproduction.md: the body's 1 Hz mode rings down with a time constant of 4.7 s."""
    rate = min(m["damping_ratio"] * 2 * np.pi * m["frequency_hz"] for m in modes(rc.Vehicle()))
    assert 1 / rate == pytest.approx(4.7, abs=0.05)


def _json(argv, capsys):
    capsys.readouterr()
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.slow
def test_advice_for_the_papers_humps_is_35_to_100_kmh(capsys):
    """README and docs/comfort.md: one advised window, 35-100 km/h; below it the wheel hop."""
    out = _json(["advise", "--json", "--no-files", "--quiet"], capsys)
    assert [(w["from_kmh"], w["to_kmh"]) for w in out["windows"]] == [(35.0, 100.0)]
    below = [r for r in out["speeds"] if r["speed_kmh"] < 35]
    assert below and all(not r["advised"] for r in below)
    assert max(r["a_v_total"] for r in below) > 1.0


@pytest.mark.slow
def test_chaos_at_90mm_humps_near_the_wheel_hop(capsys):
    """docs/comfort.md: at 29.5 km/h and 90 mm the exponent is 0.143 +- 0.016 1/s (the record
    extended to 19,200 periods; the 300-period record's 0.23 +- 0.06 is kept as lle_short), the
    motion is chaotic; within the paper's 15 mm humps the same speed is period-1."""
    out = _json(["analyze", "--speed", "29.5", "--hump-height", "0.09", "--json"], capsys)
    assert out["class"] == "chaotic"
    assert out["lle"] == pytest.approx(0.143, abs=0.02)
    assert out["lle_short"]["lle"] == pytest.approx(0.23, abs=0.06)
    paper = _json(["analyze", "--speed", "29.5", "--json"], capsys)
    assert paper["class"] == "period-1" and paper["lle"] < 0
