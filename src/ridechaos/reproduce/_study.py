"""Run the paper's three cases and collect everything the report needs.

This layer writes files (datasets, figures, tables) into one folder; it never prints. Progress
goes through the ``progress`` callback: ``progress(label, total)`` returns a function
``update(n_done, n_total)`` and has a ``close()`` (the CLI draws bars with it).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ridechaos.analysis import (
    constant_sweep,
    constant_sweeps,
    merge_classes,
    pass_sweep,
    regions,
    sequential_sweeps,
)
from ridechaos.analysis._bifurcation import quasi_static_sweep
from ridechaos.analysis._halfcar_orbits import HalfCarMap, continue_halfcar, halfcar_orbits
from ridechaos.integrate import Numerics, simulate_history
from ridechaos.io import save_dataset
from ridechaos.io._files import atomic_path, write_text
from ridechaos.model import Vehicle
from ridechaos.plot import plot_bifurcation, plot_four_panel, save_figure
from ridechaos.reproduce._claims import CASES, claims, figure_stem, verdict
from ridechaos.reproduce._speed import analyze_speed, write_four_panels
from ridechaos.road import HumpField
from ridechaos.speed import PaperPass
from ridechaos.units import kmh_to_ms

FORMATS = ("png", "svg")


@dataclass(frozen=True)
class StudySettings:
    """Grids and records of a reproduction run (``quick`` coarsens the grids only)."""

    quick: bool = False
    constant_step: float = 0.01  # km/h, the paper's grid
    quasi_static_step: float = 0.25  # km/h; continuation is sequential, hence coarser
    sensitivity_step: float = 1.0  # km/h
    short_transient: float = 5.0  # s, the comparison that shows what a short transient does

    @classmethod
    def make(cls, quick: bool) -> StudySettings:
        if quick:
            return cls(quick=True, constant_step=0.5, quasi_static_step=2.5, sensitivity_step=5.0)
        return cls()

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _grid(lo, hi, step):
    n = int(np.floor((hi - lo) / step + 1e-9)) + 1
    return lo + step * np.arange(n)


class _NoProgress:
    def __call__(self, n_done, n_total):
        pass

    def close(self):
        pass


def _stage(progress, label, total):
    return progress(label, total) if progress else _NoProgress()


def _compile_ahead(vehicle, road, numerics):
    """Compile (or load) the kernels the run needs after its first sweep, in the order the run
    needs them: the classifier's linearisation, the time history and the Lyapunov spectrum (on
    a few periods), then the orbit, pass and constant-speed kernels (the sensitivity's other
    force laws take its general path) without running them; none of these uses the thread pool.

    The order matters: Numba compiles under one lock, so a kernel the main thread needs while
    this thread compiles another waits for that compile to end. With the orbit kernel first, the
    first stage's classification waited 55 s for it on a slow two-core machine."""
    from ridechaos.analysis import default_floor, halfcar_spectrum
    from ridechaos.integrate import simulate_history
    from ridechaos.integrate._api import compile_pass_kernel, compile_strobe_kernel

    default_floor(vehicle)
    tiny = numerics.replace(transient=0.0, periods=2)
    v = kmh_to_ms(50.0)
    simulate_history(v, vehicle, road, tiny, decimate=max(1, numerics.steps_per_period // 32))
    halfcar_spectrum(v, vehicle, road, tiny)
    HalfCarMap(vehicle, road, numerics).compile()
    compile_pass_kernel(PaperPass("decelerate"), vehicle, road, numerics)
    for _, _, veh, rd, num in _variations(vehicle, road, numerics):
        compile_strobe_kernel(veh, rd, num)  # (a signature compiled already returns at once)


class _Background:
    """Run ``work`` (compiling a kernel the run needs later) in a thread, started at the first
    progress report of a sweep: by then the sweep's own kernel is loaded, and it runs without
    the interpreter lock, so a first run compiles on the core that Python would leave idle.
    Failures are dropped (the kernel is then compiled at its first call, as without this)."""

    def __init__(self, work):
        self._work = work
        self._thread = None

    def _run(self):
        try:
            self._work()
        except Exception:  # noqa: BLE001 - an optimisation only
            pass

    def start_on_first(self, progress):
        def update(n_done, n_total):
            if self._thread is None:
                import threading

                self._thread = threading.Thread(target=self._run, name="ridechaos-compile",
                                                daemon=True)  # fmt: skip
                self._thread.start()
            progress(n_done, n_total)

        return update

    def join(self):
        if self._thread is not None:
            self._thread.join()


def _region_rows(ds):
    return regions(ds["speed_kmh"].values, merge_classes(ds["motion_class"].values))


def _summary(ds) -> str:
    rows = _region_rows(ds)
    return "; ".join(f"{r['class']} {min(r['from_kmh'], r['to_kmh']):.2f}-"
                     f"{max(r['from_kmh'], r['to_kmh']):.2f}" for r in rows)  # fmt: skip


def _pass_four_panel(history, profile, v_kmh, variable, label, road, folder, window=1.0):
    """Four panels of a pass around the instant its speed is ``v_kmh``."""
    t = history["time"].values
    v = history["speed"].values * 3.6
    i = int(np.argmin(np.abs(v - v_kmh)))
    t0, t1 = max(t[0], t[i] - window), min(t[-1], t[i] + window)
    part = history.sel(time=slice(t0, t1))
    st = history["section_time"].values
    sec = history["section"].values[(st >= t0) & (st <= t1)]
    f_exc = kmh_to_ms(v_kmh) / road.period
    title = (f"{label}: {variable} during the {profile.direction} pass, "
             f"{t1 - t0:.1f} s around {v_kmh:.2f} km/h")  # fmt: skip
    fig = plot_four_panel(part, sec, variable, f_exc, title=title, window=t1 - t0)
    stem = f"{figure_stem(label)}_{profile.direction}_{variable}"
    return save_figure(fig, folder / stem, formats=FORMATS)


def run_study(out: Path, settings: StudySettings, vehicle: Vehicle = Vehicle(),
              road: HumpField = HumpField(), numerics: Numerics = Numerics(),
              progress=None) -> dict:  # fmt: skip
    """Run everything; write datasets, figures and tables under ``out``; return the results."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    res: dict = {"settings": settings.to_dict(), "cases": {}}
    short = numerics.replace(transient=settings.short_transient)

    # -- constant speed --------------------------------------------------------------------
    grid = _grid(30.0, 100.0, settings.constant_step)
    # both transients in one run per speed: the 5 s record lies on the way to the 60 s one
    bar = _stage(progress, f"constant speed, {len(grid)} speeds, {numerics.transient:g} s and "
                 f"{settings.short_transient:g} s transients", len(grid))  # fmt: skip
    compiling = _Background(lambda: _compile_ahead(vehicle, road, numerics))
    try:
        const, const_short = constant_sweeps(kmh_to_ms(grid), (numerics.transient,
                                             settings.short_transient), vehicle, road, numerics,
                                             progress=compiling.start_on_first(bar))  # fmt: skip
    finally:
        bar.close()
    files.append(save_dataset(const, out / "constant.nc"))
    files.append(save_dataset(const_short, out / "constant_short_transient.nc"))
    files += save_figure(plot_bifurcation(const, figure_label="Fig. 8",
                         title=f"constant speed, transient {numerics.transient:g} s"),
                         out / "fig08_constant_bifurcation", FORMATS)  # fmt: skip
    files += save_figure(plot_bifurcation(const_short, figure_label="Fig. 8 (short transient)",
                         title=f"constant speed, transient {settings.short_transient:g} s"),
                         out / "fig08_constant_bifurcation_short_transient", FORMATS)  # fmt: skip
    case = CASES["constant"]
    bar = _stage(progress, "constant speed, four-panel figures", len(case["speeds"]))
    speed_rows = []
    for i, (v_kmh, label) in enumerate(case["speeds"]):
        ev = analyze_speed(vehicle, road, numerics, v_kmh)
        ev_short = analyze_speed(vehicle, road, short, v_kmh)
        figs = write_four_panels(vehicle, road, numerics, v_kmh, (case["variable"],), out,
                                 figure_label=label,
                                 stem=figure_stem(label) + "_constant")  # fmt: skip
        files += figs
        speed_rows.append(_speed_row(label, v_kmh, ev, ev_short, figs))
        bar(i + 1, len(case["speeds"]))
    bar.close()
    # -- periodic orbits: the verdict without a transient ---------------------------------------
    bar = _stage(progress, f"periodic orbits at {len(grid)} speeds, and the branch", 2)
    # Newton starts from the 60 s sweep's final states (same phase, the section): any start
    # that converges certifies the same fixed point, and these are already on hand
    final = const["final_state"].values
    guess = np.where(np.all(np.isfinite(final), axis=1)[:, None], final, 0.0)
    compiling.join()
    orbits = halfcar_orbits(kmh_to_ms(grid), vehicle, road, numerics, y0=guess)
    bar(1, 2)
    try:
        branch = continue_halfcar("speed", kmh_to_ms(30.0), kmh_to_ms(100.0), vehicle, road,
                                  numerics)  # fmt: skip
        bifs = [{**b, "speed_kmh": b["parameter"] * 3.6} for b in branch.bifurcations]
        branch_ok = bool(branch.reached)
    except ValueError:
        bifs, branch_ok = [], False
    bar(2, 2)
    bar.close()
    files.append(save_dataset(orbits, out / "orbits.nc"))
    res["orbits"] = {"converged": int(orbits["converged"].sum()), "speeds": int(grid.size),
                     "stable": int(orbits["stable"].sum()),
                     "max_modulus": float(np.nanmax(orbits["max_modulus"].values)),
                     "floquet_exponent_range": [float(np.nanmin(orbits["floquet_exponent"])),
                                                float(np.nanmax(orbits["floquet_exponent"]))],
                     "branch_reached_100_kmh": branch_ok,
                     "bifurcations": [{"kind": b["kind"], "speed_kmh": b["speed_kmh"]}
                                      for b in bifs]}  # fmt: skip
    evidence = _orbit_evidence(orbits, bifs, branch_ok)
    res["fixed_step_smear"], figs = _fixed_step_smear(orbits, road, numerics, out)
    files += figs
    res["cases"]["constant"] = _case_result("constant", const, const_short, speed_rows,
                                            "independent sweep (each speed from rest)", evidence)

    # -- variable speed: true passes and quasi-static sweeps ------------------------------------
    qs_grid = _grid(30.0, 100.0, settings.quasi_static_step)
    # the two sequential short-transient readings run in lockstep (lanes of one kernel call)
    bar = _stage(progress, f"quasi-static down and up, {settings.short_transient:g} s, "
                 f"{len(qs_grid)} speeds", len(qs_grid))  # fmt: skip
    try:
        qs_shorts = dict(zip(("down", "up"), sequential_sweeps(
            kmh_to_ms(qs_grid), ("down", "up"), vehicle, road, short, progress=bar),
            strict=True))  # fmt: skip
    finally:
        bar.close()
    for name, mode in (("decelerate", "down"), ("accelerate", "up")):
        case = CASES[name]
        label = case["bifurcation_figure"]
        bar = _stage(progress, f"{name} pass", 1)
        ds_pass = pass_sweep(name, vehicle, road, numerics)
        profile = PaperPass(name)
        history = simulate_history(profile, vehicle, road, numerics,
                                   decimate=max(1, numerics.steps_per_period // 32))  # fmt: skip
        bar(1, 1)
        bar.close()
        files.append(save_dataset(ds_pass, out / f"{name}_pass.nc", groups={"history": history}))
        files += save_figure(plot_bifurcation(ds_pass, figure_label=label,
                             title=f"{case['title']}, true pass (paper polynomial, k = 1)"),
                             out / f"{figure_stem(label)}_{name}_pass", FORMATS)
        # the quasi-static reading: the period-1 orbit followed by Newton in the pass's
        # direction, each speed simulated from it (sequentially only past a lost stability)
        bar = _stage(progress, f"{name}: quasi-static continuation {mode}, {len(qs_grid)} speeds",
                     2 * len(qs_grid))  # fmt: skip
        qs = quasi_static_sweep(kmh_to_ms(qs_grid), vehicle, road, numerics, mode, progress=bar)
        bar.close()
        qs_short = qs_shorts[mode]
        files.append(save_dataset(qs, out / f"{name}_quasistatic.nc"))
        files.append(save_dataset(qs_short, out / f"{name}_quasistatic_short_transient.nc"))
        files += save_figure(plot_bifurcation(qs, figure_label=f"{label} (quasi-static)",
                             title=f"{case['title']}, quasi-static sweep {mode}"),
                             out / f"{figure_stem(label)}_{name}_quasistatic",
                             FORMATS)  # fmt: skip
        speed_rows = []
        for v_kmh, fig_label in case["speeds"]:
            figs = _pass_four_panel(history, profile, v_kmh, case["variable"], fig_label, road, out)
            files += figs
            j = int(np.argmin(np.abs(qs["speed_kmh"].values - v_kmh)))
            speed_rows.append({"figure": fig_label, "speed_kmh": v_kmh,
                               "class": str(qs["motion_class"].values[j]),
                               "class_short_transient": str(qs_short["motion_class"].values[j]),
                               "lle": float(qs["lle"].values[j]),
                               "lle_uncertainty": float(qs["lle_uncertainty"].values[j]),
                               "section_drift": float(qs["section_drift"].values[j]),
                               "grid_speed_kmh": float(qs["speed_kmh"].values[j]),
                               "files": [p.name for p in figs]})  # fmt: skip
        res["cases"][name] = _case_result(name, qs, qs_short, speed_rows,
                                          f"quasi-static continuation {mode}", evidence)
        res["cases"][name]["pass_samples"] = int(ds_pass.sizes["sample"])
        res["cases"][name]["pass_status"] = ds_pass.attrs["status"]

    # -- sensitivity to the readings the paper leaves open --------------------------------------
    variations = _variations(vehicle, road, numerics)
    sgrid = _grid(30.0, 100.0, settings.sensitivity_step)
    bar = _stage(progress, f"sensitivity, {len(variations)} readings x {len(sgrid)} speeds",
                 len(variations))  # fmt: skip
    # the readings that differ only in the transient share one run (to the longest)
    same = [i for i, (_, _, veh, rd, num) in enumerate(variations)
            if veh == vehicle and rd == road
            and num.replace(transient=numerics.transient) == numerics]  # fmt: skip
    runs = constant_sweeps(kmh_to_ms(sgrid), [variations[i][4].transient for i in same],
                           vehicle, road, numerics)  # fmt: skip
    shared = dict(zip(same, runs, strict=True))
    sens = []
    for i, (setting, value, veh, rd, num) in enumerate(variations):
        ds = shared[i] if i in shared else constant_sweep(kmh_to_ms(sgrid), veh, rd, num)
        merged = merge_classes(ds["motion_class"].values)
        sens.append({"setting": setting, "value": value, "regions": _summary(ds),
                     "periodic_share": float(np.mean(np.array(merged) == "periodic")),
                     "lle_min": float(np.nanmin(ds["lle"].values)),
                     "lle_max": float(np.nanmax(ds["lle"].values))})  # fmt: skip
        bar(i + 1, len(variations))
    bar.close()
    res["sensitivity"] = sens

    # -- tables ---------------------------------------------------------------------------------
    files += _write_tables(out, res)
    res["files"] = [str(p.relative_to(out)) for p in files]
    res["configuration"] = json.loads(const.attrs["configuration"])
    res["thresholds"] = json.loads(const.attrs["thresholds"])
    return res


def _speed_row(label, v_kmh, ev, ev_short, figs):
    return {"figure": label, "speed_kmh": v_kmh, "class": ev["class"],
            "class_short_transient": ev_short["class"], "lle": ev["lle"],
            "lle_uncertainty": ev["lle_uncertainty"], "section_drift": ev["section_drift"],
            "spectrum_max": ev["spectrum"][0], "zero_one_K": ev["zero_one_K"],
            "files": [p.name for p in figs]}  # fmt: skip


SMEAR_STEPS = (1e-3, 5e-4, 1e-4)  # s: time steps a fixed-step MATLAB recipe would plausibly use


def _fixed_step_smear(orbits, road, numerics, out):
    """The second artefact a fixed-step recipe invites: a time step ``dt`` that does not divide
    ``T``, with the section taken at the nearest step, samples the period-1 orbit at
    ``n T + delta_n`` with ``|delta_n| <= dt / 2`` instead of ``n T``. To first order each
    displacement's section becomes an arc of width ``dt |x'|`` (the rate at the section, from
    the orbit). Widths are in the classifier's scales (hump heights; pitch in ``h / wheelbase``)
    and the largest of the four displacements is reported. Returns table rows and figure files."""
    from ridechaos.analysis import Thresholds, section_scales
    from ridechaos.plot._smear import plot_sampling_smear

    kmh = orbits["speed_kmh"].values
    names = ("x_b", "theta", "x_f", "x_r")
    rates = np.stack([np.abs(orbits["point"].sel(variable="d" + n).values) for n in names], axis=1)
    wb = json.loads(orbits.attrs["configuration"])["vehicle"]
    scales = section_scales(road.h, wb["l_f"] + wb["l_r"])
    tol = Thresholds().tol
    widths, rows = {}, []
    for dt in SMEAR_STEPS:
        per_var = dt * rates / scales[None, :]
        w = np.max(per_var, axis=1)
        widths[dt] = w
        worst = names[int(np.argmax(np.nanmax(per_var, axis=0)))]
        rows.append({"dt_ms": dt * 1e3, "width_min": float(np.nanmin(w)),
                     "width_max": float(np.nanmax(w)), "widest_variable": worst,
                     "share_above_tolerance": float(np.mean(w > tol)),
                     "width_at_30_kmh": float(w[np.argmin(np.abs(kmh - 30.0))]),
                     "width_at_100_kmh": float(w[np.argmin(np.abs(kmh - 100.0))])})  # fmt: skip
    dt = max(SMEAR_STEPS)
    pt = orbits["point"].sel(variable="x_f").values
    vel = orbits["point"].sel(variable="dx_f").values
    sel = np.arange(0, kmh.size, max(1, kmh.size // 400))
    vs, xs = [], []
    for i in sel:
        period = road.period / orbits["speed"].values[i]
        n = numerics.first_period(period) + np.arange(numerics.periods)
        t = n * period
        delta = np.round(t / dt) * dt - t
        vs.append(np.full(n.size, kmh[i]))
        xs.append(pt[i] + vel[i] * delta)
    fig = plot_sampling_smear(kmh, widths, (np.concatenate(vs), np.concatenate(xs)), tol)
    return rows, save_figure(fig, out / "fig08_fixed_step_smear", FORMATS)


def _orbit_evidence(orbits, bifs, branch_ok):
    """For a claim's interval: the largest multiplier modulus of the period-1 orbits there,
    whether all of them are certified stable, and the distance (km/h) from the interval to the
    nearest bifurcation on the branch over 30-100 km/h (None: none on the branch)."""
    kmh = orbits["speed_kmh"].values
    mod = orbits["max_modulus"].values
    stable = orbits["stable"].values

    def of(claim):
        lo, hi = sorted((claim.lo_kmh, claim.hi_kmh))
        sel = (kmh >= lo - 1e-9) & (kmh <= hi + 1e-9)
        dist = [0.0 if lo <= b["speed_kmh"] <= hi else min(abs(b["speed_kmh"] - lo),
                                                             abs(b["speed_kmh"] - hi))
                for b in bifs if b["kind"] != "grazing"]  # fmt: skip
        return {"orbit_max_modulus": float(np.nanmax(mod[sel])) if sel.any() else None,
                "orbit_all_stable": bool(np.all(stable[sel])) if sel.any() else None,
                "nearest_bifurcation_kmh": min(dist) if dist else None,
                "branch_complete": branch_ok}  # fmt: skip

    return of


def _case_result(name, ds, ds_short, speed_rows, reading, evidence=None):
    speeds, classes = ds["speed_kmh"].values, ds["motion_class"].values
    short_classes = ds_short["motion_class"].values
    rows = []
    for c in claims(name):
        v = verdict(c, speeds, classes)
        vs = verdict(c, speeds, short_classes)
        rows.append({**v, "found_short_transient": vs["found"], "match_short_transient": vs["match"],
                     **(evidence(c) if evidence else {})})
    return {
        "reading": reading,
        "regions": _region_rows(ds),
        "regions_short_transient": _region_rows(ds_short),
        "claims": rows,
        "speeds": speed_rows,
        "lle_range": [float(np.nanmin(ds["lle"].values)), float(np.nanmax(ds["lle"].values))],
        "max_drift": float(np.nanmax(ds["section_drift"].values)),
        "max_drift_short_transient": float(np.nanmax(ds_short["section_drift"].values)),
    }


def _variations(vehicle, road, numerics):
    swapped = vehicle.replace(c_f2u=vehicle.c_f2d, c_f2d=vehicle.c_f2u, c_r2u=vehicle.c_r2d,
                              c_r2d=vehicle.c_r2u)  # fmt: skip
    out = [("baseline", "defaults", vehicle, road, numerics)]
    for law in ("equilibrium", "linear"):
        out.append(("force law", law, vehicle.replace(force_law=law), road, numerics))
    for a in (road.S1 / 8, road.S1 / 2):
        out.append(("ramp length a [m]", f"{a:g}", vehicle, road.replace(a=a), numerics))
    out.append(("damper pairing", "c_2u <-> c_2d swapped", swapped, road, numerics))
    for tr in (5.0, 20.0, 120.0):
        out.append(("transient [s]", f"{tr:g}", vehicle, road, numerics.replace(transient=tr)))
    for n in (128, 512):
        out.append(("steps per period", str(n), vehicle, road,
                    numerics.replace(steps_per_period=n)))  # fmt: skip
    return out


def _write_tables(out: Path, res: dict) -> list[Path]:
    import csv

    files = []
    rows = []
    for name, case in res["cases"].items():
        for r in case["regions"]:
            rows.append({"case": name, "transient": "default", **r})
        for r in case["regions_short_transient"]:
            rows.append({"case": name, "transient": "short", **r})
    cols = ["case", "transient", "class", "from_kmh", "to_kmh", "n_speeds", "boundary_kmh"]
    files.append(_csv(out / "regions.csv", rows, cols, csv))
    write_text(out / "regions.json", json.dumps(rows, indent=1))
    files.append(out / "regions.json")
    claim_rows = []
    for name, case in res["cases"].items():
        for c in case["claims"]:
            claim_rows.append({"case": name, "claim": c["claim"], "verdict": c["verdict"],
                               "match": c["match"], "n_speeds": c["n_speeds"],
                               "found": json.dumps(c["found"]),
                               "found_short_transient": json.dumps(c["found_short_transient"]),
                               "orbit_max_modulus": c.get("orbit_max_modulus"),
                               "orbit_all_stable": c.get("orbit_all_stable"),
                               "nearest_bifurcation_kmh": c.get("nearest_bifurcation_kmh")})
    files.append(_csv(out / "claims.csv", claim_rows, list(claim_rows[0]), csv))
    write_text(out / "claims.json", json.dumps(claim_rows, indent=1))
    files.append(out / "claims.json")
    files.append(_csv(out / "sensitivity.csv", res["sensitivity"], list(res["sensitivity"][0]),
                      csv))  # fmt: skip
    write_text(out / "sensitivity.json", json.dumps(res["sensitivity"], indent=1))
    files.append(out / "sensitivity.json")
    return files


def _csv(path, rows, cols, csv):
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    return path
