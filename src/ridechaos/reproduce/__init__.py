"""The paper's study end to end: three cases, the verdict on each claim, one report.

The names load on first use, so that ``ridechaos analyze`` (which needs only ``_speed``) does
not import the study, the report and the figures.
"""

from ridechaos._lazy import lazy

__getattr__, __dir__, __all__ = lazy(__name__, {
    "CASES": "ridechaos.reproduce._claims",
    "PaperClaim": "ridechaos.reproduce._claims",
    "write_report": "ridechaos.reproduce._report",
    "FOUR": "ridechaos.reproduce._speed",
    "analyze_speed": "ridechaos.reproduce._speed",
    "write_four_panels": "ridechaos.reproduce._speed",
    "StudySettings": "ridechaos.reproduce._study",
    "run_study": "ridechaos.reproduce._study",
})  # fmt: skip
