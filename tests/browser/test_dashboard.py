"""The dashboard in a real browser against the real service (issue 6, tests).

The tests share one editor page and run in file order: load the editor, validation errors at
their fields (client-side and the service's 422), run a preset while the progress bar moves,
the plots and their values, the 3-D view, a share link opened in a fresh browser context and
forked, a formation result, a sweep overlaid in the compare view, cancel, keyboard use.
"""

from __future__ import annotations

import json
import math
from urllib.parse import urlparse

import httpx
import pytest

from tests.browser.conftest import VIEWPORT, Recorder, write_timings
from tests.browser.helpers import canvas_is_drawn, click_run, field, pick_preset, plot_info, wait_finished

PRESET = "thesis-fig-3.10-105d"  # 25x25, Earth and Sun; shortened to 50 days below
RUN_DAYS = 50
RUN_STEP_S = 600  # 7201 samples, plotted as 5000


def test_editor_is_generated_from_the_schema(editor, server):
    page = editor.page
    schema = httpx.get(f"{server}/api/schema").json()
    presets = httpx.get(f"{server}/api/presets").json()
    kinds = sorted(schema["discriminator"]["mapping"])
    assert sorted(page.eval_on_selector_all("#kind-select option", "os => os.map(o => o.value)")) == kinds
    assert page.locator("#preset-select option[value]:not([value=''])").count() == len(presets)
    pick_preset(page, PRESET)
    elements = schema["$defs"]["Elements"]["properties"]
    for name, prop in elements.items():
        f = field(page, f"initial.elements.{name}")
        assert f.count() == 1, name
        unit = prop["description"].split("[")[-1].rstrip("]")
        if unit != "-":
            assert f.locator(".unit").inner_text() == unit
        bound = prop.get("maximum", prop.get("exclusiveMaximum"))
        assert str(int(bound) if float(bound).is_integer() else bound) in f.locator(".field-hint").inner_text()
    preset = next(p for p in presets if p["name"] == PRESET)["spec"]
    assert page.input_value('input[name="initial.elements.a_km"]') == str(preset["initial"]["elements"]["a_km"])
    assert page.input_value('input[name="gravity.degree"]') == str(preset["gravity"]["degree"])
    assert page.is_checked('input[name="perturbations.sun"]') is preset["perturbations"]["sun"]
    editor.shot("01_editor_preset_loaded")
    assert not editor.errors


def test_out_of_range_value_is_shown_at_the_field_before_submit(editor):
    page = editor.page
    page.fill('input[name="initial.elements.a_km"]', "1000")
    requests = []
    page.on("request", lambda r: requests.append(r.url) if r.method == "POST" else None)
    page.click("#run-button")
    f = field(page, "initial.elements.a_km")
    assert "invalid" in f.get_attribute("class")
    assert "1737.4 < a ≤ 100000 km" in f.locator(".field-error").inner_text()
    assert page.get_attribute('input[name="initial.elements.a_km"]', "aria-invalid") == "true"
    assert page.evaluate("document.activeElement.name") == "initial.elements.a_km"
    assert requests == []  # nothing was submitted
    editor.shot("02_validation_error_client")


def test_service_422_is_shown_at_the_field_it_names(editor):
    page = editor.page
    page.fill('input[name="initial.elements.a_km"]', "1800")
    page.fill('input[name="initial.elements.e"]', "0.1")  # periapsis 1620 km: below the surface
    with page.expect_response(lambda r: r.url.endswith("/api/jobs") and r.request.method == "POST") as resp:
        page.click("#run-button")
    assert resp.value.status == 422
    group_error = page.locator('.group[data-path="initial.elements"] > .field-error')
    group_error.wait_for()
    assert "periapsis radius" in group_error.inner_text() and "1737.4" in group_error.inner_text()
    editor.shot("03_validation_error_service_group")
    # a rule only the service knows (the DE421 span), on a leaf field
    page.fill('input[name="initial.elements.e"]', "0.0013")
    page.fill('input[name="epoch"]', "2100-01-01T00:00:00Z")
    with page.expect_response(lambda r: r.url.endswith("/api/jobs") and r.request.method == "POST") as resp:
        page.click("#run-button")
    assert resp.value.status == 422
    epoch_error = field(page, "epoch").locator(".field-error")
    epoch_error.wait_for()
    assert "1900..2049" in epoch_error.inner_text()
    editor.shot("04_validation_error_service_field")


@pytest.fixture(scope="module")
def finished_run(editor, server, artifacts):
    """Runs the preset shortened to 50 days; returns the job id and the API's downsampled result."""
    page = editor.page
    pick_preset(page, PRESET)
    page.fill('input[name="duration_days"]', str(RUN_DAYS))
    page.fill('input[name="output_step_s"]', str(RUN_STEP_S))
    page.evaluate("window.orbitdeck.progressLog.length = 0")
    click_run(page)
    page.wait_for_function("() => { const p = +document.querySelector('#progress').dataset.progress; return p > 0.15 && p < 0.9; }", timeout=120_000)
    editor.shot("05_running_progress")
    status = wait_finished(page)
    log = page.evaluate("window.orbitdeck.progressLog")
    page.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    job_id = page.get_attribute("#result-id", "title")
    result = httpx.get(f"{server}/api/jobs/{job_id}/result", params={"max_points": 5000}, timeout=60).json()
    timings = page.evaluate("Object.fromEntries(window.orbitdeck.timings.map(t => [t.name, t.ms]))")
    write_timings(artifacts, {"editor_50d_result": {**timings, "samples_plotted": len(result["t_s"]), "days": RUN_DAYS}})
    return {"status": status, "log": log, "job_id": job_id, "result": result, "timings": timings}


def test_run_moves_the_progress_bar(finished_run):
    assert finished_run["status"] == "succeeded"
    values = [e["progress"] for e in finished_run["log"]]
    intermediate = [v for v in values if 0.0 < v < 1.0]
    assert len(set(intermediate)) >= 2, values  # it moved through several steps, not 0 -> 1
    assert values[-1] == 1.0
    running = [v for v, e in zip(values, finished_run["log"]) if e["status"] == "running"]
    assert running == sorted(running)


def test_element_histories_are_plotted_with_units(editor, finished_run):
    page = editor.page
    editor.shot("06_results")
    info = plot_info(page, "plot-elements")
    info["traces"] = [t for t in info["traces"] if t["name"] != "shadow"]   # the grey eclipse bands, drawn last
    assert len(info["traces"]) == 6  # six osculating elements, no mode bands for a propagate job
    assert [info["titles"][f"yaxis{k if k > 1 else ''}"] for k in range(1, 7)] == ["a [km]", "e [–]", "i [deg]", "Ω [deg]", "ω [deg]", "ν [deg]"]
    assert info["titles"]["xaxis5"] == "t [days]" and info["titles"]["xaxis6"] == "t [days]"
    assert all(t["n"] == 5000 for t in info["traces"])  # 7201 samples downsampled by the service
    result = finished_run["result"]
    ys = page.evaluate("document.getElementById('plot-elements').data.map(t => [t.y[0], t.y[t.y.length - 1]])")
    # osculating a at the epoch is the spec's a (elements -> state -> elements round trip)
    assert ys[0][0] == pytest.approx(1837.4, abs=1e-6)
    assert ys[0][1] == pytest.approx(result["elements"]["a_km"][-1], rel=1e-12)
    x_last = page.evaluate("(() => { const x = document.getElementById('plot-elements').data[0].x; return x[x.length - 1]; })()")
    assert x_last == pytest.approx(RUN_DAYS, rel=1e-9)
    peri = plot_info(page, "plot-periapsis")
    assert peri["titles"]["yaxis"] == "periapsis altitude [km]"
    alt_last = page.evaluate("(() => { const y = document.getElementById('plot-periapsis').data[0].y; return y[y.length - 1]; })()")
    assert alt_last == pytest.approx(result["periapsis_alt_km"][-1], rel=1e-12)
    summary = page.inner_text(".summary")
    assert f"{RUN_DAYS} days" in summary and "km" in summary
    assert finished_run["timings"]["firstPlotMs"] > 0  # measured and exposed; the number goes to timings.json
    assert not editor.errors


def test_3d_view_plays_the_scene_recording(editor, finished_run, server):
    page = editor.page
    page.click("#tab-3d")
    frame_el = page.wait_for_selector("iframe.viser-frame")
    scene_url = frame_el.get_attribute("data-scene-url")
    assert scene_url == f"/api/jobs/{finished_run['job_id']}/scene.viser"
    raw = httpx.get(server + scene_url, timeout=60).content
    assert len(raw) > 10_000
    frame = frame_el.content_frame()
    frame.wait_for_selector("canvas", timeout=60_000)
    page.wait_for_timeout(3000)  # the recording downloads, decodes and starts playing
    box = frame.evaluate("(() => { const cs = [...document.querySelectorAll('canvas')].map(c => [c.width, c.height]); return cs.sort((a, b) => b[0] * b[1] - a[0] * a[1])[0]; })()")
    assert box[0] > 400 and box[1] > 300
    n_colors, covered = canvas_is_drawn(frame_el.screenshot())
    assert n_colors > 50 and covered > 0.02, (n_colors, covered)
    editor.shot("07_3d_view")
    page.click("#tab-results")


def test_share_link_opens_read_only_in_a_fresh_context_and_forks(editor, finished_run, browser, artifacts):
    page = editor.page
    page.click("#share-button")
    page.wait_for_selector("#share-row:not([hidden])")
    url = page.input_value("#share-url")
    assert "/s/" in url
    editor.shot("08_share_link")
    context = browser.new_context(viewport=VIEWPORT)  # no cookies, no localStorage: a colleague
    try:
        shared = context.new_page()
        shared.set_default_timeout(60_000)
        rec = Recorder(shared, artifacts)
        shared.goto(url)
        shared.wait_for_selector("body[data-ready=true]", state="attached")
        assert shared.locator("#spec-form").count() == 0 and shared.locator("#run-button").count() == 0
        assert len([t for t in plot_info(shared, "plot-elements")["traces"] if t["name"] != "shadow"]) == 6
        a_last = shared.evaluate("(() => { const y = document.getElementById('plot-elements').data[0].y; return y[y.length - 1]; })()")
        assert a_last == pytest.approx(finished_run["result"]["elements"]["a_km"][-1], rel=1e-12)
        frame = shared.wait_for_selector("iframe.viser-frame").content_frame()
        frame.wait_for_selector("canvas")
        shared.wait_for_timeout(2500)
        timings = shared.evaluate("Object.fromEntries(window.orbitdeck.timings.map(t => [t.name, t.ms]))")
        write_timings(artifacts, {"shared_page_50d_result": timings})
        rec.shot("09_shared_page")
        rec.shot("10_shared_page_full", full_page=True)
        shared.click("#fork-button")
        shared.wait_for_selector("body[data-ready=true]", state="attached")
        assert urlparse(shared.url).path == "/"
        assert shared.input_value('input[name="duration_days"]') == str(RUN_DAYS)
        assert shared.input_value('input[name="initial.elements.a_km"]') == "1837.4"
        assert "Forked" in shared.inner_text("#run-message")
        rec.shot("11_forked_into_editor")
        assert not rec.errors
    finally:
        context.close()


def test_formation_result_views(editor):
    page = editor.page
    pick_preset(page, "paper-pco")
    click_run(page)
    assert wait_finished(page) == "succeeded"
    page.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    info = plot_info(page, "plot-relative")
    assert info["titles"]["yaxis"] == "x radial [m]" and info["titles"]["yaxis2"] == "z cross-track [m]"
    assert info["titles"]["xaxis"] == "y along-track [m]"
    yz = page.evaluate("(() => { const t = document.getElementById('plot-relative').data[2]; return [t.x, t.y]; })()")
    radius = [math.hypot(y, z) for y, z in zip(*yz)]
    assert min(radius) == pytest.approx(100.0, rel=2e-3) and max(radius) == pytest.approx(100.0, rel=2e-3)  # a 100 m PCO
    assert plot_info(page, "plot-relative3d")["traces"][0]["type"] == "scatter3d"
    assert plot_info(page, "plot-dvaxes")["titles"]["yaxis"] == "Δv [m/s]"
    editor.shot("12_formation_result")
    page.click("#tab-3d")
    frame = page.wait_for_selector("iframe.viser-frame").content_frame()
    frame.wait_for_selector("canvas", timeout=60_000)
    page.wait_for_timeout(2500)
    editor.shot("13_formation_3d")
    page.click("#tab-results")


def test_sweep_overlaid_in_the_compare_view(editor):
    page = editor.page
    pick_preset(page, "thesis-table-3.1-20d-10x10")
    page.click("#tab-compare")
    page.select_option("#sweep-path", "duration_days")
    page.fill("#sweep-values", "1, 2")
    page.select_option("#compare-scalar", "final_periapsis_alt_km")
    page.click("#sweep-run")
    page.wait_for_selector("#compare-plot[data-rendered=true]", state="attached", timeout=120_000)
    page.select_option("#compare-quantity", "periapsis_alt_km")
    page.wait_for_function("() => document.getElementById('compare-plot')._fullLayout.yaxis.title.text === 'periapsis altitude [km]'")
    info = plot_info(page, "compare-plot")
    names = [t["name"] for t in info["traces"][:2]]
    assert names == ["duration_days = 1", "duration_days = 2"]
    assert info["titles"]["yaxis"] == "periapsis altitude [km]" and info["titles"]["xaxis2"] == "duration_days [days]"
    assert info["titles"]["yaxis2"] == "final periapsis altitude [km]"
    # a 1-day run is the first day of the 2-day run: same start, same history where they overlap
    first = page.evaluate("document.getElementById('compare-plot').data.slice(0, 2).map(t => t.y[0])")
    assert first[0] == pytest.approx(first[1], rel=1e-12)
    editor.shot("14_compare_sweep")


def test_jobs_list_and_cancel(editor):
    page = editor.page
    pick_preset(page, "thesis-table-3.1-20d-50x50")
    page.fill('input[name="duration_days"]', "200")
    click_run(page)
    page.wait_for_function("() => +document.querySelector('#progress').dataset.progress > 0", timeout=120_000)
    page.click("#cancel-button")
    assert wait_finished(page) == "cancelled"
    page.click("#tab-jobs")
    # the table refreshes from the service on opening (a fetch): the done event may reach the page first
    page.wait_for_function("() => document.querySelector('#jobs-list .badge')?.textContent === 'cancelled'",
                           timeout=10_000)
    badges = page.eval_on_selector_all("#jobs-list .badge", "bs => bs.map(b => b.textContent)")
    assert badges[0] == "cancelled"
    assert badges.count("succeeded") >= 4  # the 50-day run, the PCO and the two sweep children
    stored = json.loads(page.evaluate("localStorage.getItem('orbitdeck.jobs')"))
    assert len(stored) == len(badges)
    editor.shot("15_jobs_list")


def test_tabs_and_run_are_keyboard_usable(editor):
    page = editor.page
    page.focus("#tab-jobs")
    page.keyboard.press("ArrowRight")  # wraps to the first tab
    assert page.get_attribute("#tab-results", "aria-selected") == "true"
    assert page.evaluate("document.activeElement.id") == "tab-results"
    page.keyboard.press("End")
    assert page.get_attribute("#tab-jobs", "aria-selected") == "true"
    page.fill('input[name="duration_days"]', "0")
    page.focus('input[name="duration_days"]')
    page.keyboard.press("Control+Enter")
    assert "invalid" in field(page, "duration_days").get_attribute("class")
    assert not editor.errors
