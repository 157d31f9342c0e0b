"""The explorer's page: Panel widgets and Bokeh figures over :mod:`ridechaos.explore._compute`.

Cheap views (the four panels, comfort, multipliers) follow the controls live; a bifurcation
window is computed on its button, with a progress bar and a cancel button. A tap on the diagram
picks the speed; a box selection (the diagram's default drag) recomputes that speed window at a
finer step; "back" restores the previous window from memory and "reset" goes to 30-100 km/h.
Every field is checked on every change and its message shown under it until the value is
fixed. Each session runs in the one server process, so the Numba kernels stay compiled.
"""

from __future__ import annotations

import io
import threading
import time

import numpy as np

from ridechaos.model import FORCE_LAWS, STATE_NAMES, STATE_UNITS

CLASS_COLORS = {"period-1": "#2ca02c", "period-n": "#9467bd", "quasi-periodic": "#1f77b4",
                "chaotic": "#d62728", "transient": "#ff7f0e", "undetermined": "#7f7f7f",
                "diverged": "#000000"}  # fmt: skip
CLASS_MEANING = {"period-1": "period-1", "period-n": "period-n (n ≥ 2)",
                 "quasi-periodic": "quasi-periodic", "chaotic": "chaotic",
                 "transient": "transient (not settled)",
                 "undetermined": "undetermined (no test conclusive)", "diverged": "diverged"}
CACHE_VIEWS = 32  # bifurcation windows kept in memory per page (back, reset, var changes)


def _color(cls: str) -> str:
    if cls in CLASS_COLORS:
        return CLASS_COLORS[cls]
    return CLASS_COLORS["period-n"] if cls.startswith("period-") else CLASS_COLORS["undetermined"]


def legend_html() -> str:
    """The class strip's legend: a swatch and a name per class."""
    items = "".join(
        f'<span style="margin-right:12px;white-space:nowrap"><span style="display:inline-block;'
        f'width:12px;height:12px;background:{c};vertical-align:middle;margin-right:4px">'
        f"</span>{CLASS_MEANING[k]}</span>" for k, c in CLASS_COLORS.items())  # fmt: skip
    return f'<div class="rc-legend">motion class: {items}</div>'


def _axis(k: int, suffix: str = "") -> str:
    return f"{STATE_NAMES[k]}{suffix} [{STATE_UNITS[k]}]"


def _psd_unit(k: int) -> str:
    u = STATE_UNITS[k]
    return f"({u})²/Hz" if "/" in u else f"{u}²/Hz"


def _partner(i: int) -> int:
    return i + 1 if i % 2 == 0 else i - 1


def comfort_text(m: dict) -> str:
    """The comfort and road-holding line, every figure with its unit."""
    status = m.get("status")
    if status == "diverged":
        return "comfort: no figures, the run diverged"
    if status != "ok":
        return f"comfort: {status}"
    peak, lift = m["tyre_load_peak"], m["lift_off_fraction"]
    return (f"ride (ISO 2631-1): a_w seat {m['a_w_seat']:.3f} m/s², VDV seat {m['vdv_seat']:.3f} "
            f"m/s^1.75, a_v {m['a_v_total']:.3f} m/s² ({', '.join(m['comfort'])}); road holding: "
            f"peak dynamic tyre load {max(peak):.2f} × static (front {peak[0]:.2f}, rear "
            f"{peak[1]:.2f}), tyre off the road {100 * max(lift):.1f} % of the time")  # fmt: skip


def build_app(initial: dict | None = None):
    """A fresh page (one per browser session); ``initial`` sets fields by key (those of
    :data:`ridechaos.explore._fields.DEFAULTS`) and ``overrides``, vehicle parameters applied on
    top of the chosen preset."""
    import panel as pn
    from bokeh.events import SelectionGeometry, Tap
    from bokeh.models import BasicTickFormatter, BoxSelectTool, ColumnDataSource, HoverTool, Range1d, Span
    from bokeh.plotting import figure

    from ridechaos.explore import _compute as C
    from ridechaos.explore import _fields as F
    from ridechaos.explore import _files
    from ridechaos.model import VEHICLE_PRESETS

    init = dict(F.DEFAULTS)
    init.update({k: v for k, v in (initial or {}).items() if k != "overrides"})
    overrides = dict((initial or {}).get("overrides", {}))

    w = {}
    for key, (label, _kind) in F.NUMBER_FIELDS.items():
        w[key] = pn.widgets.TextInput(name=label, value=F.text_of(init[key]),
                                      width=100 if key in ("from", "to", "speeds") else 150)
    w["law"] = pn.widgets.Select(name="force law", options=list(FORCE_LAWS), value=init["law"],
                                 width=150)  # fmt: skip
    w["vehicle"] = pn.widgets.Select(name="vehicle", options=list(VEHICLE_PRESETS),
                                     value=init["vehicle"], width=150)  # fmt: skip
    w["var"] = pn.widgets.Select(name="variable", options=list(STATE_NAMES), value=init["var"],
                                 width=150)  # fmt: skip
    err = {k: pn.pane.HTML("", visible=False, name=f"error_{k}", css_classes=["rc-error"],
                           width=w[k].width, margin=(0, 10, 6, 10),
                           styles={"color": "#b00020", "font-size": "12px"})
           for k in w}  # fmt: skip

    def field(k):
        return pn.Column(w[k], err[k], margin=0)

    over_note = pn.pane.Markdown(
        "vehicle parameters from the config file: " + ", ".join(
            f"{k} = {F.text_of(v)}" for k, v in sorted(overrides.items())),
        visible=bool(overrides), width=160, name="overrides")  # fmt: skip
    # a slider for the speed, tied to the box; its range grows to hold any typed speed. It
    # acts when released, so a drag asks for one computation, not dozens
    sp0 = float(init["speed"])
    slider = pn.widgets.FloatSlider(name="speed slider [km/h]", start=min(20.0, sp0),
                                    end=max(110.0, sp0), step=0.1, value=sp0,
                                    width=160)  # fmt: skip

    status = pn.pane.Markdown("", name="status", width=780)
    comfort_pane = pn.pane.Markdown("", name="comfort", width=780)
    poinc_note = pn.pane.Markdown("", name="poincare_note", width=380)
    mu_note = pn.pane.Markdown("", name="mu_note", width=260)
    window_note = pn.pane.Markdown("", name="window_note", width=780)
    strip_note = pn.pane.Markdown("", name="strip_note", width=780)
    picked = pn.pane.Markdown("", name="picked")
    legend = pn.pane.HTML(legend_html(), name="legend", width=780)

    src = {name: ColumnDataSource(data=d, name=name) for name, d in {
        "phase_source": {"x": [], "y": []},
        "poincare_source": {"x": [], "y": [], "x_value": [], "y_value": [], "n": []},
        "history_source": {"t": [], "y": []}, "psd_source": {"f": [], "p": []},
        "bif_source": {"x": [], "y": [], "c": []}, "lle_source": {"x": [], "y": []},
        "strip_source": {"x": [], "c": [], "w": [], "cls": [], "lle": []},
        "mu_source": {"re": [], "im": [], "mod": []},
    }.items()}  # fmt: skip
    kw = dict(height=260, width=380, tools="pan,wheel_zoom,box_zoom,reset,save")
    f_phase = figure(title="phase portrait (last 30 periods)", name="phase", **kw)
    f_phase.line("x", "y", source=src["phase_source"], line_width=0.8)
    f_poinc = figure(title="Poincaré map y(nT)", name="poincare", x_range=Range1d(-1, 1),
                     y_range=Range1d(-1, 1), **kw)  # fmt: skip
    f_poinc.scatter("x", "y", source=src["poincare_source"], size=4, color="#d62728")
    for ax in (*f_poinc.axis, *f_phase.axis):  # few ticks: long labels do not run together
        ax.ticker.desired_num_ticks = 4
    for ax in f_poinc.axis:
        ax.formatter = BasicTickFormatter(precision=2, power_limit_low=-3)
    f_poinc.add_tools(HoverTool(tooltips=[("n", "@n"), ("x", "@x_value{0.000000000}"),
                                          ("y", "@y_value{0.000000000}")]))  # fmt: skip
    f_hist = figure(title="time history (last 30 periods)", name="history",
                    x_axis_label="t [s]", **kw)  # fmt: skip
    f_hist.line("t", "y", source=src["history_source"], line_width=0.8)
    f_psd = figure(title="power spectrum (dotted: the excitation and its harmonics)",
                   name="spectrum", x_axis_label="f [Hz]", y_axis_type="log", **kw)  # fmt: skip
    f_psd.line("f", "p", source=src["psd_source"])
    harm_spans = []
    f_bif = figure(title="bifurcation diagram: tap picks a speed, box-select (drag) refines",
                   x_axis_label="speed [km/h]", height=300, width=780, name="bifurcation",
                   y_range=Range1d(-1, 1), tools="tap,box_select,pan,wheel_zoom,reset,save")
    box = f_bif.select_one(BoxSelectTool)
    box.dimensions = "width"
    f_bif.toolbar.active_drag = box
    f_bif.scatter("x", "y", source=src["bif_source"], size=1.5, color="c")
    f_strip = figure(height=80, width=780, x_range=f_bif.x_range, toolbar_location=None,
                     title="motion class (hover: speed, class, exponent)", name="strip",
                     tools="")  # fmt: skip
    f_strip.rect("x", 0, "w", 1, source=src["strip_source"], color="c")
    f_strip.add_tools(HoverTool(tooltips=[("speed", "@x{0.000} km/h"), ("class", "@cls"),
                                          ("LLE", "@lle{0.000} 1/s")]))  # fmt: skip
    f_strip.yaxis.visible = False
    f_lle = figure(height=170, width=780, x_range=f_bif.x_range, title="largest Lyapunov "
                   "exponent", name="lle", x_axis_label="speed [km/h]",
                   y_axis_label="LLE [1/s]", toolbar_location=None)  # fmt: skip
    f_lle.line("x", "y", source=src["lle_source"])
    f_lle.add_layout(Span(location=0, dimension="width", line_dash="dashed"))
    speed_spans = [Span(location=sp0, dimension="height", line_color="#d62728", line_width=1.5)
                   for _ in range(2)]  # fmt: skip
    f_bif.add_layout(speed_spans[0])
    f_strip.add_layout(speed_spans[1])
    f_mu = figure(title="Floquet multipliers μ", height=260, width=260, match_aspect=True,
                  name="floquet", x_range=(-1.2, 1.2), y_range=(-1.2, 1.2), tools="save",
                  x_axis_label="Re μ", y_axis_label="Im μ")  # fmt: skip
    th = np.linspace(0, 2 * np.pi, 200)
    f_mu.line(np.cos(th), np.sin(th), color="#7f7f7f")
    f_mu.scatter("re", "im", source=src["mu_source"], size=7, color="#9467bd")

    # last: the live view (its data, values, objects); view: the diagram on the page;
    # history: the diagrams before it (back restores them); cache: windows by their settings
    state = {"last": None, "view": None, "history": [], "cache": {}, "cancel": None,
             "running": None}  # fmt: skip

    def texts():
        return {k: v.value for k, v in w.items()}

    def show_errors(errors):
        for k, pane in err.items():
            msg = errors.get(k)
            pane.object = msg or ""
            pane.visible = bool(msg)

    def checked():
        values, errors = F.check(texts(), overrides)
        errors.update({k: v for k, v in F.window_errors(values).items() if k not in errors})
        show_errors(errors)
        return values, errors

    def model_errors(errors):
        return [k for k in errors if k not in ("from", "to", "speeds")]

    def update_one(*_):
        values, errors = checked()
        refresh_notes(values)
        if model_errors(errors):
            shown = state["last"]
            status.object = ("**not updated**: fix the field marked in red" + (
                f"; the views still show {shown['d']['speed_kmh']:g} km/h with the settings "
                "before" if shown else ""))  # fmt: skip
            return
        veh, road, num = F.build(values, overrides)
        t_start = time.perf_counter()
        try:
            d = C.one_speed(values["speed"], veh, road, num)
        except ValueError as exc:
            status.object = f"**not computed**: {exc}"
            return
        mu = C.multipliers(values["speed"], veh, road, num)
        state["last"] = {"d": d, "values": values, "objects": (veh, road, num), "mu": mu,
                         "ms": 1e3 * (time.perf_counter() - t_start)}  # fmt: skip
        with pn.io.hold():  # every view's change goes out in one message: one redraw
            draw_one()
            refresh_notes(values)

    def draw_one():
        last = state["last"]
        d, (veh, road, _num), mu = last["d"], last["objects"], last["mu"]
        i = STATE_NAMES.index(w["var"].value)
        j = _partner(i)
        sec = d["section"]
        pv = C.poincare_view(sec, i, j, veh, road, d["f0"])
        src["poincare_source"].data = {"x": pv["x"]["values"], "y": pv["y"]["values"],
                                       "x_value": sec[:, i], "y_value": sec[:, j],
                                       "n": np.arange(sec.shape[0])}  # fmt: skip
        f_poinc.x_range.start, f_poinc.x_range.end = pv["x"]["range"]
        f_poinc.y_range.start, f_poinc.y_range.end = pv["y"]["range"]
        f_poinc.xaxis.axis_label = pv["x"]["label"]
        f_poinc.yaxis.axis_label = pv["y"]["label"]
        poinc_note.object = f"Poincaré map: {pv['note']}"
        # the last 30 periods are drawn (the spectrum uses all of them)
        tail = slice(max(0, d["t"].size - 30 * d["samples_per_period"]), None)
        y = d["y"][tail]
        src["phase_source"].data = {"x": y[:, i], "y": y[:, j]}
        f_phase.xaxis.axis_label, f_phase.yaxis.axis_label = _axis(i), _axis(j)
        src["history_source"].data = {"t": d["t"][tail], "y": y[:, i]}
        f_hist.yaxis.axis_label = _axis(i)
        f, p = d["spectra"].get(w["var"].value, (np.array([]), np.array([])))
        good = (p > 0) & (f <= 12 * d["f0"])
        src["psd_source"].data = {"f": f[good], "p": p[good]}
        f_psd.yaxis.axis_label = f"PSD of {STATE_NAMES[i]} [{_psd_unit(i)}]"
        for s in harm_spans:
            s.visible = False
        for k, fh in enumerate(d["harmonics"][:6]):
            if k >= len(harm_spans):
                harm_spans.append(Span(dimension="height", line_dash="dotted",
                                       line_color="#ff7f0e"))  # fmt: skip
                f_psd.add_layout(harm_spans[-1])
            harm_spans[k].location = float(fh)
            harm_spans[k].visible = True
        for s in speed_spans:
            s.location = float(d["speed_kmh"])
        status.object = (f"**{d['speed_kmh']:g} km/h**: {d['class']}, LLE {d['lle']:.3f} 1/s, "
                         f"excitation {d['f0']:.2f} Hz, run {d['status']} (computed in "
                         f"{last['ms']:.0f} ms)")  # fmt: skip
        if mu:
            src["mu_source"].data = {"re": mu["re"], "im": mu["im"],
                                     "mod": np.hypot(mu["re"], mu["im"])}  # fmt: skip
            mu_note.object = (f"period-1 orbit: max |μ| = {mu['max_modulus']:.3f} "
                              f"({'stable' if mu['stable'] else 'unstable'})")  # fmt: skip
        else:
            src["mu_source"].data = {"re": [], "im": [], "mod": []}
            mu_note.object = "no multipliers: no converged period-1 orbit, or bump stops"
        comfort_pane.object = comfort_text(d["comfort"])

    def refresh_notes(values=None):
        """The diagram's own state: what it was computed for, whether the fields moved on, and
        how the strip reads at the live speed."""
        values = values if values is not None else F.check(texts(), overrides)[0]
        view = state["view"]
        if state["running"]:
            a, b, n = state["running"]
            head = f"computing {a:g}–{b:g} km/h, {n} speeds…"
        elif view is None:
            head = "no diagram yet"
        else:
            a, b, n = view["window"]
            head = f"diagram: {a:g}–{b:g} km/h, {n} speeds ({view['seconds']:.1f} s)"
        if view is not None:
            moved = F.changed(values, view["values"])
            if view["overrides"] != overrides:
                moved.append("vehicle parameters")
            if moved:
                head += ("; **out of date**: computed for " + ", ".join(moved)
                         + ": press compute window")  # fmt: skip
        if state.get("note"):
            head += "; " + state["note"]
        window_note.object = head
        strip_note.object = strip_text(values)

    def strip_text(values):
        last, view = state["last"], state["view"]
        if last is None or view is None:
            return ""
        d, res = last["d"], view["res"]
        kmh = res["kmh"]
        k = int(np.argmin(np.abs(kmh - d["speed_kmh"])))
        same = not F.changed(last["values"], view["values"])
        if abs(kmh[k] - d["speed_kmh"]) <= 1e-9 * max(1.0, d["speed_kmh"]):
            if same and res["classes"][k] != d["class"]:
                return (f"strip at {kmh[k]:.6g} km/h: {res['classes'][k]}, the status line: "
                        f"{d['class']} (the same run: they should agree)")  # fmt: skip
            return f"strip at {kmh[k]:.6g} km/h: {res['classes'][k]}" + (
                "" if same else " (computed with other settings)")
        if not (kmh[0] <= d["speed_kmh"] <= kmh[-1]):
            return f"{d['speed_kmh']:g} km/h is outside the diagram's window"
        return (f"the strip has no speed {d['speed_kmh']:g} km/h (its speeds are "
                f"{(kmh[-1] - kmh[0]) / max(len(kmh) - 1, 1):.3g} km/h apart); the nearest, "
                f"{kmh[k]:.4g} km/h, is {res['classes'][k]} (LLE {res['lle'][k]:.3f} 1/s); the "
                f"status line gives {d['speed_kmh']:g} km/h itself")  # fmt: skip

    def on_speed(event):
        value, error = F.parse("speed", event.new)
        if error is None and np.isfinite(value) and value > 0:
            slider.start, slider.end = min(20.0, value), max(110.0, value)
            if value != slider.value:
                slider.value = value
        update_one()

    def from_slider(event):
        if event.new is not None:
            w["speed"].value = F.text_of(round(float(event.new), 2))

    slider.param.watch(from_slider, "value_throttled")
    w["speed"].param.watch(on_speed, "value")
    for name in F.MODEL_KEYS:
        w[name].param.watch(update_one, "value")
    w["var"].param.watch(lambda _: (state["last"] and draw_one(), draw_window()), "value")
    for name in ("from", "to", "speeds"):
        w[name].param.watch(lambda _: (checked(), refresh_notes()), "value")

    progress = pn.indicators.Progress(name="progress", value=0, max=100, width=200,
                                      visible=False)  # fmt: skip
    progress_label = pn.pane.Markdown("", name="progress_label", visible=False)
    compute = pn.widgets.Button(name="compute window", button_type="primary", width=130)
    cancel = pn.widgets.Button(name="cancel", width=80, disabled=True)
    back = pn.widgets.Button(name="back", width=70, disabled=True)
    reset = pn.widgets.Button(name="reset", width=70)
    doc = pn.state.curdoc

    def cache_key(window, values):
        return (window, tuple(values.get(k) for k in F.MODEL_KEYS),
                tuple(sorted(overrides.items())))  # fmt: skip

    def set_window_fields(window):
        a, b, n = window
        w["from"].value, w["to"].value, w["speeds"].value = (F.text_of(a), F.text_of(b),
                                                             F.text_of(int(n)))  # fmt: skip

    def draw_window():
        view = state["view"]
        if view is None:
            return
        res = view["res"]
        var = STATE_NAMES.index(w["var"].value)
        ys = res["section"][:, :, var].ravel()
        colors = [_color(c) for c in np.repeat(res["classes"], res["section"].shape[1])]
        src["bif_source"].data = {"x": res["x"], "y": ys, "c": colors}
        a, b, n = view["window"]
        width = (b - a) / max(n - 1, 1)
        src["strip_source"].data = {"x": res["kmh"], "w": [width] * n, "cls": res["classes"],
                                    "lle": res["lle"],
                                    "c": [_color(c) for c in res["classes"]]}  # fmt: skip
        src["lle_source"].data = {"x": res["kmh"], "y": res["lle"]}
        f_bif.x_range.start, f_bif.x_range.end = a - width / 2, b + width / 2
        fin = ys[np.isfinite(ys)]
        lo, hi = (float(fin.min()), float(fin.max())) if fin.size else (-1.0, 1.0)
        pad = 0.05 * (hi - lo) if hi > lo else max(1e-6, 1e-3 * abs(hi))
        f_bif.y_range.start, f_bif.y_range.end = lo - pad, hi + pad
        f_bif.yaxis.axis_label = _axis(var, "(nT)")

    def show_view(view):
        state["view"] = view
        set_window_fields(view["window"])
        back.disabled = not state["history"]
        with pn.io.hold():
            draw_window()
            refresh_notes()

    def run_window(a, b, n, push=True):
        if state["running"]:
            return
        values, errors = checked()
        if errors:
            state["note"] = "not computed: fix the field marked in red"
            refresh_notes(values)
            return
        state["note"] = ""
        window = (float(a), float(b), int(n))
        key = cache_key(window, values)
        if key in state["cache"]:  # the same window with the same settings: no recomputation
            if push and state["view"] is not None and state["view"]["key"] != key:
                state["history"].append(state["view"])
            show_view(state["cache"][key])
            return
        veh, road, num = F.build(values, overrides)
        flag = threading.Event()
        state["cancel"], state["running"] = flag, window
        compute.disabled, cancel.disabled, back.disabled, reset.disabled = True, False, True, True
        progress.value, progress.visible, progress_label.visible = 0, True, True
        progress_label.object = f"computing {a:g}–{b:g} km/h, {n} speeds: 0 %"
        refresh_notes(values)
        var = STATE_NAMES.index(w["var"].value)

        def report(done, total):
            if flag.is_set():
                raise KeyboardInterrupt
            pct = int(100 * done / total)

            def tick():
                progress.value = pct
                progress_label.object = f"computing {a:g}–{b:g} km/h, {n} speeds: {pct} %"

            doc.add_next_tick_callback(tick)

        def work():
            t0 = time.perf_counter()
            note = ""
            try:
                res = C.window(a, b, n, veh, road, num, progress=report, var=var)
            except KeyboardInterrupt:
                res, note = None, "the last computation was cancelled"
            except ValueError as exc:
                res, note = None, f"not computed: {exc}"
            seconds = time.perf_counter() - t0

            def done():
                state["running"] = None
                compute.disabled, cancel.disabled, reset.disabled = False, True, False
                progress.visible = progress_label.visible = False
                state["note"] = note
                if res is None:
                    back.disabled = not state["history"]
                    if state["view"] is not None:  # the fields show the diagram on the page
                        set_window_fields(state["view"]["window"])
                    refresh_notes()
                    return
                view = {"window": window, "res": res, "values": values, "key": key,
                        "overrides": dict(overrides), "seconds": seconds,
                        "toml": _files.config_toml({**values, "from": window[0],
                                                    "to": window[1], "speeds": window[2]},
                                                   veh, road, num, overrides)}  # fmt: skip
                state["cache"][key] = view
                while len(state["cache"]) > CACHE_VIEWS:
                    state["cache"].pop(next(iter(state["cache"])))
                if push and state["view"] is not None:
                    state["history"].append(state["view"])
                show_view(view)

            doc.add_next_tick_callback(done)

        threading.Thread(target=work, daemon=True).start()

    def window_from_fields():
        values, errors = checked()
        if any(k in errors for k in ("from", "to", "speeds")):
            state["note"] = "not computed: fix the window field marked in red"
            refresh_notes(values)
            return
        run_window(values["from"], values["to"], values["speeds"])

    compute.on_click(lambda _: window_from_fields())
    cancel.on_click(lambda _: state["cancel"] and state["cancel"].set())

    def go_back(_):
        if state["history"] and not state["running"]:
            state["note"] = ""
            show_view(state["history"].pop())

    back.on_click(go_back)

    def go_reset(_):
        state["history"].clear()
        d = F.DEFAULTS
        run_window(d["from"], d["to"], d["speeds"], push=False)

    reset.on_click(go_reset)

    def on_tap(event):
        if event.x is not None:
            w["speed"].value = F.text_of(round(float(event.x), 2))
            picked.object = f"picked speed: {F.parse('speed', w['speed'].value)[0]:g} km/h"

    def on_select(event):
        g = event.geometry
        if event.final and g.get("type") == "rect":
            a, b = F.round_window(g["x0"], g["x1"])
            values = F.check(texts(), overrides)[0]
            if b > a and values.get("speeds"):
                run_window(a, b, values["speeds"])

    f_bif.on_event(Tap, on_tap)
    f_bif.on_event(SelectionGeometry, on_select)

    def live_toml():
        last = state["last"]
        if last is None:
            return ""
        values = dict(last["values"])
        view = state["view"]
        if view is not None:
            values["from"], values["to"], values["speeds"] = view["window"]
        text = _files.config_toml(values, *last["objects"], overrides)
        if view is not None and F.changed(last["values"], view["values"]):
            text = ("# note: the diagram on the page was computed with other settings; this "
                    "file gives the live view's\n") + text  # fmt: skip
        return text

    def toml_file():
        return io.BytesIO(live_toml().encode())

    def section_csv():
        last = state["last"]
        text = _files.section_csv(last["d"], live_toml()) if last else "# nothing computed\n"
        return io.BytesIO(text.encode())

    def window_csv():
        view = state["view"]
        text = _files.window_csv(view["res"], view["toml"]) if view else "# no diagram\n"
        return io.BytesIO(text.encode())

    downloads = pn.Row(
        pn.widgets.FileDownload(callback=toml_file, filename="ridechaos-view.toml",
                                label="configuration (TOML)", width=170),
        pn.widgets.FileDownload(callback=section_csv, filename="section.csv",
                                label="section (CSV)", width=130),
        pn.widgets.FileDownload(callback=window_csv, filename="window.csv",
                                label="window (CSV)", width=130),
    )  # fmt: skip
    controls = pn.Column("### ridechaos explorer", field("speed"), slider,
                         *[field(k) for k in ("h", "S1", "S2", "a", "law", "vehicle")],
                         over_note,
                         *[field(k) for k in ("transient", "periods", "steps", "var")],
                         width=190)  # fmt: skip
    page = pn.Row(controls, pn.Column(
        status, comfort_pane, pn.Row(f_phase, pn.Column(f_poinc, poinc_note),
                                     pn.Column(f_mu, mu_note)),
        pn.Row(f_hist, f_psd),
        pn.Row(field("from"), field("to"), field("speeds"), compute, cancel, back, reset,
               pn.Column(progress_label, progress)),
        window_note, picked, f_bif, f_strip, legend, strip_note, f_lle, downloads))  # fmt: skip
    update_one()
    # the first window once the page has loaded: its worker's callbacks need the session (started
    # while the page was still being served, its result could be lost and the diagram stay empty)
    pn.state.onload(lambda: run_window(init["from"], init["to"], init["speeds"], push=False))
    return page


def serve(port: int, host: str = "127.0.0.1", show: bool = True, initial: dict | None = None):
    """Start the server (blocking until SIGTERM or Ctrl-C, which stop it cleanly); prints
    nothing itself (the command does)."""
    import os
    import signal

    import panel as pn

    server = pn.serve({"/": lambda: build_app(initial)}, port=port, address=host, show=False,
                      title="ridechaos", websocket_origin=[f"{host}:{port}", f"localhost:{port}"],
                      threaded=False, start=False, verbose=False)  # fmt: skip
    loop = server.io_loop
    stopped = []

    def stop():
        server.stop()
        loop.stop()

    def on_signal(signum, _frame):
        stopped.append(signum)
        # a window's thread or a kernel may hold on; the process goes within 2.5 s regardless
        timer = threading.Timer(2.5, os._exit, (128 + signum,))
        timer.daemon = True
        timer.start()
        loop.asyncio_loop.call_soon_threadsafe(stop)

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    server.start()
    if show:
        loop.add_callback(server.show, "/")
    loop.start()
    return stopped[0] if stopped else None
