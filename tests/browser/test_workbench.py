"""The editor as a designer's workbench (issue 12): one job per double click or doubled Ctrl+Enter,
run names that follow the edits (result title, jobs and compare lists, overlay legend), a
readable formation title, the field search and the basic/advanced split, the landing preset,
and Check with the service's dry run (POST /api/jobs/validate) after the browser's own rules. Screenshots at 1280×800 to tests/artifacts/."""

from __future__ import annotations

import re

import httpx

from tests.browser.helpers import click_run, field, pick_preset, plot_info, wait_finished

START = "thesis-table-5.1-node-only"
PROPAGATE = "thesis-table-3.1-20d-2x0"   # "Thesis Table 3.1, 20 days, 2x0": run here for 0.05 and 0.1 day


def visible(page, path: str) -> bool:
    return field(page, path).first.is_visible()


def posts(page) -> list:
    out = []
    page.on("request", lambda r: out.append(r.url) if r.method == "POST" and r.url.endswith("/api/jobs") else None)
    return out


def test_opens_on_a_short_thesis_case_with_basic_fields(editor):
    pg = editor.page
    assert pg.input_value("#preset-select") == START
    assert "Thesis" in pg.inner_text("#preset-meta")
    assert re.search(r"runs in (≈ [\d.]+ (s|min)|< 1 s) \(measured on \d+ cores", pg.inner_text("#preset-meta"))  # data/preset_run_times.json
    assert pg.input_value('input[name="duration_days"]') == "0.03"
    for path in ("duration_days", "output_step_s", "initial.elements.a_km", "controller.mode",
                 "controller.weights.w1", "controller.weights.w3", "controller.switch_latitude_deg"):
        assert visible(pg, path), path
    for path in ("integrator.rtol", "controller.bang_bang_epsilon", "gravity.degree"):
        assert not visible(pg, path), path
    toggle = pg.locator("#advanced-toggle")
    assert re.search(r"Advanced: \d+ more fields", toggle.inner_text())
    editor.shot("wb_01_landing_basic")
    toggle.click()
    assert visible(pg, "controller.bang_bang_epsilon") and visible(pg, "gravity.degree")
    assert toggle.get_attribute("aria-expanded") == "true"
    # a null choice the service fills in says what it will be (x-null-label), not "(none)"
    assert pg.eval_on_selector('[name="integrator.corrector"]', "s => s.options[0].text") == "auto (pec)"
    toggle.click()
    assert not visible(pg, "gravity.degree")
    # every preset option is a short name (no cut-off at the sidebar's width); the long title is below the picker
    widths = pg.evaluate("""() => { const s = document.querySelector('#preset-select'); const c = document.createElement('canvas').getContext('2d');
        c.font = getComputedStyle(s).font; return { box: s.clientWidth, texts: [...s.options].map(o => [o.text, c.measureText(o.text).width]) }; }""")
    too_wide = [t for t, w in widths["texts"] if w > widths["box"] - 24]
    assert not too_wide, too_wide
    assert not editor.errors


def test_field_search_finds_the_switching_latitude(editor):
    pg = editor.page
    pg.fill("#field-search", "latitude")
    assert visible(pg, "controller.switch_latitude_deg")
    assert not visible(pg, "controller.weights.w3") and not visible(pg, "duration_days")
    assert "match" in pg.inner_text("#field-search-note")
    pg.press("#field-search", "Enter")
    assert pg.evaluate("document.activeElement.name") == "controller.switch_latitude_deg"
    editor.shot("wb_02_search_latitude")
    pg.fill("#field-search", "tolerance")   # advanced fields are found too (by their description)
    assert visible(pg, "integrator.rtol")
    pg.fill("#field-search", "kg")          # and by unit
    assert pg.locator("#spec-form .field.search-hit").count() >= 1
    pg.fill("#field-search", "")
    assert not visible(pg, "integrator.rtol") and visible(pg, "controller.weights.w3")


def _checked(pg, path: str) -> str:
    """Press Check and return the service's refusal shown at the field (or group) ``path``."""
    pg.evaluate("document.querySelector('#validate-button').dataset.state = ''")
    pg.click("#validate-button")
    pg.wait_for_function("['refused', 'accepted'].includes(document.querySelector('#validate-button').dataset.state)")
    assert "would refuse" in pg.inner_text("#run-message"), pg.inner_text("#run-message")
    return pg.locator(f'[data-path="{path}"] > .field-error').first.inner_text()


def test_check_reports_the_services_refusal_at_the_field(editor, server):
    """Each case the issue found accepted by Check: now the service's dry run refuses it, at its field."""
    pg = editor.page
    pg.locator("#advanced-toggle").click()
    pg.fill('input[name="gravity.degree"]', "200")           # passes the schema (≤ 400); LP165P stops at 165
    assert "165" in _checked(pg, "gravity")
    pg.fill('input[name="gravity.degree"]', "10")
    pg.fill('input[name="gravity.order"]', "12")
    assert "order 12 exceeds degree 10" in _checked(pg, "gravity")
    pg.fill('input[name="gravity.order"]', "10")
    pg.fill('input[name="initial.elements.e"]', "0.1")       # periapsis 1653.66 km: below the surface
    assert "below the lunar surface" in _checked(pg, "initial.elements")
    pg.fill('input[name="initial.elements.e"]', "0.0013")
    pg.fill('input[name="epoch"]', "2060-01-01T00:00:00Z")   # beyond DE421
    assert "1900..2049" in _checked(pg, "epoch")
    pg.fill('input[name="epoch"]', "2007-03-01T00:00:00Z")
    pg.fill('input[name="duration_days"]', "3000")           # over the sample and cost limits
    assert "duration_days = 3000" in _checked(pg, "output_step_s")
    editor.shot("wb_03a_check_server")
    pg.fill('input[name="output_step_s"]', "3000")           # 3000 d × 10² × 10 = 3e6 > the cost budget
    assert "day" in _checked(pg, "duration_days")
    editor.shot("wb_03b_check_cost")
    # the same answers as the endpoint gives (the page shows the service's words, not its own)
    spec = pg.evaluate("window.orbitdeck.state.form.get()")
    detail = httpx.post(f"{server}/api/jobs/validate", json=spec).json()["detail"]
    assert detail[0]["msg"] in pg.locator(f'[data-path="{detail[0]["loc"]}"] > .field-error').first.inner_text()
    pg.fill('input[name="duration_days"]', "0.03")
    pg.fill('input[name="output_step_s"]', "30")
    pg.evaluate("document.querySelector('#validate-button').dataset.state = ''")
    pg.click("#validate-button")
    pg.wait_for_function("document.querySelector('#run-message').textContent.includes('service accepts')")
    assert pg.locator("#spec-form .field-error:not(:empty)").count() == 0
    pg.locator("#advanced-toggle").click()


def test_double_click_and_ctrl_enter_twice_submit_one_job_each_named_after_the_edits(editor, server):
    pg = editor.page
    pick_preset(pg, PROPAGATE)
    assert visible(pg, "gravity.degree") and not visible(pg, "integrator.rtol")  # a propagation study's basic fields include the field model
    sent = posts(pg)
    pg.fill('input[name="duration_days"]', "0.05")
    assert pg.input_value('input[name="name"]') == "Thesis Table 3.1, 0.05 d, 2x0"
    pg.evaluate("document.querySelector('#progress').dataset.status = ''")
    pg.dblclick("#run-button")
    assert wait_finished(pg) == "succeeded"
    assert len(sent) == 1, sent
    pg.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    assert pg.inner_text("#result-title") == "Thesis Table 3.1, 0.05 d, 2x0"
    first = pg.get_attribute("#result-id", "title")
    editor.shot("wb_03_named_result")

    pg.fill('input[name="duration_days"]', "0.1")
    pg.evaluate("document.querySelector('#progress').dataset.status = ''")
    pg.keyboard.press("Control+Enter")
    pg.keyboard.press("Control+Enter")
    assert wait_finished(pg) == "succeeded"
    assert len(sent) == 2, sent
    assert pg.inner_text("#result-title") == "Thesis Table 3.1, 0.1 d, 2x0"
    assert not pg.is_disabled("#run-button")

    # the same run twice: the compare list and the legend still tell them apart
    pg.click("#tab-compare")
    pg.wait_for_selector(f'#compare-jobs input[data-job="{first}"]')
    labels = pg.eval_on_selector_all("#compare-jobs tbody tr td:nth-child(2)", "ts => ts.map(t => t.textContent)")
    assert len(labels) == len(set(labels)) >= 2
    for box in pg.locator("#compare-jobs input[data-job]").all()[:2]:
        box.check()
    pg.select_option("#compare-sweep", "")
    pg.click("#compare-button")
    pg.wait_for_function("() => document.querySelector('#compare-message').textContent.includes('overlaid')")
    names = [t["name"] for t in plot_info(pg, "compare-plot")["traces"] if t["type"] == "scatter"][:2]
    assert len(set(names)) == 2 and all("Thesis Table 3.1" in n for n in names), names
    assert not any("20 days" in n for n in names)
    editor.shot("wb_04_compare_distinct")
    pg.click("#tab-jobs")
    pg.wait_for_selector("#jobs-list")
    jobs = pg.eval_on_selector_all("#jobs-list tbody td:first-child", "ts => ts.map(t => t.textContent)")
    assert "Thesis Table 3.1, 0.05 d, 2x0" in jobs and "Thesis Table 3.1, 0.1 d, 2x0" in jobs


def test_a_typed_name_is_kept_and_formation_results_get_a_readable_title(editor):
    pg = editor.page
    pick_preset(pg, "paper-pco")
    title = pg.input_value('input[name="name"]')
    assert title.startswith("Projected circular orbit")
    click_run(pg)
    assert wait_finished(pg) == "succeeded"
    job = pg.get_attribute("#result-id", "title")
    head = pg.inner_text("#result-title")
    assert head == title and job[:8] not in head
    editor.shot("wb_05_formation_title")
    assert not editor.errors


def test_3d_view_shows_mission_time_in_days(editor, server):
    """The formation result above: viser's counter is playback seconds; the readout gives mission time in days."""
    pg = editor.page
    job = pg.get_attribute("#result-id", "title")
    pg.click("#tab-3d")
    pg.wait_for_selector("#scene-time[data-mission-s]", state="attached", timeout=90_000)  # viser starts slowly on a busy machine
    text = pg.inner_text("#scene-time")
    assert re.search(r"t = [\d.e-]+ d .*of [\d.]+ d", text), text
    assert re.search(r"playback [\d.]+ s of a [\d.]+ s loop", text), text
    t_s = httpx.get(f"{server}/api/jobs/{job}/result", params={"max_points": 5000}).json()["t_s"]
    p, mission = pg.evaluate("() => { const d = document.querySelector('#scene-time').dataset; return [+d.playbackS, +d.missionS]; }")
    frames = min(len(t_s), 240)
    k = min(frames - 1, int(p / 0.1 + 1e-6))
    expected = (t_s[k] - t_s[0]) if len(t_s) <= 240 else k / (frames - 1) * (t_s[-1] - t_s[0])
    assert abs(mission - expected) <= 1e-6 * max(1.0, expected)
    assert "playback seconds" in pg.frames[1].get_attribute("input.mantine-NumberInput-input", "title")
    editor.shot("wb_06_3d_mission_time")
    assert not editor.errors


def test_jobs_list_screenshot(editor):
    pg = editor.page
    pg.click("#tab-jobs")
    pg.wait_for_selector("#jobs-list")
    names = pg.eval_on_selector_all("#jobs-list tbody td:first-child", "ts => ts.map(t => t.textContent)")
    assert all(not re.fullmatch(r"\w+ [0-9a-f]{8}", n) for n in names), names   # no raw ids as names
    editor.shot("wb_07_jobs_list")


def test_preset_filter_finds_a_figure_by_its_source(editor):
    pg = editor.page
    pg.fill("#preset-search", "fig 5.22")
    shown = pg.eval_on_selector_all("#preset-select option[value]:not([value='']):not([hidden])", "os => os.map(o => o.value)")
    assert shown and all("5.22" in v for v in shown), shown
    assert re.fullmatch(rf"{len(shown)} of \d+", pg.inner_text("#preset-count"))
    pg.press("#preset-search", "Enter")
    pg.wait_for_function("() => document.querySelector('#preset-select').value.includes('5.22')")
    assert pg.input_value("#preset-select") == shown[0] and pg.inner_text("#preset-meta")
    editor.shot("wb_08_preset_filter")
    pg.fill("#preset-search", "")
    assert pg.locator("#preset-select option[hidden]").count() == 0
    pick_preset(pg, START)
