"""The explorer's fields as plain data: their labels, parsing, and the model they build.

No Panel here: the page (:mod:`ridechaos.explore._app`) shows what these functions return, so
the checks are testable without a browser. Every message names the field by the page's label.
"""

from __future__ import annotations

import math

# key -> (label on the page, type); the text fields
NUMBER_FIELDS = {
    "speed": ("speed [km/h]", float),
    "h": ("hump height h [m]", float),
    "S1": ("hump length S1 [m]", float),
    "S2": ("gap S2 [m]", float),
    "a": ("ramp a [m] (0: S1/4)", float),
    "transient": ("transient [s]", float),
    "periods": ("recorded periods", int),
    "steps": ("steps per period", int),
    "from": ("from [km/h]", float),
    "to": ("to [km/h]", float),
    "speeds": ("speeds", int),
}  # fmt: skip
# the settings a computed view depends on (the speed and window aside)
MODEL_KEYS = ("h", "S1", "S2", "a", "law", "vehicle", "transient", "periods", "steps")
DEFAULTS = {"speed": 54.2, "h": 0.015, "S1": 0.5, "S2": 0.5, "a": 0.0, "law": "preloaded",
            "vehicle": "paper", "transient": 60.0, "periods": 300, "steps": 256, "var": "x_b",
            "from": 30.0, "to": 100.0, "speeds": 141}  # fmt: skip
MAX_KMH = 1000.0
MAX_SPEEDS = 5000
# the Numerics messages name the API's argument; the page names its field
_NUMERICS_NAMES = {"steps": "steps_per_period", "transient": "transient", "periods": "periods"}
_SHORT = {"steps": "steps per period", "transient": "transient", "periods": "recorded periods"}


def text_of(value) -> str:
    """A value as the field shows it (floats in their shortest exact form)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return str(value) if isinstance(value, int) else repr(float(value))


def parse(key: str, text):
    """``(value, None)`` or ``(None, message)`` for the text typed into field ``key``."""
    label, kind = NUMBER_FIELDS[key]
    name = label.split(" [")[0]
    s = str(text).strip() if text is not None else ""
    if not s:
        return None, f"{name}: a number is needed"
    try:
        x = float(s)
    except ValueError:
        return None, f"{name}: {s!r} is not a number"
    if kind is int:
        if not math.isfinite(x) or x != int(x):
            return None, f"{name}: {s!r} is not a whole number"
        return int(x), None
    return x, None


def check(texts: dict, overrides: dict | None = None):
    """Parse and validate every field: ``(values, errors)``, both keyed by field.

    ``texts`` holds each field's text (or choice); ``overrides`` the vehicle parameters from a
    config file. An error is attributed to the field that causes it; a field whose own value
    is fine but clashes with another (a ramp longer than half the hump) carries the message.
    """
    from ridechaos.integrate import Numerics
    from ridechaos.road import HumpField

    values, errors = {}, {}
    for key in NUMBER_FIELDS:
        if key in texts:
            values[key], err = parse(key, texts[key])
            if err:
                errors[key] = err
    for key in ("law", "vehicle", "var"):
        if key in texts:
            values[key] = texts[key]
    sp = values.get("speed")
    if "speed" not in errors and not (0 < sp <= MAX_KMH):
        errors["speed"] = f"speed must be > 0 and at most {MAX_KMH:g} km/h, got {sp:g}"
    road = ("h", "S1", "S2", "a")
    for key in road[:3]:  # each alone (they do not constrain one another): whose value is wrong
        if key not in errors and values.get(key) is not None:
            try:
                HumpField(**{key: values[key]})
            except ValueError as exc:
                errors[key] = str(exc)
    if not any(k in errors for k in road) and all(k in values for k in road):
        # the ramp is bounded by the length: what is left to refuse is the ramp
        try:
            HumpField(h=values["h"], S1=values["S1"], S2=values["S2"], a=values["a"] or None)
        except ValueError as exc:
            errors["a"] = str(exc)
    for key, arg in _NUMERICS_NAMES.items():
        if key not in errors and values.get(key) is not None:
            try:
                Numerics(**{arg: values[key]})
            except ValueError as exc:
                msg = str(exc)
                errors[key] = _SHORT[key] + msg[len(arg):] if msg.startswith(arg) else msg
    try:
        vehicle_of(values, overrides)
    except (ValueError, TypeError) as exc:
        errors["vehicle"] = str(exc)
    return values, errors


def vehicle_of(values: dict, overrides: dict | None = None):
    from ridechaos.model import vehicle_preset

    return vehicle_preset(values["vehicle"], **{"force_law": values["law"], **(overrides or {})})


def build(values: dict, overrides: dict | None = None):
    """``(vehicle, road, numerics)`` from checked values (``check`` found no error)."""
    from ridechaos.integrate import Numerics
    from ridechaos.road import HumpField

    road = HumpField(h=values["h"], S1=values["S1"], S2=values["S2"], a=values["a"] or None)
    num = Numerics(steps_per_period=values["steps"], transient=values["transient"],
                   periods=values["periods"])  # fmt: skip
    return vehicle_of(values, overrides), road, num


def window_errors(values: dict) -> dict:
    """Errors of the window fields (from, to, speeds) beyond their parsing."""
    errors = {}
    a, b, n = values.get("from"), values.get("to"), values.get("speeds")
    if a is not None and not (0 < a < MAX_KMH):
        errors["from"] = f"from must be > 0 and below {MAX_KMH:g} km/h, got {a:g}"
    if b is not None and not (0 < b <= MAX_KMH):
        errors["to"] = f"to must be > 0 and at most {MAX_KMH:g} km/h, got {b:g}"
    elif a is not None and b is not None and not a < b:
        errors["to"] = f"to must be above from ({a:g} km/h), got {b:g}"
    if n is not None and not (2 <= n <= MAX_SPEEDS):
        errors["speeds"] = f"speeds must be 2 to {MAX_SPEEDS}, got {n}"
    return errors


def round_window(a: float, b: float) -> tuple[float, float]:
    """A selected speed window, its ends rounded to a thousandth of its width (at most two
    significant figures below it): 39.99999 km/h reads 40.0, not a float's noise."""
    a, b = sorted((float(a), float(b)))
    step = (b - a) / 1000 if b > a else 1e-6
    dec = max(0, -math.floor(math.log10(step)))
    return round(a, dec), round(b, dec)


def changed(now: dict, then: dict) -> list[str]:
    """The model fields whose value differs between two sets of values, as
    ``label: then -> now``."""
    out = []
    for key in MODEL_KEYS:
        if now.get(key) != then.get(key):
            label = NUMBER_FIELDS[key][0] if key in NUMBER_FIELDS else key
            out.append(f"{label} {text_of(then.get(key))} (now {text_of(now.get(key))})")
    return out
