"""The README's two newcomer commands, and CI running the same test command."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TEST_COMMAND = 'pip install ".[test]" && python -m pytest'
MAIN_COMMAND = "pip install . && ridechaos reproduce"


def test_readme_has_the_two_commands():
    text = (ROOT / "README.md").read_text()
    assert MAIN_COMMAND in text and TEST_COMMAND in text


def test_ci_runs_the_readme_test_command():
    lines = (ROOT / ".ci" / "run").read_text().splitlines()
    assert TEST_COMMAND in lines


def test_ci_runs_the_slow_tests_after_the_default_suite():
    lines = (ROOT / ".ci" / "run").read_text().splitlines()
    assert lines.index("python -m pytest -m slow") > lines.index(TEST_COMMAND)
    text = (ROOT / "README.md").read_text()
    assert "python -m pytest -m slow" in text
