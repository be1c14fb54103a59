"""tunesim-dashboard in a real browser: the real daemon process, the real dashboard process,
Debian's chromium driven by Playwright. The screenshot lands in <build>/test-artifacts/dashboard.png."""

from __future__ import annotations

import json
import subprocess
import os
import time
import urllib.error
import urllib.request

import pytest

import _client_daemon as support
from _dashboard_support import CHROMIUM, Dashboard, launch_chromium, wait_ready

playwright_sync = pytest.importorskip("playwright.sync_api")
if not os.path.exists(CHROMIUM):
    pytest.skip(f"{CHROMIUM} not installed (scripts/deps.sh installs Debian's chromium)", allow_module_level=True)

DAMPING = "suspension.damping_factor"


def call(fn, *args, **kw):
    """The Client's request, again while a loaded host's daemon answers "server busy"."""
    from tunesim.dashboard.bridge import retry_busy

    return retry_busy(lambda: fn(*args, **kw))
WAIT_MS = 120000  # generous: ./test.sh runs this beside the C++ build and tests on two cores


@pytest.fixture(scope="module")
def daemon(tmp_path_factory):
    d = support.Daemon(tmp_path_factory.mktemp("dash-daemon"), f"dash-{os.getpid()}", support.session_port() + 11)
    try:
        wait_ready(d)
        yield d
    finally:
        d.stop()


@pytest.fixture(scope="module")
def client(daemon):
    with daemon.client(timeout_s=30) as c:
        yield c


@pytest.fixture(scope="module")
def dashboard(daemon, tmp_path_factory):
    # With the tuning plot: the report card shows tunesim-tune --plot of the tuning in force.
    d = Dashboard(daemon, tmp_path_factory.mktemp("dash"), ("--tune-tool", str(support.BIN / "tunesim-tune")))
    yield d
    d.stop()


@pytest.fixture(scope="module")
def page(dashboard):
    with playwright_sync.sync_playwright() as p:
        browser = launch_chromium(p)
        pg = browser.new_page(viewport={"width": 1700, "height": 1000})
        pg.set_default_timeout(WAIT_MS)
        console: list[str] = []
        pg.on("console", lambda m: console.append(m.text))
        pg.on("pageerror", lambda e: console.append(f"page error: {e}"))
        pg.goto(dashboard.url)
        try:
            pg.wait_for_function("window.dash && window.dash.tick >= 0")
        except playwright_sync.TimeoutError:
            raise AssertionError("the page shows no STATE; console:\n" + "\n".join(console)
                                 + "\ndashboard log:\n" + dashboard.log_text()[-3000:]) from None
        yield pg
        browser.close()


def http_status(url: str, headers: dict | None = None) -> int:
    try:
        with urllib.request.urlopen(urllib.request.Request(url, headers=headers or {}), timeout=30) as r:
            return r.status
    except urllib.error.HTTPError as e:
        return e.code


def test_refuses_without_token(dashboard):
    base = dashboard.base
    assert http_status(base + "/") == 403
    assert http_status(base + "/?token=" + "0" * len(dashboard.token)) == 403
    assert http_status(base + "/api/config") == 403
    assert http_status(base + "/api/config", {"Cookie": "tunesim_dashboard_token=nope"}) == 403
    assert http_status(base + f"/api/config?token={dashboard.token}") == 200
    with playwright_sync.sync_playwright() as p:
        browser = launch_chromium(p)
        pg = browser.new_page()
        r = pg.goto(base + "/")
        assert r.status == 403
        assert "token" in pg.content()
        browser.close()


def test_page_loads_with_token_and_lists_every_parameter(page, dashboard):
    import tunesim

    assert page.url == dashboard.base + "/"  # the token left the address bar for a cookie
    params = tunesim.parameters()
    rows = page.locator(".param").count()
    assert rows == len(params)
    row = page.locator(f'.param[data-key="{DAMPING}"]')
    p = tunesim.parameter(DAMPING)
    assert p["range"] in row.inner_text()
    assert float(row.locator('input[type=number]').input_value()) == pytest.approx(p["default"])


def test_pause_stops_the_tick_and_step_advances_exactly(page, client):
    page.click("#pause")
    page.wait_for_function("window.dash.summary && window.dash.summary.paused")
    before = call(client.status)["tick"]
    time.sleep(0.5)
    assert call(client.status)["tick"] == before
    page.fill("#stepcount", "100")
    page.click("#step")
    page.wait_for_function(f"document.getElementById('controlmsg').textContent.includes('→ {before + 100}')")
    assert call(client.status)["tick"] == before + 100
    page.wait_for_function(f"window.dash.tick === {before + 100}")
    assert page.inner_text("#tick") == str(before + 100)


def test_speed_plot_advances(page, client):
    call(client.send_input, throttle=0.6)
    page.click("#play")
    js = "window.dash.charts.speed.data[0].length ? window.dash.charts.speed.data[0].slice(-1)[0] : -1"
    t0 = page.evaluate(js)
    page.wait_for_function(f"({js}) > {t0} + 0.5")  # half a second more of sim time on the plot
    page.wait_for_function("window.dash.charts.speed.data[1].slice(-1)[0] > 1")  # km/h: the car moves
    page.click("#pause")
    call(client.send_input, throttle=0.0)


def compression_after_reset(page, client, ticks: int = 400):
    """Front-left compression plotted over the ``ticks`` after a car reset and full throttle
    (paused, stepped from the page). The car starts at rest at its sit height, so it is the
    squat under acceleration that moves the suspension: the rear axle loads, the front unloads
    (compression falls from its idle 0.4); how far and how fast is set by the damping."""
    page.click("#pause")
    page.wait_for_function("window.dash.summary.paused")
    call(client.reset_car)
    call(client.send_input, throttle=1.0)  # sent after the reset, so it stands from the same tick on
    start = call(client.status)["tick"]
    page.fill("#stepcount", str(ticks))
    page.click("#step")
    page.wait_for_function(f"window.dash.tick === {start + ticks}")
    call(client.send_input, throttle=0.0)
    # The plotted column itself (what the chart draws), the rows after the reset's tick.
    return page.evaluate(f"""(() => {{
        const d = window.dash.data, out = [];
        for (let i = 0; i < d.ticks.length; i++) if (d.ticks[i] > {start}) out.push(d.cols.compression_0[i]);
        return out; }})()""")


def test_damping_slider_retunes_and_changes_the_suspension_response(page, client):
    rev0 = call(client.tune_get)["revision"]
    soft = compression_after_reset(page, client)
    slider = page.locator(f'input[type=range][data-key="{DAMPING}"]')
    slider.focus()
    page.keyboard.press("Home")  # the slider to its minimum, 0: an undamped suspension
    page.wait_for_function(f"Number(document.getElementById('revision').textContent) > {rev0}")
    t = call(client.tune_get)
    assert t["revision"] > rev0
    assert "\ndamping_factor = 0\n" in t["designer_toml"]
    undamped = compression_after_reset(page, client)
    n = min(len(soft), len(undamped))
    assert n >= 20
    # Damping slows the front's rise out of its idle compression: without it the front extends
    # further within the same 0.4 s (measured: 0.21 vs 0.06 at the end), so the traces part.
    diff = max(abs(a - b) for a, b in zip(soft[:n], undamped[:n]))
    assert diff > 0.05, (soft[:n], undamped[:n])
    assert undamped[n - 1] < soft[n - 1]


def test_out_of_range_value_shows_the_range_and_changes_nothing(page, client):
    before = call(client.tune_get)
    box = page.locator(f'.param[data-key="{DAMPING}"] input[type=number]')
    box.fill("1.5")
    box.press("Enter")
    err = page.locator(f'.err[data-key="{DAMPING}"]')
    err.wait_for()
    page.wait_for_function(f"""document.querySelector('.err[data-key="{DAMPING}"]').textContent.includes('[0, 1]')""")
    assert "1.5" in err.inner_text()
    after = call(client.tune_get)
    assert after["revision"] == before["revision"]
    assert after["designer_toml"] == before["designer_toml"]


def test_frame_image_updates(page, client):
    page.click("#play")
    page.wait_for_function("window.dash.frames >= 1")
    first = page.evaluate("window.dash.frameTick")
    page.wait_for_function(f"window.dash.frames >= 2 && window.dash.frameTick > {first}")
    size = page.evaluate("[document.getElementById('frame').naturalWidth, document.getElementById('frame').naturalHeight]")
    assert size == [640, 360]


def test_screenshot_artifact(page, build_dir, client):
    call(client.send_input, throttle=0.4)
    page.click("#play")
    page.wait_for_function("window.dash.frames >= 3")
    time.sleep(1.0)
    out = build_dir / "test-artifacts" / "dashboard.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(out), full_page=True)
    assert out.stat().st_size > 10000
    page.click("#pause")
    call(client.send_input, throttle=0.0)


def fetch(dashboard, path: str) -> bytes:
    req = urllib.request.Request(dashboard.base + path, headers={"Cookie": f"tunesim_dashboard_token={dashboard.token}"})
    with urllib.request.urlopen(req, timeout=120) as r:
        return r.read()


def test_tuning_report_shows_the_plot_of_the_tuning_in_force(page, dashboard, client, tmp_path):
    t = call(client.tune_get)
    page.wait_for_function(f"""(() => {{ const i = document.getElementById('tuneplot');
        return !i.hidden && i.src.endsWith('rev={t["revision"]}') && i.complete && i.naturalWidth > 0; }})()""")
    width, height = page.evaluate("[document.getElementById('tuneplot').naturalWidth, "
                                  "document.getElementById('tuneplot').naturalHeight]")
    served = fetch(dashboard, "/api/tuning/plot.png")
    assert served[:8] == b"\x89PNG\r\n\x1a\n"
    # One plot, one implementation: the page shows what tunesim-tune --plot draws for the tuning
    # the daemon reports (gnuplot's PNG of the same input and title is the same bytes).
    from tunesim.dashboard.tune_plot import PLOT_FILE_NAME

    (tmp_path / PLOT_FILE_NAME).write_text(t["designer_toml"])
    subprocess.run([str(support.BIN / "tunesim-tune"), PLOT_FILE_NAME, "--plot", "p.png"], cwd=tmp_path,
                   check=True, capture_output=True, timeout=120)
    direct = (tmp_path / "p.png").read_bytes()
    assert served == direct
    png_w, png_h = int.from_bytes(direct[16:20], "big"), int.from_bytes(direct[20:24], "big")
    assert (width, height) == (png_w, png_h)
    assert width >= 600 and height >= 300


def test_timeline_scrubs_reverts_and_replays(page, client):
    page.click("#pause")
    page.wait_for_function("window.dash.summary.paused")
    call(client.send_input, throttle=0.5)
    call(client.step, 1500)  # recorded history to scrub through
    hist = call(client.history)
    assert hist["mode"] == "recording" and hist["snapshot_interval_ticks"] > 0
    first, last, every = hist["first_tick"], hist["last_tick"], hist["snapshot_interval_ticks"]
    page.click("#refreshhist")
    page.wait_for_function(f"Number(document.getElementById('scrub').max) === {last}")
    assert int(page.get_attribute("#scrub", "min")) == first
    # Snapshot marks: each at a snapshot tick inside the recording, placed in proportion.
    marks = page.evaluate("[...document.querySelectorAll('#snapticks span')].map(m => [m.title, m.style.left])")
    assert 1 <= len(marks) <= 201
    for title, left in marks:
        tick = int(title.rsplit(" ", 1)[1])
        assert first <= tick <= last and tick % every == 0
        assert float(left.rstrip("%")) == pytest.approx(100 * (tick - first) / (last - first), abs=1e-3)  # CSS keeps 6 digits
    # Scrub to a tick between two snapshots and revert there: the daemon re-simulates to it.
    target = last - 437
    page.evaluate(f"""(() => {{ const s = document.getElementById('scrub'); s.value = {target};
        s.dispatchEvent(new Event('input')); }})()""")
    assert page.inner_text("#scrubtick") == str(target)
    page.click("#revert")
    page.wait_for_function(f"window.dash.tick === {target}")  # STATE is published while paused
    assert call(client.status)["tick"] == target
    page.wait_for_function(f"document.getElementById('scrub').value === '{target}'")
    # Replay from there: the header says so and the tick runs on through the recorded inputs.
    page.click("#replay")
    page.wait_for_function("document.getElementById('replaymode').textContent === 'REPLAYING'")
    page.wait_for_function(f"window.dash.tick > {target + 200}")
    assert "DESYNC" not in page.inner_text("#desync") or page.locator("#desync").is_hidden()
    call(client.takeover)
    page.click("#pause")
    page.wait_for_function("document.getElementById('replaymode').textContent !== 'REPLAYING'")
    call(client.send_input, throttle=0.0)
