"""Input the commands refuse before any work: grids too fine to allocate, hump settings out of
their range. Each refusal is one line, exit 2, no traceback, and nothing written."""

import pytest

from ridechaos.cli import main
from ridechaos.road import parse_road


@pytest.mark.parametrize("argv, words", [
    (["sweep", "--from", "30", "--to", "100", "--step", "1e-9"], ["--step", "7e+10 speeds",
                                                                 "RK4 steps"]),
    (["sweep", "--step", "1e-300"], ["--step", "RK4 steps"]),
    (["advise", "--step", "1e-9"], ["--step", "7e+10 speeds"]),
    (["ride", "--from", "10", "--to", "60", "--step", "1e-9"], ["--step", "5e+10", "at most"]),
    (["map", "--values", "0:1:1e-12"], ["--values", "1e+12", "at most"]),
    (["map", "--boundary-step", "1e-9"], ["--boundary-step", "at most"]),
])  # fmt: skip
def test_a_grid_too_fine_is_refused_before_it_is_allocated(argv, words, tmp_path, capsys):
    """The grid is counted, not made: a step of 1e-9 km/h once allocated 522 GiB and died with
    a MemoryError; now it is one line, exit 2, and the output folder is not even made."""
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


@pytest.mark.parametrize("text, words", [
    ("uk-round-top:spacing=-1", "spacing (start to start) must be a finite number > 0 m"),
    ("uk-round-top:count=1,spacing=0", "spacing"),
    ("uk-round-top:count=3,spacing=-1", "at least the hump length"),
    ("watts:ramp=-1", "ramp length applies to trapezoid and flat-top humps only"),
    ("paper:ramp=-0.1", "ramp length must be a finite number > 0"),
    ("humps:shape=trapezoid,dx=-1", "dx must be a finite number > 0"),
    ("humps:height=-0.01", "hump height must be between 0 and 0.5 m"),
    ("humps:length=0", "hump length must be a finite number > 0"),
    ("paper:count=0", "count must be a whole number from 1"),
    ("uk-round-top:run_out=-2", "run_out must be a finite number >= 0"),
    ("iso8608:C,run_in=-5", "run_in must be a finite number >= 0"),
    ("iso8608:C,seed=-1", "seed must be a whole number >= 0"),
])  # fmt: skip
def test_hump_settings_out_of_range_are_refused_by_name(text, words, tmp_path, capsys):
    """At the road's own level (parse_road, the builders) and so at every command that takes a
    road: the message names the parameter and the range allowed."""
    with pytest.raises(ValueError) as exc:
        parse_road(text)
    assert words in str(exc.value)
    out = tmp_path / "road"
    assert main(["road", text, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err and "Traceback" not in err
    assert not out.exists()


def test_a_periodic_road_refuses_a_negative_spacing(tmp_path, capsys):
    out = tmp_path / "sim"
    assert main(["simulate", "--speed", "30", "--road", "uk-round-top:spacing=-1",
                 "--out", str(out)]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "spacing must be at least the hump length" in err
    assert not out.exists()


def test_the_presets_still_build():
    for name in ("paper", "uk-round-top", "watts", "uk-sinusoidal", "flat-top-table",
                 "speed-cushion", "rumble-strip", "uk-round-top:count=1,spacing=2"):  # fmt: skip
        assert parse_road(name).length > 0
