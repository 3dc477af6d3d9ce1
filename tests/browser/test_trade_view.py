"""Design space tab in the browser: a mass × thruster map of the editor's control spec renders, hover
shows a cell's numbers, a click opens that cell's child job in the Results tab; the analytic
altitude × inclination map draws its 10,000 cells; the inverse-design form returns trials."""

from __future__ import annotations

import httpx
import pytest

from tests.browser.conftest import write_timings
from tests.browser.helpers import field, pick_preset


@pytest.fixture(scope="module")
def page(editor):
    return editor


def start(pg, button: str) -> None:
    """Press a run button with the status line and the plot's rendered mark cleared (waits see this study)."""
    pg.evaluate("document.getElementById('trade-status').textContent = ''; document.getElementById('trade-plot').dataset.rendered = ''")
    pg.click(button)


def wait_study_done(pg, timeout_ms=120_000):
    pg.wait_for_function("() => /: (succeeded|failed|cancelled),/.test(document.querySelector('#trade-status').textContent)",
                         timeout=timeout_ms)
    pg.wait_for_function("() => document.querySelector('#trade-plot').dataset.rendered")
    return pg.inner_text("#trade-status")


def cell_pixel(pg, row, col) -> tuple[float, float]:
    """Page pixel of a heatmap cell: category axes take the index, linear axes the value."""
    pg.locator("#trade-plot").scroll_into_view_if_needed()
    return tuple(pg.evaluate(
        """([r, c]) => { const p = document.getElementById('trade-plot'); const L = p._fullLayout;
            const box = p.getBoundingClientRect();
            return [box.left + L.xaxis._offset + L.xaxis.l2p(c), box.top + L.yaxis._offset + L.yaxis.l2p(r)]; }""",
        [row, col]))


def test_mass_thruster_map_renders_hovers_and_opens_the_child(page, server, artifacts):
    pg = page.page
    pick_preset(pg, "thruster-nasa-457m")
    field(pg, "duration_days").locator("input").first.fill("0.25")
    pg.click("#tab-trades")
    pg.select_option("#trade-map", "mass-thruster")
    pg.fill("#trade-masses", "300, 1000")
    pg.fill("#trade-thrusters", "NEXT, NASA-457M")
    start(pg, "#trade-run")
    text = wait_study_done(pg)
    assert "succeeded" in text, text
    sid = text.split(":")[0].split()[-1]
    info = pg.evaluate("() => { const t = document.getElementById('trade-plot').data[0]; return {type: t.type, z: t.z, y: t.y}; }")
    assert info["type"] == "heatmap" and info["y"] == ["NEXT", "NASA-457M"]
    assert info["z"] == [[1, 0], [1, 1]]      # NEXT infeasible at 1000 kg (below the physical floor)
    x, y = cell_pixel(pg, 0, 1)
    pg.mouse.move(x, y)
    pg.wait_for_selector("#trade-plot .hoverlayer .hovertext")
    hover = pg.text_content("#trade-plot .hoverlayer")
    assert "NEXT 1000 kg" in hover and "verdict: infeasible" in hover and "kg per year" in hover
    page.shot("trade_mass_thruster_hover")
    pg.mouse.click(x, y)
    pg.wait_for_function("() => !document.getElementById('panel-results').hidden")
    pg.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    job_id = pg.get_attribute("#result-id", "title")
    job = httpx.get(f"{server}/api/jobs/{job_id}", timeout=10).json()
    assert job["spec"]["propulsion"]["thruster"] == "NEXT"
    assert job["spec"]["propulsion"]["dry_mass_kg"] + job["spec"]["propulsion"]["propellant_kg"] == pytest.approx(1000.0)
    page.shot("trade_child_opened")
    assert not page.errors, page.errors


def test_altitude_inclination_map_draws_ten_thousand_cells(page, artifacts):
    pg = page.page
    pg.click("#tab-trades")
    pg.select_option("#trade-map", "altitude-inclination")
    start(pg, "#trade-run")
    wait_study_done(pg)
    assert pg.get_attribute("#trade-plot", "data-cells") == "10000"
    z = pg.evaluate("() => document.getElementById('trade-plot').data[0].z")
    assert len(z) == 100 and all(len(row) == 100 for row in z)
    alt, inc = pg.evaluate("() => { const t = document.getElementById('trade-plot').data[0]; return [t.y[50], t.x[10]]; }")
    x, y = cell_pixel(pg, alt, inc)      # linear axes: positions are data values
    pg.mouse.move(x, y)
    pg.wait_for_selector("#trade-plot .hoverlayer .hovertext")
    assert "thrust floor" in pg.text_content("#trade-plot .hoverlayer")
    write_timings(artifacts, {"trade_altitude_inclination_render_ms": float(pg.get_attribute("body", "data-trade-render-ms"))})
    page.shot("trade_altitude_inclination")
    assert not page.errors, page.errors


def test_find_settings_form_shows_trials_and_the_outcome(page):
    pg = page.page
    pg.click("#tab-results")
    pg.click("#find-settings-button")          # from the editor's run bar to the form
    assert not pg.locator("#panel-trades").is_hidden()
    assert pg.evaluate("() => document.activeElement.id") == "design-node"
    pg.fill("#design-days", "0.25")
    pg.fill("#design-trials", "6")
    start(pg, "#design-run")
    text = wait_study_done(pg)
    assert "design" in text and ("meets the requirement" in text or "no setting meets" in text), text
    rows = pg.locator("#trade-table tbody tr")
    assert 2 <= rows.count() <= 6
    page.shot("trade_design")
    assert not page.errors, page.errors


def test_inclination_curves_with_numerical_markers(page, server):
    pg = page.page
    pg.click("#tab-trades")
    pg.select_option("#trade-map", "inclination-thrust")
    pg.fill("#trade-incl", "90")
    start(pg, "#trade-run")
    assert "succeeded" in wait_study_done(pg)
    traces = pg.evaluate("() => document.getElementById('trade-plot').data.map(t => [t.name, t.x.length])")
    names = [n for n, _ in traces]
    assert "floor, j2" in names and "floor, zonal+earth+sun" in names
    assert dict(traces)["numerical runs (full model)"] == 3        # i = 90° and the two natural SS checks
    shapes = pg.evaluate("() => document.getElementById('trade-plot').layout.shapes.map(s => s.x0)")
    assert any(144.5 < x < 145.5 for x in shapes) and any(140.0 < x < 142.0 for x in shapes)
    pg.locator("#trade-plot").scroll_into_view_if_needed()
    k = names.index("numerical runs (full model)")
    x, y = pg.evaluate(
        """k => { const p = document.getElementById('trade-plot'); const L = p._fullLayout, t = p.data[k];
                  const box = p.getBoundingClientRect();
                  return [box.left + L.xaxis._offset + L.xaxis.l2p(t.x[0]), box.top + L.yaxis._offset + L.yaxis.l2p(t.y[0])]; }""", k)
    pg.mouse.move(x, y)
    pg.wait_for_selector("#trade-plot .hoverlayer .hovertext")
    assert "measured node rate" in pg.text_content("#trade-plot .hoverlayer")
    page.shot("trade_inclination_curves")
    pg.mouse.click(x, y)
    pg.wait_for_function("() => !document.getElementById('panel-results').hidden")
    job_id = pg.get_attribute("#result-id", "title")
    job = httpx.get(f"{server}/api/jobs/{job_id}", timeout=10).json()
    assert job["kind"] == "propagate" and job["spec"]["initial"]["elements"]["i_deg"] == 90.0
    assert not page.errors, page.errors


def test_every_axis_of_the_maps_has_its_title_with_units(page):
    titles = page.page.evaluate("() => { const L = document.getElementById('trade-plot')._fullLayout;"
                                " return ['xaxis', 'yaxis', 'yaxis2'].map(k => L[k] && L[k].title && L[k].title.text); }")
    assert titles == ["inclination [deg]", "thrust floor [N] at 1000 kg", "Δv floor [m/s per day]"]
