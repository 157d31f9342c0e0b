"""The reproduction report: one list of blocks rendered as Markdown and as one self-contained
HTML page (figures embedded), plus a manifest of every file."""

from __future__ import annotations

import base64
import hashlib
import html
import json
from pathlib import Path

from ridechaos._version import __version__
from ridechaos.io._files import write_text
from ridechaos.reproduce._claims import CASES, figure_stem

PAPER = ("Nonlinear dynamic analysis of constant-speed and variable-speed of autonomous vehicle "
         "passing uneven road")  # fmt: skip


def _fmt(x, nd=3):
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.{nd}g}"
    return str(x)


def _found(d: dict) -> str:
    return ", ".join(f"{k} {100 * v:.0f}%" for k, v in sorted(d.items(), key=lambda kv: -kv[1]))


def _blocks(res: dict, command: str) -> list[tuple]:
    b: list[tuple] = []
    b.append(("h1", "ridechaos: reproduction of the paper's study"))
    b.append(("p", f"Paper: *{PAPER}*. Made by `{command}` with ridechaos {__version__}. "
                   "Every number below comes from this run; the paper's regions are shown beside "
                   "them as claims to compare with, never as targets."))  # fmt: skip
    b.append(("h2", "Summary"))
    for line in _summary_lines(res):
        b.append(("li", line))
    for name in ("constant", "decelerate", "accelerate"):
        case, meta = res["cases"][name], CASES[name]
        b.append(("h2", f"{meta['title']}"))
        b.append(("p", f"Motion classes from: {case['reading']}. Largest Lyapunov exponent "
                       f"{case['lle_range'][0]:.3f} to {case['lle_range'][1]:.3f} 1/s; largest "
                       f"section drift {case['max_drift']:.1e} hump heights with the default "
                       f"transient, {case['max_drift_short_transient']:.1e} with the short "
                       "one."))  # fmt: skip
        if name == "constant":
            b.append(("img", "fig08_constant_bifurcation.png",
                      "Fig. 8 counterpart: bifurcation diagrams with the default transient"))
            b.append(("img", "fig08_constant_bifurcation_short_transient.png",
                      "Fig. 8 with a short transient: the same speeds before they settle"))
        else:
            fig = figure_stem(meta["bifurcation_figure"])
            b.append(("img", f"{fig}_{name}_pass.png",
                      f"{meta['bifurcation_figure']} counterpart: the true variable-speed pass "
                      f"({case['pass_samples']} hump starts, status {case['pass_status']})"))
            b.append(("img", f"{fig}_{name}_quasistatic.png",
                      f"{meta['bifurcation_figure']}, quasi-static reading: continuation "
                      "sweep with classes"))  # fmt: skip
        b.append(("h3", "The paper's claims and what this run finds"))
        b.append(("table", ["paper's claim", "verdict", "match", "found (default transient)",
                            "found (short transient)", "orbits: largest multiplier modulus",
                            "nearest bifurcation [km/h]"],
                  [[c["claim"], c["verdict"], _fmt(c["match"]), _found(c["found"]),
                    _found(c["found_short_transient"]),
                    _fmt(c.get("orbit_max_modulus"), 4) + (
                        " (all stable)" if c.get("orbit_all_stable") else ""),
                    "none on the branch" if c.get("nearest_bifurcation_kmh") is None
                    else _fmt(c["nearest_bifurcation_kmh"], 4)]
                   for c in case["claims"]]))  # fmt: skip
        b.append(("h3", "Regions and critical speeds (this run)"))
        b.append(("table", ["class", "from [km/h]", "to [km/h]", "speeds", "boundary [km/h]"],
                  [[r["class"], f"{r['from_kmh']:.2f}", f"{r['to_kmh']:.2f}", r["n_speeds"],
                    _fmt(r["boundary_kmh"], 5)] for r in case["regions"]]))  # fmt: skip
        b.append(("h3", "The paper's example speeds"))
        b.append(("table", ["figure", "speed [km/h]", "class", "class (short transient)",
                            "LLE [1/s]", "uncertainty", "section drift"],
                  [[s["figure"], f"{s['speed_kmh']:.2f}", s["class"], s["class_short_transient"],
                    _fmt(s["lle"]), _fmt(s["lle_uncertainty"], 2), _fmt(s["section_drift"], 2)]
                   for s in case["speeds"]]))  # fmt: skip
        for s in case["speeds"]:
            png = [f for f in s["files"] if f.endswith(".png")][0]
            b.append(("img", png, f"{s['figure']} counterpart at {s['speed_kmh']:.2f} km/h"))
    b.append(("h2", "Sensitivity to the readings the paper leaves open"))
    b.append(("p", "Constant speed, independent sweep on a coarser grid, one reading changed at "
                   "a time."))  # fmt: skip
    b.append(("table", ["setting", "value", "regions [km/h]", "periodic share", "LLE min", "LLE max"],
              [[r["setting"], r["value"], r["regions"], f"{100 * r['periodic_share']:.0f}%",
                _fmt(r["lle_min"]), _fmt(r["lle_max"])] for r in res["sensitivity"]]))
    b.append(("h2", "Model and settings"))
    b.append(("p", "The model, road, numerics and classifier thresholds of this run (SI units; "
                   "see docs/model.md and docs/analysis.md):"))  # fmt: skip
    b.append(("pre", json.dumps({"configuration": res["configuration"],
                                 "thresholds": res["thresholds"],
                                 "study": res["settings"]}, indent=1)))  # fmt: skip
    b.append(("h2", "Files"))
    b.append(("p", "Every file of this run, with checksums, is listed in `manifest.json`."))
    return b


def _summary_lines(res: dict) -> list[str]:
    lines = []
    for name in ("constant", "decelerate", "accelerate"):
        case = res["cases"][name]
        regs = "; ".join(f"{r['class']} {min(r['from_kmh'], r['to_kmh']):.2f}-"
                         f"{max(r['from_kmh'], r['to_kmh']):.2f} km/h" for r in case["regions"])
        verdicts = ", ".join(f"{c['claim']}: {c['verdict']}" for c in case["claims"])
        lines.append(f"**{CASES[name]['title']}** ({case['reading']}): {regs}. "
                     f"Paper's claims: {verdicts}.")  # fmt: skip
    orb = res.get("orbits")
    if orb:
        bifs = [b for b in orb["bifurcations"] if b["kind"] != "grazing"]
        lines.append(
            f"**Periodic orbits** (Newton on the stroboscopic map, no transient): "
            f"{orb['stable']} of {orb['speeds']} speeds have a certified stable period-1 orbit; "
            f"largest multiplier modulus {orb['max_modulus']:.4f}, Floquet exponents "
            f"{orb['floquet_exponent_range'][0]:.3f} to {orb['floquet_exponent_range'][1]:.3f} "
            "1/s. Bifurcations on the continued branch over 30-100 km/h: "
            + (", ".join(f"{b['kind']} at {b['speed_kmh']:.3f} km/h" for b in bifs) or "none")
            + ("" if orb["branch_reached_100_kmh"] else " (the branch stopped before 100 km/h)")
            + ". See docs/orbits.md."
        )  # fmt: skip
    for r in res.get("fixed_step_smear", []):
        lines.append(
            f"**A fixed step of {r['dt_ms']:g} ms** that does not divide T, with the section "
            f"taken at the nearest step, smears the period-1 section into an arc "
            f"{r['width_min']:.1e}-{r['width_max']:.1e} hump heights wide (widest in "
            f"{r['widest_variable']}; {r['width_at_30_kmh']:.1e} at 30 km/h, "
            f"{r['width_at_100_kmh']:.1e} at 100 km/h): wider than the section tolerance at "
            f"{100 * r['share_above_tolerance']:.0f} % of the speeds, but it narrows with speed "
            "(fig08_fixed_step_smear)."
        )  # fmt: skip
    return lines


def _md(blocks) -> str:
    out = []
    for kind, *rest in blocks:
        if kind in ("h1", "h2", "h3"):
            out.append("#" * int(kind[1]) + " " + rest[0] + "\n")
        elif kind == "p":
            out.append(rest[0] + "\n")
        elif kind == "li":
            out.append("- " + rest[0])
        elif kind == "img":
            out.append(f"![{rest[1]}]({rest[0]})\n\n*{rest[1]}*\n")
        elif kind == "pre":
            out.append("```json\n" + rest[0] + "\n```\n")
        elif kind == "table":
            head, rows = rest
            out.append("| " + " | ".join(head) + " |")
            out.append("|" + "---|" * len(head))
            for r in rows:
                out.append("| " + " | ".join(str(x) for x in r) + " |")
            out.append("")
    return "\n".join(out) + "\n"


def _inline(text: str) -> str:
    t = html.escape(text)
    parts = t.split("**")
    t = "".join(f"<b>{p}</b>" if i % 2 else p for i, p in enumerate(parts))
    parts = t.split("`")
    t = "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))
    parts = t.split("*")
    return "".join(f"<i>{p}</i>" if i % 2 else p for i, p in enumerate(parts))


CSS = """body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}h1{border-bottom:2px solid #ccc}
h2{margin-top:2em;border-bottom:1px solid #ddd}table{border-collapse:collapse;margin:1em 0;
font-size:.9em}td,th{border:1px solid #ccc;padding:.3em .6em;vertical-align:top}th{background:#f3f3f3}
figure{margin:1.5em 0}img{max-width:100%;border:1px solid #eee}figcaption{font-style:italic;
color:#555}pre{background:#f7f7f7;padding:1em;overflow:auto;font-size:.8em;max-height:30em}"""


def _html(blocks, folder: Path) -> str:
    body, in_list = [], False
    for kind, *rest in blocks:
        if kind != "li" and in_list:
            body.append("</ul>")
            in_list = False
        if kind in ("h1", "h2", "h3"):
            body.append(f"<{kind}>{_inline(rest[0])}</{kind}>")
        elif kind == "p":
            body.append(f"<p>{_inline(rest[0])}</p>")
        elif kind == "li":
            if not in_list:
                body.append("<ul>")
                in_list = True
            body.append(f"<li>{_inline(rest[0])}</li>")
        elif kind == "img":
            data = base64.b64encode((folder / rest[0]).read_bytes()).decode()
            body.append(f'<figure><img alt="{html.escape(rest[1])}" '
                        f'src="data:image/png;base64,{data}"><figcaption>{_inline(rest[1])}'
                        "</figcaption></figure>")  # fmt: skip
        elif kind == "pre":
            body.append(f"<pre>{html.escape(rest[0])}</pre>")
        elif kind == "table":
            head, rows = rest
            t = ["<table><tr>" + "".join(f"<th>{_inline(h)}</th>" for h in head) + "</tr>"]
            for r in rows:
                t.append("<tr>" + "".join(f"<td>{_inline(str(x))}</td>" for x in r) + "</tr>")
            body.append("".join(t) + "</table>")
    if in_list:
        body.append("</ul>")
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            "<title>ridechaos reproduction</title><style>" + CSS + "</style></head><body>"
            + "\n".join(body) + "</body></html>\n")  # fmt: skip


def write_report(out: Path, res: dict, command: str) -> list[Path]:
    """Write report.md, report.html and manifest.json into ``out``; return their paths."""
    out = Path(out)
    blocks = _blocks(res, command)
    md = out / "report.md"
    write_text(md, _md(blocks))
    page = out / "report.html"
    write_text(page, _html(blocks, out))
    listed = sorted(set(res["files"]) | {"report.md", "report.html"})
    manifest = {
        "ridechaos_version": __version__,
        "command": command,
        "configuration": res["configuration"],
        "thresholds": res["thresholds"],
        "study": res["settings"],
        "files": [{"path": p, "bytes": (out / p).stat().st_size,
                   "sha256": hashlib.sha256((out / p).read_bytes()).hexdigest()}
                  for p in listed],
    }  # fmt: skip
    man = out / "manifest.json"
    write_text(man, json.dumps(manifest, indent=1))
    return [md, page, man]
