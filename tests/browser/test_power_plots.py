"""Light and power in the dashboard (issue 16): grey shadow bands behind the histories at the eclipses' exact
edges, and the Power figure (arrays, thrusters, state of charge) equal to the result's power block."""

from __future__ import annotations

import json

import httpx
import pytest

from tests.browser.helpers import canvas_is_drawn, trace_data
from tests.dashboard.viser_file import created, decode


def _open_job(editor, server, spec):
    job = httpx.post(f"{server}/api/jobs", json=spec, timeout=30).json()
    pg = editor.page
    for _ in range(240):
        if httpx.get(f"{server}/api/jobs/{job['id']}", timeout=10).json()["status"] in ("succeeded", "failed"):
            break
        pg.wait_for_timeout(500)
    pg.goto(f"{server}/?open=1#job={job['id']}")
    pg.wait_for_function(f"document.querySelector('#result-id')?.title === '{job['id']}'", timeout=60_000)
    pg.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=120_000)
    return pg, httpx.get(f"{server}/api/jobs/{job['id']}/result", timeout=60).json()


def test_shadow_bands_and_the_power_figure(editor, server):
    presets = json.loads(httpx.get(f"{server}/api/presets", timeout=10).text)
    spec = next(p["spec"] for p in presets if p["name"] == "power-noon-midnight-battery-nasa-457m")
    spec["duration_days"] = 0.2
    pg, r = _open_job(editor, server, spec)
    for plot in ("plot-elements", "plot-power"):
        pg.locator(f"#{plot}").scroll_into_view_if_needed()
        pg.wait_for_function(f"document.getElementById('{plot}')?.data?.length > 0", timeout=60_000)
    ecl = r["lighting"]["eclipses"]
    assert ecl
    scale = 1 / 3600.0                                   # a 0.2-day run is drawn in hours
    bands = pg.evaluate("() => document.getElementById('plot-elements').data.filter(t => t.name === 'shadow')"
                        ".map(t => ({x: t.x, z: t.z[0], xaxis: t.xaxis}))")
    assert len(bands) == 6                               # one per element panel
    edges = [x for e in ecl for x in (e["entry_s"], e["exit_s"] if e["exit_s"] is not None else r["t_s"][-1])]
    assert bands[0]["x"] == pytest.approx([x * scale for x in edges], rel=1e-12)
    assert bands[0]["z"] == [1 if k % 2 == 0 else None for k in range(2 * len(ecl) - 1)]   # dark, gap, dark …
    p = r["power"]
    soc = trace_data(pg, "plot-power", "battery state of charge")
    assert soc["y"] == pytest.approx(p["soc"], rel=1e-12) and soc["x"] == pytest.approx([t * scale for t in p["t_s"]])
    used = trace_data(pg, "plot-power", "used by the thrusters")
    assert used["y"] == pytest.approx([w / 1000 for w in p["thruster_power_used_W"]], rel=1e-12)
    arrays = trace_data(pg, "plot-power", "arrays (sun-tracking)")
    assert min(arrays["y"]) == 0.0 and max(arrays["y"]) > 70.0          # dark in the Moon's shadow, ≈80 kW lit
    note = pg.locator("#plot-power").locator("xpath=..").inner_text()
    assert "eclipse fraction" in note and "stored" in note
    f = r["feasibility"]
    for key in ("runnable_fraction", "thrust_floor_when_runnable_N"):
        assert float(pg.locator(f'#feasibility dd[data-key="{key}"]').get_attribute("data-value")) == f[key]
    pg.locator("#plot-power").screenshot(path="/tmp/orbitdeck_power.png")
    pg.locator("#plot-elements").screenshot(path="/tmp/orbitdeck_shadow_bands.png")
    # the 3-D view carries the Moon's shadow: its recording names the umbra and penumbra, the canvas draws
    pg.click("#tab-3d")
    frame_el = pg.wait_for_selector("iframe.viser-frame")
    raw = httpx.get(server + frame_el.get_attribute("data-scene-url"), timeout=60).content
    payload = decode(raw)
    assert created(payload, "/lighting/umbra") and created(payload, "/lighting/penumbra")
    frame_el.content_frame().wait_for_selector("canvas", timeout=60_000)
    pg.wait_for_timeout(3000)
    n_colors, covered = canvas_is_drawn(frame_el.screenshot(path="/tmp/orbitdeck_lighting_3d.png"))
    assert n_colors > 50 and covered > 0.02, (n_colors, covered)
    pg.click("#tab-results")
    assert not editor.errors
