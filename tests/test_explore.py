"""``ridechaos explore`` in a real browser: Debian's chromium driven headless by Playwright.

Skipped when Panel, Playwright or a chromium binary is missing (``.ci/run`` installs them).
The test starts the server on a free port, loads the page, types a speed, checks the Poincaré
map's data against ``ridechaos simulate --json``, taps the bifurcation diagram, submits an
invalid value and reads the message, and saves a screenshot (to ``docs/figures/explore.png``
when ``RIDECHAOS_SCREENSHOT_DOCS=1``).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("panel")
sync_api = pytest.importorskip("playwright.sync_api")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium binary (apt-get install "
                                "chromium)")  # fmt: skip

ROOT = Path(__file__).resolve().parents[1]
SRC = "(n) => Array.from(Bokeh.documents[0].get_model_by_name(n).data.x)"
# the Poincaré map draws offsets from a round number; its source keeps the section's values
VALUES = "(c) => Array.from(Bokeh.documents[0].get_model_by_name('poincare_source').data[c])"
READY = ("() => window.Bokeh && Bokeh.documents.length > 0 && "
         "Bokeh.documents[0].get_model_by_name('poincare_source') && "
         "Bokeh.documents[0].get_model_by_name('poincare_source').data.x.length > 0")  # fmt: skip


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server():
    port = _port()
    proc = subprocess.Popen([sys.executable, "-m", "ridechaos", "explore", "--port", str(port),
                             "--no-browser"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)  # fmt: skip
    line = proc.stdout.readline()
    assert f"http://127.0.0.1:{port}/" in line, line
    url = f"http://127.0.0.1:{port}/"
    deadline = time.time() + 120
    while time.time() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                break
        except OSError:
            time.sleep(0.3)
    yield url
    proc.terminate()
    proc.wait(timeout=30)


def _simulate_section(speed: float) -> dict:
    res = subprocess.run([sys.executable, "-m", "ridechaos", "simulate", "--speed", str(speed),
                          "--json", "--no-files"], capture_output=True, text=True, check=True)
    return json.loads(res.stdout)["section"]


@pytest.mark.slow
def test_explorer_in_a_browser(server, tmp_path):
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1300, "height": 1350})
        page.goto(server)
        page.wait_for_function(READY, timeout=180_000)
        # the bifurcation window arrives
        page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('bif_source')"
                               ".data.x.length > 0", timeout=180_000)  # fmt: skip
        before = page.evaluate(SRC, "poincare_source")

        # move the speed: type 61.5 km/h into the speed box; the browser's own clock times the
        # key press to the new data's arrival (Playwright's round trips would add their own)
        page.evaluate("() => { window.__t = []; Bokeh.documents[0].get_model_by_name("
                      "'poincare_source').change.connect(() => window.__t.push("
                      "performance.now())); }")  # fmt: skip
        speed = page.locator("input").first
        speed.fill("61.5")
        t_press = page.evaluate("() => performance.now()")
        speed.press("Enter")
        page.wait_for_function("(b) => { const x = Bokeh.documents[0].get_model_by_name("
                               "'poincare_source').data.x; return x.length > 0 && x[0] !== b; }",
                               arg=before[0], timeout=60_000)  # fmt: skip
        redraw = (page.evaluate("() => window.__t[window.__t.length - 1]") - t_press) / 1e3
        page.get_by_text("61.5 km/h").first.wait_for(timeout=30_000)
        server_ms = page.get_by_text("computed in").first.inner_text().split("computed in")[1]
        x = np.array(page.evaluate(VALUES, "x_value"))
        y = np.array(page.evaluate(VALUES, "y_value"))
        want = _simulate_section(61.5)
        np.testing.assert_allclose(x, want["x_b"], rtol=1e-12, atol=0)
        np.testing.assert_allclose(y, want["dx_b"], rtol=1e-12, atol=0)

        # the diagram is the 780 x 300 figure (canvases are found through Bokeh's shadow DOM)
        boxes = [c.bounding_box() for c in page.locator("canvas").all()]
        box = next(b for b in boxes if b and abs(b["width"] - 780) < 40
                   and abs(b["height"] - 300) < 40)  # fmt: skip
        page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
        page.get_by_text("picked speed:").wait_for(timeout=60_000)
        text = page.get_by_text("picked speed:").inner_text()
        picked = float(text.split(":")[1].split("km/h")[0])
        assert 30.0 < picked < 100.0
        assert float(speed.input_value()) == pytest.approx(picked)

        # an invalid value is refused in the page with the command line's message
        height = page.locator("input").nth(1)
        height.fill("-0.01")
        height.press("Enter")
        msg = page.get_by_text("hump height h must be a finite number >= 0 m")
        msg.wait_for(timeout=60_000)

        shot = tmp_path / "explore.png"
        if os.environ.get("RIDECHAOS_SCREENSHOT_DOCS") == "1":
            height.fill("0.015")
            height.press("Enter")
            page.wait_for_timeout(3000)
            shot = ROOT / "docs" / "figures" / "explore.png"
        page.screenshot(path=str(shot), full_page=True)
        assert shot.stat().st_size > 50_000
        browser.close()
    print(f"key press to the new Poincaré data in the page: {redraw * 1e3:.0f} ms; "
          f"server: {server_ms}")


@pytest.mark.slow
def test_server_survives_a_client_that_leaves_mid_computation(server):
    """Start a bifurcation window, close the page while it computes, then a new page loads and
    works."""
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1300, "height": 1350})
        page.goto(server)
        page.wait_for_function(READY, timeout=180_000)
        page.get_by_role("button", name="compute window").click()
        page.wait_for_timeout(300)
        page.close()
        again = browser.new_page(viewport={"width": 1300, "height": 1350})
        again.goto(server)
        again.wait_for_function(READY, timeout=180_000)
        assert len(again.evaluate(SRC, "poincare_source")) == 300
        browser.close()


LABELS = ("(n) => { const f = Bokeh.documents[0].get_model_by_name(n); "
          "return [...f.below, ...f.left].map(a => a.axis_label); }")  # fmt: skip
FIGURE_LABELS = {
    "phase": ["x_b [m]", "dx_b [m/s]"], "history": ["t [s]", "x_b [m]"],
    "spectrum": ["f [Hz]", "PSD of x_b [m²/Hz]"], "floquet": ["Re μ", "Im μ"],
    "bifurcation": ["speed [km/h]", "x_b(nT) [m]"], "lle": ["speed [km/h]", "LLE [1/s]"],
}  # fmt: skip


def _download(page, label: str, path: Path) -> str:
    with page.expect_download() as info:
        page.get_by_role("button", name=label).click()
    info.value.save_as(str(path))
    return path.read_text()


def _start(args, port):
    proc = subprocess.Popen([sys.executable, "-m", "ridechaos", "explore", "--port", str(port),
                             "--no-browser", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    assert f"http://127.0.0.1:{port}/" in proc.stdout.readline()
    return proc


@pytest.mark.slow
def test_labels_legend_errors_downloads_and_a_clean_stop(server, tmp_path):
    """Every axis has its label and unit, the Poincaré map of a period-1 orbit is one point
    with its spread stated, the class strip has a legend and hover, an error sits under its
    field until fixed, the downloads are plain numbers with the configuration in their
    header, the TOML opens the same view with ``--config``, and SIGTERM stops that server
    promptly while a window computes."""
    from ridechaos.cli._explore import _initial

    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1300, "height": 1500})
        page.goto(server)
        page.wait_for_function(READY, timeout=180_000)
        page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('bif_source')"
                               ".data.x.length > 0", timeout=180_000)  # fmt: skip
        for name, want in FIGURE_LABELS.items():
            assert page.evaluate(LABELS, name) == want, name
        # 54.2 km/h is a period-1 orbit: an offset axis, and one point
        px, py = page.evaluate(LABELS, "poincare")
        assert px.startswith("x_b − 0.0053") and px.endswith("[m]") and py.endswith("[m/s]")
        note = page.get_by_text("Poincaré map: spread").inner_text()
        assert "spread x_b" in note and " m," in note and "one point" in note
        legend = page.locator(".rc-legend").inner_text()
        for cls in ("period-1", "period-n", "quasi-periodic", "chaotic", "transient",
                    "undetermined", "diverged"):  # fmt: skip
            assert cls in legend
        comfort = page.get_by_text("ride (ISO 2631-1)").inner_text()
        assert "m/s²" in comfort and "m/s^1.75" in comfort and "× static" in comfort
        # hovering over the class strip names speed, class and exponent
        boxes = [c.bounding_box() for c in page.locator("canvas").all()]
        strip = next(b for b in boxes if b and abs(b["width"] - 780) < 40
                     and abs(b["height"] - 80) < 20)  # fmt: skip
        page.mouse.move(strip["x"] + 400, strip["y"] + strip["height"] - 30)
        page.get_by_text(re.compile(r"^\d+\.\d{3} km/h$")).first.wait_for(timeout=10_000)
        page.get_by_text(re.compile(r"^-?\d+\.\d{3} 1/s$")).first.wait_for(timeout=10_000)

        # errors under their field, gone once the value is fixed
        for label, bad, want, good in (
                ("speed [km/h]", "abc", "speed: 'abc' is not a number", "54.2"),
                ("speed [km/h]", "1e9", "speed must be > 0 and at most 1000 km/h", "54.2"),
                ("hump height h [m]", "-0.01", "hump height h must be a finite number >= 0 m",
                 "0.015"),
                ("steps per period", "0", "steps per period must be a whole number >= 8",
                 "256")):  # fmt: skip
            box = page.get_by_label(label)
            box.fill(bad)
            box.press("Enter")
            msg = page.get_by_text(want)
            msg.wait_for(timeout=60_000)
            below = msg.bounding_box()["y"] - (box.bounding_box()["y"] + box.bounding_box()["height"])
            assert 0 <= below < 30, (label, below)
            box.fill(good)
            box.press("Enter")
            msg.wait_for(state="hidden", timeout=60_000)
        page.get_by_text("54.2 km/h").first.wait_for(timeout=60_000)

        # downloads: plain numbers, the configuration in the header, the class column
        window = _download(page, "window (CSV)", tmp_path / "window.csv")
        section = _download(page, "section (CSV)", tmp_path / "section.csv")
        conf = _download(page, "configuration (TOML)", tmp_path / "view.toml")
        for text in (window, section):
            assert "np." not in text and "float64" not in text
            head = [line for line in text.splitlines() if line.startswith("#")]
            for key in ("# speed = 54.2", "# [road]", "# h = 0.015", "# [vehicle]",
                        "# steps_per_period = 256", "# from = 30.0", "# to = 100.0"):  # fmt: skip
                assert key in head, (key, head)
        rows = [r for r in window.splitlines() if not r.startswith("#")]
        assert rows[0] == "speed_kmh,motion_class,lle_per_s" and len(rows) == 142
        kmh, cls, lle = rows[1].split(",")
        assert float(kmh) == 30.0 and cls in legend and np.isfinite(float(lle))
        rows = [r for r in section.splitlines() if not r.startswith("#")]
        assert rows[0].startswith("n,x_b,dx_b") and rows[0].endswith(",motion_class")
        assert len(rows) == 301 and all(r.endswith(",period-1") for r in rows[1:])
        assert "# speed_kmh = 54.2" in section and "# motion_class = period-1" in section
        init = _initial(str(tmp_path / "view.toml"))
        assert (init["speed"], init["from"], init["to"], init["speeds"]) == (54.2, 30.0, 100.0, 141)
        assert "ridechaos explore --config FILE" in conf

        # the TOML opens the same view; SIGTERM stops that server while a window computes
        (tmp_path / "view.toml").write_text(conf.replace("speed = 54.2", "speed = 61.5")
                                            .replace("to = 100.0", "to = 60.0"))  # fmt: skip
        port = _port()
        proc = _start(["--config", str(tmp_path / "view.toml")], port)
        try:
            again = browser.new_page(viewport={"width": 1300, "height": 1500})
            again.goto(f"http://127.0.0.1:{port}/")
            again.wait_for_function(READY, timeout=180_000)
            assert again.get_by_label("speed [km/h]").input_value() == "61.5"
            assert again.get_by_label("to [km/h]").input_value() == "60.0"
            again.get_by_text("61.5 km/h").first.wait_for(timeout=60_000)
            again.wait_for_function("() => Bokeh.documents[0].get_model_by_name('bif_source')"
                                    ".data.x.length > 0", timeout=180_000)  # fmt: skip
            again.get_by_label("speeds").fill("701")
            again.get_by_role("button", name="compute window").click()
            again.get_by_text("computing 30–60 km/h, 701 speeds").first.wait_for(timeout=30_000)
            t0 = time.perf_counter()
            proc.terminate()
            rc = proc.wait(timeout=10)
            stop_s = time.perf_counter() - t0
        finally:
            if proc.poll() is None:
                proc.kill()
        browser.close()
    assert rc in (0, 143, -15) and stop_s < 3.0, (rc, stop_s)
    assert rc == 0 and "stopped" in proc.stderr.read()
