"""A copy of a map with speeds for its bumps: the source text edited in place, tag by tag."""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

from ridechaos.io._files import atomic_path
from ridechaos.maps._lanelet import MapError, _tags

SPEED_TAG = "slow_down_speed"


def _plain(value: float) -> str:
    """A speed as a plain number: ``15``, ``12.5``, never an exponent."""
    text = f"{value:.6f}".rstrip("0").rstrip(".")
    return text if text not in ("", "-0") else "0"


def _way_span(text: str, way: str, path) -> tuple[int, int]:
    """Start and end offsets of ``<way id=way ...> ... </way>`` in ``text``."""
    m = re.search(r"<way\b(?=[^>]*\bid\s*=\s*(['\"])" + re.escape(way) + r"\1)[^>]*>", text)
    if m is None or m.group(0).endswith("/>"):
        raise MapError(path, f"way {way}", "not found as an element with tags in the file's text")
    end = text.find("</way>", m.end())
    if end < 0:
        raise MapError(path, f"way {way}", "has no closing </way>")
    return m.start(), end


def _set_speed(text: str, way: str, value: str, path) -> str:
    start, end = _way_span(text, way, path)
    body = text[start:end]
    key = r"<tag\b[^>]*\bk\s*=\s*(['\"])" + SPEED_TAG + r"\1[^>]*>"
    if re.search(key, body):
        body = re.sub(key, lambda m: re.sub(r"\bv\s*=\s*(['\"]).*?\1",
                                            lambda v: f"v={v.group(1)}{value}{v.group(1)}", m.group(0)),
                      body)  # fmt: skip
        return text[:start] + body + text[end:]
    tags = list(re.finditer(r"<tag\b[^>]*>", body))
    last = tags[-1]
    quote = re.search(r"\bk\s*=\s*(['\"])", last.group(0)).group(1)
    line_start = body.rfind("\n", 0, last.start()) + 1
    indent = body[line_start : last.start()]
    newline = "\r\n" if "\r\n" in text else "\n"
    if indent.strip():  # the tags share a line: keep to it
        indent, newline = "", ""
    new = f"{newline}{indent}<tag k={quote}{SPEED_TAG}{quote} v={quote}{value}{quote}/>"
    at = start + last.end()
    return text[:at] + new + text[at:]


def write_with_speeds(src_path: str | os.PathLike, dst_path: str | os.PathLike,
                      speeds_kmh: dict[str, float]) -> None:  # fmt: skip
    """write_with_speeds(src_path, dst_path, speeds_kmh) -> None

    Write a copy of the map ``src_path`` to ``dst_path`` with ``slow_down_speed`` (km/h, a plain
    number) set on every bump way named in ``speeds_kmh`` (way id -> km/h): an existing tag's
    value is replaced, else a tag is added after the way's last tag, on its own line with the
    same indentation. Every other byte is the source's. The copy is written atomically.

    Raises
    ------
    MapError
        ``dst_path`` is the source; an id is not a ``type=speed_bump`` way of the map; a speed is
        not a finite number > 0; the source is not well-formed XML.
    """
    src, dst = Path(src_path), Path(dst_path)
    try:
        raw = src.read_bytes()
        text = raw.decode("utf-8")
    except OSError as exc:
        raise MapError(src, "", f"cannot read the file: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise MapError(src, "", "is not UTF-8 text") from None
    if dst.exists() and os.path.samefile(src, dst):  # any spelling of the path, or a hard link
        raise MapError(dst, "", "refusing to overwrite the source map; write the copy elsewhere")
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        line, col = exc.position
        raise MapError(src, "", f"malformed XML at line {line}, column {col + 1}: "
                                f"{str(exc).split(':')[0]}") from None  # fmt: skip
    bump_ways = {e.get("id") for e in root.iter("way") if _tags(e).get("type") == "speed_bump"}
    values = {}
    for way, speed in speeds_kmh.items():
        way = str(way)
        if way not in bump_ways:
            raise MapError(src, f"way {way}", "is not a speed bump way (type=speed_bump) of the map")
        try:
            v = float(speed)
        except (TypeError, ValueError):
            v = math.nan
        if not (math.isfinite(v) and v > 0):
            raise MapError(src, f"speed bump way {way}", f"slow_down_speed must be a finite number > 0 "
                                                         f"km/h, got {speed!r}")  # fmt: skip
        values[way] = _plain(v)
    for way, value in values.items():
        text = _set_speed(text, way, value, src)
    out = ET.fromstring(text.encode("utf-8"))  # the edit kept the file well formed
    for e in out.iter("way"):
        if e.get("id") in values and _tags(e).get(SPEED_TAG) != values[e.get("id")]:
            raise MapError(src, f"way {e.get('id')}", "the speed could not be set in the file's text")
    with atomic_path(dst) as tmp:
        tmp.write_bytes(text.encode("utf-8"))
