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
        x = np.array(page.evaluate(SRC, "poincare_source"))
        y = np.array(page.evaluate("() => Array.from(Bokeh.documents[0].get_model_by_name("
                                   "'poincare_source').data.y)"))  # fmt: skip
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
