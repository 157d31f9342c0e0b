"""The explorer's page: Panel widgets and Bokeh figures over :mod:`ridechaos.explore._compute`.

Cheap views (the four panels, comfort, multipliers) follow the controls live; a bifurcation
window is computed on its button, with a progress bar and a cancel button. A tap on the diagram
picks the speed; a box selection recomputes that speed window at a finer step; "back" and
"reset" walk the window history. Each session runs in the one server process, so the Numba
kernels stay compiled between requests.
"""

from __future__ import annotations

import io
import threading

import numpy as np

from ridechaos.model import FORCE_LAWS, STATE_NAMES

CLASS_COLORS = {"period-1": "#2ca02c", "quasi-periodic": "#1f77b4", "chaotic": "#d62728",
                "transient": "#ff7f0e", "undetermined": "#7f7f7f", "diverged": "#000000"}


def _color(cls: str) -> str:
    return CLASS_COLORS.get(cls, "#9467bd" if cls.startswith("period-") else "#7f7f7f")


def build_app(initial: dict | None = None):
    """A fresh page (one per browser session); ``initial`` sets widgets by name (``speed``,
    ``h``, ``S1``, ``S2``, ``a``, ``law``, ``vehicle``, ``transient``, ``periods``, ``steps``)."""
    import panel as pn
    from bokeh.events import SelectionGeometry, Tap
    from bokeh.models import BoxSelectTool, ColumnDataSource, Span
    from bokeh.plotting import figure

    from ridechaos.explore import _compute as C
    from ridechaos.integrate import Numerics
    from ridechaos.model import VEHICLE_PRESETS, vehicle_preset
    from ridechaos.road import HumpField

    w = {
        "speed": pn.widgets.FloatInput(name="speed [km/h]", value=54.2, step=0.5, width=130),
        "h": pn.widgets.FloatInput(name="hump height h [m]", value=0.015, step=0.005, width=130),
        "S1": pn.widgets.FloatInput(name="hump length S1 [m]", value=0.5, step=0.05, width=130),
        "S2": pn.widgets.FloatInput(name="gap S2 [m]", value=0.5, step=0.05, width=130),
        "a": pn.widgets.FloatInput(name="ramp a [m] (0: S1/4)", value=0.0, step=0.01, width=130),
        "law": pn.widgets.Select(name="force law", options=list(FORCE_LAWS), value="preloaded",
                                 width=130),
        "vehicle": pn.widgets.Select(name="vehicle", options=list(VEHICLE_PRESETS),
                                     value="paper", width=130),
        "transient": pn.widgets.FloatInput(name="transient [s]", value=60.0, step=5, width=130),
        "periods": pn.widgets.IntInput(name="recorded periods", value=300, step=50, width=130),
        "steps": pn.widgets.IntInput(name="steps per period", value=256, step=64, width=130),
        "var": pn.widgets.Select(name="variable", options=list(STATE_NAMES), value="x_b",
                                 width=130),
    }  # fmt: skip
    for name, value in (initial or {}).items():
        w[name].value = value
    # a slider for the speed, tied to the box (the box takes any value, the slider 20-110 km/h);
    # the slider acts when released, so a drag asks for one computation, not dozens
    slider = pn.widgets.FloatSlider(name="speed", start=20.0, end=110.0, step=0.1,
                                    value=float(w["speed"].value), width=150)  # fmt: skip

    def _from_slider(event):
        if event.new is not None and event.new != w["speed"].value:
            w["speed"].value = round(float(event.new), 2)

    def _to_slider(event):
        if event.new is not None and 20.0 <= event.new <= 110.0 and event.new != slider.value:
            slider.value = float(event.new)

    slider.param.watch(_from_slider, "value_throttled")
    w["speed"].param.watch(_to_slider, "value")
    message = pn.pane.Alert("", alert_type="danger", visible=False, name="message",
                            css_classes=["rc-message"])
    status = pn.pane.Markdown("", name="status")
    picked = pn.pane.Markdown("", name="picked")
    comfort_pane = pn.pane.Markdown("", name="comfort")

    def model():
        """Vehicle, road, numerics from the widgets; a ValueError carries the CLI's message."""
        if w["speed"].value is None or not (0 < w["speed"].value <= 1000):
            raise ValueError(f"speed must be > 0 and at most 1000 km/h, got {w['speed'].value}")
        base = vehicle_preset(w["vehicle"].value, force_law=w["law"].value)
        road = HumpField(h=w["h"].value, S1=w["S1"].value, S2=w["S2"].value,
                         a=(w["a"].value or None))  # fmt: skip
        num = Numerics(steps_per_period=w["steps"].value, transient=w["transient"].value,
                       periods=w["periods"].value)  # fmt: skip
        return base, road, num

    src = {name: ColumnDataSource(data=d, name=name) for name, d in {
        "phase_source": {"x": [], "y": []}, "poincare_source": {"x": [], "y": []},
        "history_source": {"t": [], "y": []}, "psd_source": {"f": [], "p": []},
        "bif_source": {"x": [], "y": [], "c": []}, "lle_source": {"x": [], "y": []},
        "strip_source": {"x": [], "c": [], "w": []}, "mu_source": {"re": [], "im": []},
    }.items()}  # fmt: skip
    kw = dict(height=260, width=380, tools="pan,wheel_zoom,box_zoom,reset,save")
    f_phase = figure(title="phase portrait", **kw)
    f_phase.line("x", "y", source=src["phase_source"], line_width=0.8)
    f_poinc = figure(title="Poincaré map y(nT)", name="poincare", **kw)
    f_poinc.scatter("x", "y", source=src["poincare_source"], size=3, color="#d62728")
    f_hist = figure(title="time history (last 30 periods)", x_axis_label="t [s]", **kw)
    f_hist.line("t", "y", source=src["history_source"], line_width=0.8)
    f_psd = figure(title="power spectrum", x_axis_label="f [Hz]", y_axis_type="log", **kw)
    f_psd.line("f", "p", source=src["psd_source"])
    harm_spans = []
    f_bif = figure(title="bifurcation diagram: tap picks a speed, box-select refines",
                   x_axis_label="speed [km/h]", height=300, width=780, name="bifurcation",
                   tools="tap,box_select,pan,wheel_zoom,reset,save")  # fmt: skip
    f_bif.select_one(BoxSelectTool).dimensions = "width"
    f_bif.scatter("x", "y", source=src["bif_source"], size=1.5, color="c")
    f_strip = figure(height=70, width=780, x_range=f_bif.x_range, toolbar_location=None,
                     title="motion class")  # fmt: skip
    f_strip.rect("x", 0, "w", 1, source=src["strip_source"], color="c")
    f_strip.yaxis.visible = False
    f_lle = figure(height=150, width=780, x_range=f_bif.x_range, title="largest Lyapunov "
                   "exponent [1/s]", toolbar_location=None)  # fmt: skip
    f_lle.line("x", "y", source=src["lle_source"])
    f_lle.add_layout(Span(location=0, dimension="width", line_dash="dashed"))
    speed_span = Span(location=54.2, dimension="height", line_color="#d62728", line_width=1.5)
    f_bif.add_layout(speed_span)
    f_mu = figure(title="Floquet multipliers", height=260, width=260, match_aspect=True,
                  x_range=(-1.2, 1.2), y_range=(-1.2, 1.2), tools="save")  # fmt: skip
    th = np.linspace(0, 2 * np.pi, 200)
    f_mu.line(np.cos(th), np.sin(th), color="#7f7f7f")
    f_mu.scatter("re", "im", source=src["mu_source"], size=7, color="#9467bd")

    state = {"last": None, "history": [], "window": (30.0, 100.0, 141), "cancel": None}

    def show_error(exc):
        message.object = str(exc)
        message.visible = True

    def update_one(*_):
        try:
            veh, road, num = model()
        except ValueError as exc:
            show_error(exc)
            return
        message.visible = False
        import time

        t_start = time.perf_counter()
        try:
            d = C.one_speed(w["speed"].value, veh, road, num)
        except ValueError as exc:
            show_error(exc)
            return
        state["last"] = d
        with pn.io.hold():  # every view's change goes out in one message: one redraw
            _draw(d, veh, road, num, t_start)

    def _draw(d, veh, road, num, t_start):
        import time

        i = STATE_NAMES.index(w["var"].value)
        sec = d["section"]
        src["poincare_source"].data = {"x": sec[:, i], "y": sec[:, i + 1 if i % 2 == 0 else i - 1]}
        # the last 30 periods are drawn (the spectrum uses all of them)
        tail = slice(max(0, d["t"].size - 30 * 32), None)
        y = d["y"][tail]
        j = i + 1 if i % 2 == 0 else i - 1
        src["phase_source"].data = {"x": y[:, i], "y": y[:, j]}
        src["history_source"].data = {"t": d["t"][tail], "y": y[:, i]}
        f, p = d["spectra"].get(w["var"].value, (np.array([]), np.array([])))
        good = (p > 0) & (f <= 12 * d["f0"])
        src["psd_source"].data = {"f": f[good], "p": p[good]}
        for s in harm_spans:
            s.visible = False
        for k, fh in enumerate(d["harmonics"][:6]):
            if k >= len(harm_spans):
                harm_spans.append(Span(dimension="height", line_dash="dotted",
                                       line_color="#ff7f0e"))  # fmt: skip
                f_psd.add_layout(harm_spans[-1])
            harm_spans[k].location = float(fh)
            harm_spans[k].visible = True
        f_poinc.xaxis.axis_label = STATE_NAMES[i]
        f_poinc.yaxis.axis_label = STATE_NAMES[j]
        speed_span.location = float(w["speed"].value)
        status.object = (f"**{d['speed_kmh']:g} km/h**: {d['class']}, LLE {d['lle']:.3f} 1/s, "
                         f"excitation {d['f0']:.2f} Hz, status {d['status']}")  # fmt: skip
        mu = C.multipliers(w["speed"].value, veh, road, num)
        src["mu_source"].data = ({"re": mu["re"], "im": mu["im"]} if mu else {"re": [], "im": []})
        m = d["comfort"]
        status.object += f" (computed in {1e3 * (time.perf_counter() - t_start):.0f} ms)"
        if m.get("status") == "ok":
            comfort_pane.object = (
                f"a_w seat {m['a_w_seat']:.3f} m/s², VDV {m['vdv_seat']:.3f}, a_v {m['a_v_total']:.3f}"
                f" ({', '.join(m['comfort'])}); tyre load peak {max(m['tyre_load_peak']):.2f}, "
                f"lift-off {100 * max(m['lift_off_fraction']):.1f} %")  # fmt: skip
        else:
            comfort_pane.object = "diverged: no comfort figures"

    for name in ("speed", "h", "S1", "S2", "a", "law", "vehicle", "transient", "periods",
                 "steps", "var"):  # fmt: skip
        w[name].param.watch(update_one, "value")

    progress = pn.indicators.Progress(name="progress", value=0, max=100, width=200,
                                      visible=False)  # fmt: skip
    compute = pn.widgets.Button(name="compute window", button_type="primary", width=130)
    cancel = pn.widgets.Button(name="cancel", width=80, disabled=True)
    back = pn.widgets.Button(name="back", width=70)
    reset = pn.widgets.Button(name="reset", width=70)
    lo = pn.widgets.FloatInput(name="from [km/h]", value=30.0, width=100)
    hi = pn.widgets.FloatInput(name="to [km/h]", value=100.0, width=100)
    npts = pn.widgets.IntInput(name="speeds", value=141, width=90)
    doc = pn.state.curdoc

    def run_window(a, b, n, remember=True):
        try:
            veh, road, num = model()
        except ValueError as exc:
            show_error(exc)
            return
        if not (0 < a < b <= 1000 and 2 <= n <= 5000):
            show_error(f"a window needs 0 < from < to <= 1000 km/h and 2 to 5000 speeds, got "
                       f"{a}..{b}, {n}")  # fmt: skip
            return
        if remember and state["window"] != (a, b, n):
            state["history"].append(state["window"])
        state["window"] = (a, b, n)
        flag = threading.Event()
        state["cancel"] = flag
        compute.disabled, cancel.disabled, progress.visible = True, False, True
        var = STATE_NAMES.index(w["var"].value)

        def report(done, total):
            if flag.is_set():
                raise KeyboardInterrupt
            doc.add_next_tick_callback(lambda: setattr(progress, "value", int(100 * done / total)))

        def work():
            try:
                res = C.window(a, b, n, veh, road, num, progress=report, var=var)
            except KeyboardInterrupt:
                res = None
            except ValueError as exc:
                text = str(exc)
                doc.add_next_tick_callback(lambda: show_error(text))
                res = None

            def done():
                compute.disabled, cancel.disabled, progress.visible = False, True, False
                if res is None:
                    return
                src["bif_source"].data = {"x": res["x"], "y": res["y"],
                                          "c": [_color(c) for c in np.repeat(res["classes"],
                                                res["y"].size // res["kmh"].size)]}  # fmt: skip
                width = (b - a) / max(n - 1, 1)
                src["strip_source"].data = {"x": res["kmh"], "w": [width] * n,
                                            "c": [_color(c) for c in res["classes"]]}  # fmt: skip
                src["lle_source"].data = {"x": res["kmh"], "y": res["lle"]}
                lo.value, hi.value, npts.value = a, b, n
                f_bif.x_range.start, f_bif.x_range.end = a, b

            doc.add_next_tick_callback(done)

        threading.Thread(target=work, daemon=True).start()

    compute.on_click(lambda _: run_window(lo.value, hi.value, npts.value))
    cancel.on_click(lambda _: state["cancel"] and state["cancel"].set())

    def go_back(_):
        if state["history"]:
            a, b, n = state["history"].pop()
            run_window(a, b, n, remember=False)

    back.on_click(go_back)
    reset.on_click(lambda _: (state["history"].clear(), run_window(30.0, 100.0, 141, False)))

    def on_tap(event):
        if event.x is not None:
            w["speed"].value = round(float(event.x), 2)
            picked.object = f"picked speed: {w['speed'].value:g} km/h"

    def on_select(event):
        g = event.geometry
        if event.final and g.get("type") == "rect":
            a, b = sorted((float(g["x0"]), float(g["x1"])))
            if b - a > 1e-6:
                run_window(a, b, npts.value)

    f_bif.on_event(Tap, on_tap)
    f_bif.on_event(SelectionGeometry, on_select)

    def toml_file():
        veh, road, num = model()
        return io.BytesIO(C.config_toml(veh, road, num).encode())

    def section_csv():
        d = state["last"]
        buf = io.StringIO()
        buf.write(",".join(STATE_NAMES) + "\n")
        if d is not None:
            np.savetxt(buf, d["section"], delimiter=",", fmt="%.17g")
        return io.BytesIO(buf.getvalue().encode())

    def window_csv():
        data = src["lle_source"].data
        buf = io.StringIO("")
        buf.write("speed_kmh,lle\n")
        for x, y in zip(data["x"], data["y"], strict=False):
            buf.write(f"{x!r},{y!r}\n")
        return io.BytesIO(buf.getvalue().encode())

    downloads = pn.Row(
        pn.widgets.FileDownload(callback=toml_file, filename="ridechaos.toml",
                                label="configuration (TOML)", width=170),
        pn.widgets.FileDownload(callback=section_csv, filename="section.csv",
                                label="section (CSV)", width=130),
        pn.widgets.FileDownload(callback=window_csv, filename="window.csv",
                                label="window (CSV)", width=130),
    )  # fmt: skip
    controls = pn.Column("### ridechaos explorer", w["speed"], slider,
                         *[v for k, v in w.items() if k != "speed"], message, width=170)
    page = pn.Row(controls, pn.Column(
        status, comfort_pane, pn.Row(f_phase, f_poinc, f_mu), pn.Row(f_hist, f_psd),
        pn.Row(lo, hi, npts, compute, cancel, back, reset, progress), picked, f_bif, f_strip,
        f_lle, downloads))  # fmt: skip
    update_one()
    run_window(30.0, 100.0, 141, remember=False)
    return page


def serve(port: int, host: str = "127.0.0.1", show: bool = True, initial: dict | None = None):
    """Start the server (blocking); prints nothing itself (the command does)."""
    import panel as pn

    return pn.serve({"/": lambda: build_app(initial)}, port=port, address=host, show=show, title="ridechaos",
                    websocket_origin=[f"{host}:{port}", f"localhost:{port}"], threaded=False,
                    start=True, verbose=False)  # fmt: skip
