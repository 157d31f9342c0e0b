"""Roads built from parts: hump shapes, named humps from national guidance, sequences of humps at
any spacing, ISO 8608 random roads and measured profiles from CSV.

Every builder returns a :class:`RoadProfile` whose ``recipe`` rebuilds it with
:func:`make_road`, so results record how their road was made, not a million numbers.
"""

from __future__ import annotations

import math

import numpy as np

from ridechaos.road._profile import RoadProfile

SHAPES = ("trapezoid", "circular", "cosine", "parabolic", "flat-top")

# Named humps. Sources: UK Highways (Road Humps) Regulations 1999 allow 25-100 mm high humps at
# least 0.9 m long; the 3.7 m circular ("round-top") profile comes from TRRL's track trials
# (G. R. Watts, 1973), up to 100 mm high; TRL report 186 studies 75 mm humps with ramps of
# 1:10 to 1:15; local design guides ask for flat tops >= 7 m at 75 mm with 1:13 ramps. The
# cushion and the rumble strip are typical values, not taken from a regulation.
PRESETS = {
    "paper": dict(shape="trapezoid", height=0.015, length=0.5, ramp=0.125, count=60,
                  spacing=1.0),
    "uk-round-top": dict(shape="circular", height=0.075, length=3.7),
    "watts": dict(shape="circular", height=0.100, length=3.7),
    "uk-sinusoidal": dict(shape="cosine", height=0.075, length=3.7),
    "flat-top-table": dict(shape="flat-top", height=0.075, length=7.0 + 2 * 13 * 0.075,
                           ramp=13 * 0.075),
    "speed-cushion": dict(shape="flat-top", height=0.075, length=3.0, ramp=8 * 0.075),
    "rumble-strip": dict(shape="trapezoid", height=0.010, length=0.10, ramp=0.02, count=12,
                         spacing=0.5),
}  # fmt: skip

PRESET_HELP = {
    "paper": "the paper's 60 trapezoids, 15 mm x 0.5 m, 0.5 m apart",
    "uk-round-top": "UK circular hump, 75 mm x 3.7 m",
    "watts": "the original Watts (TRRL) circular hump, 100 mm x 3.7 m",
    "uk-sinusoidal": "sinusoidal (cosine) hump, 75 mm x 3.7 m",
    "flat-top-table": "flat-top table, 75 mm, 1:13 ramps, 7 m plateau",
    "speed-cushion": "speed cushion along a wheel path, 75 mm, 1:8 ramps, 3 m overall",
    "rumble-strip": "12 bars, 10 mm x 0.1 m, 0.5 m apart",
}


def _positive(name, value):
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def hump_shape(shape: str = "circular", height: float = 0.075, length: float = 3.7,
               ramp: float | None = None, dx: float | None = None):
    """One hump from ``s = 0`` to ``s = length`` as knots ``(s, z)``.

    Shapes: ``trapezoid`` (linear ramps of length ``ramp``, default ``length/4``), ``circular``
    (a circular arc through both ends and the crest, radius ``(L^2/4 + H^2) / (2 H)``),
    ``cosine`` (``H (1 - cos(2 pi s / L)) / 2``), ``parabolic`` (``4 H s (L - s) / L^2``) and
    ``flat-top`` (linear ramps of length ``ramp``, default ``13 H``, and a plateau). Curved
    shapes are sampled every ``dx`` (default ``min(5 mm, L / 400)``).
    """
    if shape not in SHAPES:
        raise ValueError(f"unknown hump shape {shape!r}; allowed: {', '.join(SHAPES)}")
    h = float(height)
    if not (math.isfinite(h) and 0 <= h <= 0.5):
        raise ValueError(f"hump height must be between 0 and 0.5 m, got {height!r}")
    L = _positive("hump length", length)
    if ramp is not None and shape not in ("trapezoid", "flat-top"):
        raise ValueError(f"ramp length applies to trapezoid and flat-top humps only; a {shape} "
                         f"hump has none, got ramp={ramp!r}")  # fmt: skip
    if dx is not None:
        _positive("dx", dx)
    if shape in ("trapezoid", "flat-top"):
        a = (L / 4 if shape == "trapezoid" else 13 * h) if ramp is None else ramp
        a = _positive("ramp length", a)
        if a > L / 2:
            raise ValueError(f"ramp length must be at most half the hump length ({L / 2:g} m), "
                             f"got {a:g} m")  # fmt: skip
        s = np.array([0.0, a, L - a, L]) if a < L / 2 else np.array([0.0, a, L])
        z = np.array([0.0, h, h, 0.0]) if a < L / 2 else np.array([0.0, h, 0.0])
        return s, z
    step = min(0.005, L / 400) if dx is None else _positive("dx", dx)
    n = max(8, int(math.ceil(L / step)))
    s = np.linspace(0.0, L, n + 1)
    if shape == "circular":
        if h == 0:
            return s, np.zeros_like(s)
        r = (L * L / 4 + h * h) / (2 * h)
        z = np.sqrt(np.maximum(r * r - (s - L / 2) ** 2, 0.0)) - (r - h)
    elif shape == "cosine":
        z = 0.5 * h * (1 - np.cos(2 * np.pi * s / L))
    else:
        z = 4 * h * s * (L - s) / (L * L)
    z[0] = z[-1] = 0.0
    return s, np.maximum(z, 0.0)


def humps(shape: str = "circular", height: float = 0.075, length: float = 3.7,
          ramp: float | None = None, count: int = 1, spacing: float = 50.0,
          run_in: float = 20.0, run_out: float = 30.0, dx: float | None = None,
          name: str | None = None) -> RoadProfile:  # fmt: skip
    """``count`` equal humps, one every ``spacing`` m (start to start), after ``run_in`` m of
    flat road and followed by ``run_out`` m of it. The front axle starts at ``s = 0``, the first
    hump at ``s = run_in``."""
    if not (isinstance(count, int | np.integer) and 1 <= count <= 100_000):
        raise ValueError(f"count must be a whole number from 1 to 100000, got {count!r}")
    hs, hz = hump_shape(shape, height, length, ramp, dx)
    spacing = float(spacing)
    if count > 1 and not (math.isfinite(spacing) and spacing >= length):
        raise ValueError(f"spacing (start to start) must be at least the hump length {length:g} m,"
                         f" got {spacing!r}")  # fmt: skip
    if not (math.isfinite(spacing) and spacing > 0):  # one hump: no neighbour, still a length
        raise ValueError(f"spacing (start to start) must be a finite number > 0 m, got {spacing!r}")
    for nm, v in (("run_in", run_in), ("run_out", run_out)):
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"{nm} must be a finite number >= 0 m, got {v!r}")
    parts_s, parts_z = [np.array([0.0])], [np.array([0.0])]
    for k in range(int(count)):
        base = run_in + k * spacing
        ss, zz = hs + base, hz
        if parts_s[-1][-1] >= ss[0]:  # humps that touch share a knot
            ss, zz = ss[1:], zz[1:]
        parts_s.append(ss)
        parts_z.append(zz)
    end = parts_s[-1][-1] + run_out
    if end > parts_s[-1][-1]:
        parts_s.append(np.array([end]))
        parts_z.append(np.array([0.0]))
    recipe = dict(kind="humps", shape=shape, height=float(height), length=float(length),
                  ramp=None if ramp is None else float(ramp), count=int(count),
                  spacing=spacing, run_in=float(run_in), run_out=float(run_out),
                  dx=None if dx is None else float(dx))  # fmt: skip
    label = name or (f"{count} {shape} hump{'s' if count > 1 else ''} "
                     f"{1e3 * float(height):g} mm x {float(length):g} m")  # fmt: skip
    return RoadProfile(np.concatenate(parts_s), np.concatenate(parts_z), 0.0, label, recipe)


def preset(name: str, **changes) -> RoadProfile:
    """A named hump (see :data:`PRESETS`) as a road; ``changes`` override its values (``count``,
    ``spacing``, ``height``, ...)."""
    if name not in PRESETS:
        raise ValueError(f"unknown road preset {name!r}; allowed: {', '.join(PRESETS)}")
    kw = dict(PRESETS[name])
    kw.update(changes)
    road = humps(name=name, **kw)
    return road.replace(recipe={**road.recipe, "kind": "preset", "preset": name})


# ISO 8608:2016, Table: degree of roughness G_d(n0) at n0 = 0.1 cycles/m, in 1e-6 m^3, per class
# (lower bound, geometric mean, upper bound); A = 16 * 4^k for class index k.
ISO_CLASSES = "ABCDEFGH"
ISO_N0 = 0.1


def iso8608_gd(road_class: str, level: str = "mean") -> float:
    """``G_d(n0)`` (m^3) of an ISO 8608 class: its geometric ``mean`` or its ``lower`` / ``upper``
    bound."""
    c = str(road_class).upper()
    if len(c) != 1 or c not in ISO_CLASSES:
        raise ValueError(f"unknown ISO 8608 class {road_class!r}; allowed: A-H")
    k = ISO_CLASSES.index(c)
    factor = {"mean": 1.0, "lower": 0.5, "upper": 2.0}
    if level not in factor:
        raise ValueError(f"level must be mean, lower or upper, got {level!r}")
    return 16e-6 * 4.0**k * factor[level]


def iso8608(road_class: str = "C", length: float = 200.0, seed: int = 0, dx: float = 0.05,
            band: tuple[float, float] = (0.011, 2.83), level: str = "mean",
            run_in: float = 10.0) -> RoadProfile:  # fmt: skip
    """A random road of an ISO 8608 class: displacement PSD ``G_d(n) = G_d(n0) (n / n0)^-2``
    over the spatial-frequency ``band`` (cycles/m; default the standard's 0.011-2.83), with
    ``G_d(n0)`` the class's geometric mean by default.

    Synthesis by a sum of cosines at the frequencies ``k / length`` with random phases (seeded):
    each frequency carries the variance of its bin exactly, so the profile's variance is the PSD's
    integral over the band. ``run_in`` m of flat road come first; the profile is shifted by a
    constant so that it starts at the run-in's height (a shift changes neither the variance
    about the mean nor any force).
    """
    g0 = iso8608_gd(road_class, level)
    L = _positive("length", length)
    dx = _positive("dx", dx)
    if not (isinstance(run_in, int | float) and math.isfinite(run_in) and run_in >= 0):
        raise ValueError(f"run_in must be a finite number >= 0 m, got {run_in!r}")
    if not (isinstance(seed, int | np.integer) and seed >= 0):
        raise ValueError(f"seed must be a whole number >= 0, got {seed!r}")
    n_lo, n_hi = float(band[0]), float(band[1])
    if not (0 < n_lo < n_hi <= 0.5 / dx):
        raise ValueError(f"band must satisfy 0 < low < high <= 1 / (2 dx) = {0.5 / dx:g} "
                         f"cycles/m, got {band!r}")  # fmt: skip
    if L * n_lo < 1:
        raise ValueError(f"length {L:g} m is shorter than the band's longest wave {1 / n_lo:g} m")
    n = int(round(L / dx))
    dn = 1.0 / (n * dx)
    k = np.arange(n // 2 + 1)
    f = k * dn
    lo = np.clip(f - dn / 2, n_lo, n_hi)
    hi = np.clip(f + dn / 2, n_lo, n_hi)
    var = g0 * ISO_N0**2 * (1.0 / np.where(lo > 0, lo, np.inf) - 1.0 / np.where(hi > 0, hi, np.inf))
    var = np.where(hi > lo, var, 0.0)
    var[0] = 0.0
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2 * np.pi, k.size)
    amp = np.sqrt(2.0 * var)
    spec = amp * np.exp(1j * phase) * n / 2.0
    if n % 2 == 0:  # the Nyquist bin is real: it holds the whole variance of a cosine
        spec[-1] = amp[-1] * np.cos(phase[-1]) * n
    z = np.fft.irfft(spec, n)
    s = np.arange(n) * dx
    z = z - z[0]  # a constant offset changes nothing but joins the flat run-in without a step
    recipe = dict(kind="iso8608", road_class=str(road_class).upper(), length=L, seed=int(seed),
                  dx=dx, band=[n_lo, n_hi], level=level, run_in=float(run_in))  # fmt: skip
    s_all = np.concatenate([[0.0], s + run_in]) if run_in > 0 else s
    z_all = np.concatenate([[0.0], z]) if run_in > 0 else z
    return RoadProfile(s_all, z_all, 0.0, f"ISO 8608 class {recipe['road_class']} "
                       f"({level} G_d = {g0 * 1e6:g}e-6 m^3), seed {seed}", recipe)  # fmt: skip


def from_csv(path: str, start: float | None = None) -> RoadProfile:
    """A measured profile from a CSV file of ``s_m,z_m`` rows (a header line and ``#``
    comments allowed)."""
    import csv
    import hashlib

    rows = []
    with open(path, newline="") as fh:
        for line_no, row in enumerate(csv.reader(fh), 1):
            if not row or row[0].strip().startswith("#"):
                continue
            try:
                rows.append((float(row[0]), float(row[1])))
            except (ValueError, IndexError):
                if rows:
                    raise ValueError(f"{path}: line {line_no}: bad row {row!r}; expected "
                                     "'s_m,z_m'") from None  # fmt: skip
    if len(rows) < 2:
        raise ValueError(f"{path}: needs at least two 's_m,z_m' rows")
    s, z = (np.array(c) for c in zip(*rows, strict=True))
    with open(path, "rb") as fh:
        digest = hashlib.sha256(fh.read()).hexdigest()
    recipe = dict(kind="csv", path=str(path), sha256=digest, start=start)
    return RoadProfile(s, z, start, f"profile {path}", recipe)


def from_crg(path: str, v: float = 0.0, du: float | None = None,
             start: float | None = None) -> RoadProfile:
    """A measured profile from an ASAM OpenCRG file: the heights along the reference line at
    lateral offset ``v`` (m; a wheel track), every ``du`` m (default the file's own increment).
    Needs the optional reader: ``pip install "ridechaos[crg]"`` (the ``pycrg`` bindings)."""
    import hashlib

    try:
        import pycrg
    except ImportError:
        raise ValueError("reading OpenCRG files needs the optional reader: "
                         "pip install 'ridechaos[crg]'") from None  # fmt: skip
    try:
        data = pycrg.DataSet.open(str(path))
    except Exception as exc:  # the reader's own error classes
        raise ValueError(f"{path}: not a readable OpenCRG file ({exc})") from None
    try:
        surface = pycrg.RoadSurface(data)
        u0, u1 = surface.u_range()
        v0, v1 = surface.v_range()
        if not v0 <= v <= v1:
            raise ValueError(f"{path}: lateral offset v = {v:g} m is outside the file's "
                             f"{v0:g}..{v1:g} m")  # fmt: skip
        step = float(surface.increments()[0]) if du is None else _positive("du", du)
        u = np.arange(u0, u1 + step / 2, step)
        u = u[u <= u1]
        z = np.asarray(surface.uv_to_z_many(u, np.full(u.size, float(v))), dtype=float)
        surface.close()
    finally:
        if hasattr(data, "close"):
            data.close()
    with open(path, "rb") as fh:
        digest = hashlib.sha256(fh.read()).hexdigest()
    recipe = dict(kind="crg", path=str(path), sha256=digest, v=float(v), du=du, start=start)
    return RoadProfile(u - u[0], z - z[0], start, f"OpenCRG {path} at v = {v:g} m", recipe)


def join(*roads: RoadProfile, name: str | None = None) -> RoadProfile:
    """Roads one after another: each starts where the previous one ends (its own first knot
    moved there, heights shifted to continue from the previous end height)."""
    if not roads:
        raise ValueError("join needs at least one road")
    s_parts, z_parts = [roads[0].s], [roads[0].z]
    end, level = roads[0].end, roads[0].z[-1]
    for r in roads[1:]:
        s_parts.append(r.s[1:] - r.s[0] + end)
        z_parts.append(r.z[1:] - r.z[0] + level)
        end = s_parts[-1][-1]
        level = z_parts[-1][-1]
    recipe = {"kind": "join", "parts": [r.recipe or {"kind": "knots", "s": r.s.tolist(),
                                                     "z": r.z.tolist()} for r in roads]}
    return RoadProfile(np.concatenate(s_parts), np.concatenate(z_parts), roads[0].start,
                       name or " + ".join(r.name for r in roads), recipe)


def make_road(kind: str, envelope: dict | None = None, **kw) -> RoadProfile:
    """Rebuild a road from its ``recipe`` (with its enveloping filter, if any)."""
    road = _make(kind, **kw)
    if envelope is None:
        return road
    from ridechaos.road import _envelope as E

    how = dict(envelope)
    kind = how.pop("envelope")
    if kind == "average":
        return E.moving_average(road, how["length"], how["dx"])
    if kind == "disc":
        return E.rigid_disc(road, how["radius"], how["dx"])
    return E.tandem_cam(road, E.Tyre(**how["tyre"]), how["dx"])


def _make(kind: str, **kw) -> RoadProfile:
    if kind == "humps":
        return humps(**kw)
    if kind == "preset":
        return preset(kw.pop("preset"), **kw)
    if kind == "iso8608":
        kw["band"] = tuple(kw["band"])
        return iso8608(**kw)
    if kind == "csv":
        return from_csv(kw["path"], kw.get("start"))
    if kind == "crg":
        return from_crg(kw["path"], kw["v"], kw["du"], kw.get("start"))
    if kind == "knots":
        return RoadProfile(kw["s"], kw["z"])
    if kind == "join":
        return join(*(make_road(**part) for part in kw["parts"]))
    raise ValueError(f"unknown road kind {kind!r}; allowed: humps, preset, iso8608, csv, crg")


def parse_road(text: str) -> RoadProfile:
    """A road from the command line's ``--road`` text.

    Forms: a preset name (``uk-round-top``), optionally with settings after a colon
    (``uk-round-top:count=5,spacing=60``); ``humps:shape=cosine,height=0.05,length=3,count=3``;
    ``iso8608:C`` or ``iso8608:class=C,length=500,seed=3``; a CSV file (``road.csv``); an
    OpenCRG file with an optional lateral offset (``track.crg:v=0.8``).
    """
    text = text.strip()
    head, _, tail = text.partition(":")
    if head.lower().endswith(".crg"):
        kw = {}
        for item in filter(None, tail.split(",")):
            key, _, value = item.partition("=")
            if key.strip() not in ("v", "du"):
                raise ValueError(f"--road {text!r}: an OpenCRG road takes v=... and du=...")
            kw[key.strip()] = float(value)
        return from_crg(head, **kw)
    if head.endswith(".csv") or (not tail and "/" in head):
        return from_csv(text)
    settings = {}
    if tail:
        for item in tail.split(","):
            key, eq, value = item.partition("=")
            key = key.strip().replace("-", "_")
            if not eq:
                if head == "iso8608" and "road_class" not in settings:
                    settings["road_class"] = key.upper()
                    continue
                raise ValueError(f"--road {text!r}: expected key=value, got {item!r}")
            settings["road_class" if key == "class" else key] = _value(value.strip())
    try:
        return _build(head, settings)
    except TypeError as exc:  # an unknown or missing setting
        raise ValueError(f"--road {text!r}: {exc}") from None


def _build(head: str, settings: dict) -> RoadProfile:
    if head == "iso8608":
        if "band" in settings:
            raise ValueError("--road: give the ISO band in a config file, not on the command line")
        return iso8608(**settings)
    if head == "humps":
        return humps(**settings)
    if head in PRESETS:
        return preset(head, **settings)
    raise ValueError(f"unknown road {head!r}; allowed: a preset ({', '.join(PRESETS)}), "
                     "humps:..., iso8608:CLASS[,...] or a CSV file")  # fmt: skip


def _value(text: str):
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return None if text.lower() == "none" else text
