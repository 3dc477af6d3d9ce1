"""Watching a run and telling results apart (issue 12), in Chromium against the real service:
partial histories grow in the results panel before the job ends, with the phase and an ETA; a
#job= link pasted into the open tab opens that job; a year-long formation plot decimated for the
page keeps its extrema; the run time is defined the same in the summary and the jobs list;
figures at 1280×800 and 900×700 have no axis label on another axis or plot (DOM bounding boxes);
overlaying a formation with lunar jobs is refused with a message. Screenshots to tests/artifacts/."""

from __future__ import annotations

import re

import httpx
import numpy as np

from tests.browser.helpers import click_run, overlapping_axis_texts, pick_preset, wait_finished

PROPAGATE = "thesis-table-3.1-20d-2x0"
YEAR_S = 31_557_600.0


def _submit(server: str, spec: dict) -> str:
    r = httpx.post(f"{server}/api/jobs", json=spec, params={"cache": False}, timeout=30)
    assert r.status_code == 202, r.text
    return r.json()["id"]


def _open(pg, job: str) -> None:
    """Paste a #job= link into this open tab (a same-document navigation: only the hash changes)."""
    pg.evaluate("document.querySelector('#result-body').removeAttribute('data-rendered')")
    pg.evaluate("id => { location.hash = 'job=' + id; }", job)
    pg.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    assert pg.get_attribute("#result-id", "title") == job


def test_partial_histories_grow_before_the_job_ends(editor):
    pg = editor.page
    pick_preset(pg, PROPAGATE)
    pg.locator("#advanced-toggle").click()
    pg.fill('input[name="duration_days"]', "25")           # 25 days at 80×80: seconds of computing, in 50 chunks
    pg.fill('input[name="gravity.degree"]', "80")
    pg.fill('input[name="gravity.order"]', "80")
    pg.locator("#advanced-toggle").click()
    click_run(pg)
    # the page's state read at the moment of the third update (not a round trip later, when a fast machine may be done)
    seen = pg.wait_for_function("""() => {
        if (Number(document.querySelector('#result-body').dataset.liveUpdates || 0) < 3) return null;
        const p = document.getElementById('live-elements');
        return { status: document.querySelector('#progress').dataset.status, message: document.querySelector('#run-message').innerText,
                 n: p ? p.data[0].x.length : 0, names: p ? p.data.length : 0 }; }""", timeout=90_000).json_value()
    editor.shot("live_01_growing")
    assert seen["status"] == "running", seen                 # three updates seen while it still runs
    assert re.search(r"computing: \d+ % of the simulated span", seen["message"]), seen
    assert seen["n"] > 10 and seen["names"] == 4             # a, e, i, Ω growing in place
    assert wait_finished(pg) == "succeeded"
    pg.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    log = pg.evaluate("window.orbitdeck.liveUpdates")
    job = pg.get_attribute("#result-id", "title")
    ours = [u for u in log if u["id"] == job]
    assert len(ours) >= 3 and all(b["next"] > a["next"] for a, b in zip(ours, ours[1:]))
    assert any(u["eta_s"] is not None and u["eta_s"] >= 0 for u in ours)          # an ETA was given while it ran
    # the run time is defined once: the summary's equals the jobs list's (started → finished)
    summary = pg.evaluate("() => Object.fromEntries([...document.querySelectorAll('.summary-item')].map(i => [i.querySelector('dt').textContent, i.querySelector('dd').textContent]))")
    assert {"run time", "computing", "queue wait"} <= set(summary)
    pg.click("#tab-jobs")
    pg.wait_for_selector("#jobs-list")
    row = pg.locator("#jobs-list tbody tr", has=pg.locator(f'td[title="{job}"]'))
    assert row.locator("td").nth(5).inner_text() == summary["run time"]
    pg.click("#tab-results")


def test_year_long_formation_keeps_its_extrema_and_a_pasted_link_opens_it(editor, server):
    from orbitdeck.jobs.presets import load_preset

    pg = editor.page
    spec = load_preset("paper-pco")
    spec.pop("duration_orbits", None)
    spec.pop("samples", None)
    spec.update(duration_s=YEAR_S, output_step_s=600.0, name="PCO one year")
    job = _submit(server, spec)
    httpx.get(f"{server}/api/jobs/{job}/events", timeout=120)  # the stream ends when the job does
    full = httpx.get(f"{server}/api/jobs/{job}/result", timeout=60).json()
    r = np.asarray(full["r_rel_m"])
    assert len(r) > 50_000
    _open(pg, job)
    drawn = pg.evaluate("() => { const d = document.getElementById('plot-relative').data; return { xy: d[0], yz: d[2] }; }")
    assert len(drawn["yz"]["y"]) <= 5000
    # the page's plot (5000 of 52 597 samples) keeps the largest |z|, |x| and |y| the API's full result has
    assert max(abs(v) for v in drawn["yz"]["y"]) == np.abs(r[:, 2]).max()
    assert max(abs(v) for v in drawn["xy"]["y"]) == np.abs(r[:, 0]).max()
    assert max(abs(v) for v in drawn["xy"]["x"]) == np.abs(r[:, 1]).max()
    assert drawn["yz"]["mode"] == "markers"                  # 14 samples per revolution: dots on the orbit, not chords
    note = pg.inner_text("#result-body .figure-card header")
    assert "samples per revolution" in note
    editor.shot("live_02_year_formation")


def test_figures_hold_at_1280_and_900_px(browser, server, artifacts):
    """The control result (landing preset) at two window sizes: no axis label over another axis or plot."""
    from tests.browser.conftest import Recorder

    found = {}
    job = None
    for width, height in ((1280, 800), (900, 700)):
        context = browser.new_context(viewport={"width": width, "height": height})
        pg = context.new_page()
        rec = Recorder(pg, artifacts)
        pg.goto(server + "/" + (f"#job={job}" if job else ""))
        pg.wait_for_selector("body[data-ready=true]", state="attached")
        if job is None:
            click_run(pg)
            assert wait_finished(pg) == "succeeded"
            job = pg.get_attribute("#result-id", "title")
        pg.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
        found[width] = overlapping_axis_texts(pg)
        ticks = pg.eval_on_selector_all("#plot-elements g.ytick text", "ts => ts.map(t => t.textContent)")
        assert ticks and not any("," in t for t in ticks), ticks   # one tick format (no "1,838.5" next to "1838")
        rec.shot(f"live_03_result_{width}x{height}", full_page=True)
        assert not rec.errors
        context.close()
    assert found == {1280: [], 900: []}, found


def test_overlaying_a_formation_with_lunar_jobs_is_refused(editor):
    pg = editor.page
    formation = pg.get_attribute("#result-id", "title")   # the year-long formation above, opened by its link
    pg.evaluate("""id => { const k = 'orbitdeck.jobs'; const ids = JSON.parse(localStorage.getItem(k) || '[]');
                           localStorage.setItem(k, JSON.stringify([id, ...ids])); }""", formation)
    pg.click("#tab-jobs")
    pg.click("#refresh-jobs")
    pg.click("#tab-compare")
    pg.wait_for_selector(f'#compare-jobs input[data-job="{formation}"]')
    kinds = pg.eval_on_selector_all("#compare-jobs tbody tr", "rs => rs.map(r => r.children[2].textContent)")
    boxes = pg.locator("#compare-jobs input[data-job]").all()
    pick = [kinds.index("formation"), next(k for k, v in enumerate(kinds) if v != "formation")]
    for k in pick:
        boxes[k].check()
    pg.select_option("#compare-sweep", "")
    pg.click("#compare-button")
    pg.wait_for_function("() => document.querySelector('#compare-message').textContent.includes('Not overlaid')")
    text = pg.inner_text("#compare-message")
    assert "1 formation job" in text and "1 lunar orbit job" in text and "PCO one year" in text
    assert pg.is_hidden("#compare-card")
    editor.shot("live_04_compare_refused")
    for k in pick:
        boxes[k].uncheck()
