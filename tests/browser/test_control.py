"""Control results in the browser against the real service (issue 6 §3, §4): thesis Table 5.1
(node-only Controller A, 0.03 day) run from the editor, every control view checked against the
API's result, the 3-D scene, a scheduled A/B run's mode bands, and readability at 1280x800.

Tests share one editor page and run in file order.
"""

from __future__ import annotations

import math

import httpx
import numpy as np
import pytest

from tests.browser.conftest import VIEWPORT, Recorder
from tests.browser.helpers import canvas_is_drawn, click_run, clipped_texts, pick_preset, plot_info, trace_data, wait_finished

NODE_ONLY = "thesis-table-5.1-node-only"
SCHEDULED = "control-inplane-periapsis-hold"  # A-node arcs with B arcs over the poles; run for 1 day here
SUN_SYNC_DEG_PER_DAY = 360.0 / 365.2422  # the node must follow the mean Sun: one turn per tropical year
CONTROL_FIGURES = ["sso", "control", "costates", "dv", "modes", "arcs"]


@pytest.fixture(scope="module")
def page(editor):
    """This module's own editor page (conftest's module-scoped ``editor``)."""
    return editor


def run_preset(rec: Recorder, server: str, preset: str, duration_days: float | None = None) -> dict:
    pg = rec.page
    pick_preset(pg, preset)
    if duration_days is not None:
        pg.fill('input[name="duration_days"]', str(duration_days))
    click_run(pg)
    assert wait_finished(pg) == "succeeded"
    pg.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    job_id = pg.get_attribute("#result-id", "title")
    return httpx.get(f"{server}/api/jobs/{job_id}/result", timeout=60).json() | {"_job_id": job_id}


@pytest.fixture(scope="module")
def node_only(page, server):
    return run_preset(page, server, NODE_ONLY)


def scatter_names(info: dict) -> list[str]:
    return [t["name"] for t in info["traces"] if t["type"] == "scatter"]


def test_every_control_view_is_drawn(page, node_only):
    pg = page.page
    drawn = pg.eval_on_selector_all(".plot[data-rendered=true]", "ps => ps.map(p => p.dataset.figure)")
    assert set(CONTROL_FIGURES) <= set(drawn), drawn
    assert node_only["status"] == "succeeded" and len(node_only["t_s"]) == 88  # 2592 s every 30 s, under 5000: not downsampled
    summary = pg.inner_text(".summary")
    assert f"{node_only['thrust_max_N']:.4g} N" in summary and "1 / 1" in summary
    page.shot("20_control_results_top")
    assert not page.errors


def test_thrust_components_and_magnitude_in_newtons(page, node_only):
    pg = page.page
    info = plot_info(pg, "plot-control")
    assert scatter_names(info) == ["F_R radial", "F_T transverse", "F_N normal", "|F| thrust magnitude"]
    bands = [t["name"] for t in info["traces"] if t["type"] == "heatmap"]
    assert bands.count("controller mode") == 2  # the mode band behind each panel (and the shadow bands in eclipse)
    assert bands.count("shadow") in (0, 2)
    assert info["titles"]["yaxis"] == "F [N]" and info["titles"]["yaxis2"] == "|F| [N]"
    assert info["titles"]["xaxis2"] == "t [min]"  # a 0.03-day arc reads in minutes
    mag = trace_data(pg, "plot-control", "|F| thrust magnitude")
    assert mag["y"] == pytest.approx(node_only["thrust_N"], rel=1e-12)
    assert mag["x"][-1] == pytest.approx(0.03 * 1440.0, rel=1e-9)
    # components: m·u in N; their norm is the job's own magnitude (a different code path)
    comps = np.array([trace_data(pg, "plot-control", n)["y"] for n in ("F_R radial", "F_T transverse", "F_N normal")])
    assert np.linalg.norm(comps, axis=0) == pytest.approx(node_only["thrust_N"], rel=1e-9, abs=1e-12)
    # node-only control acts out of plane: the normal component carries the thrust
    assert np.abs(comps[2]).max() > 10 * max(np.abs(comps[0]).max(), np.abs(comps[1]).max())
    pg.locator("#plot-control").scroll_into_view_if_needed()
    pg.locator("#plot-control").locator("xpath=..").screenshot(path=str(page.artifacts / "21_control_thrust.png"))


def test_node_error_against_the_sun_synchronous_reference(page, node_only):
    pg = page.page
    info = plot_info(pg, "plot-sso")
    assert scatter_names(info) == ["Ω node (inertial)", "Ω_ss Sun-synchronous reference", "node error Ω − Ω_ss", "inclination error i − 90°"]
    assert [info["titles"][k] for k in ("yaxis", "yaxis2", "yaxis3")] == ["Ω [deg]", "node error [deg]", "inclination error [deg]"]
    ref = trace_data(pg, "plot-sso", "Ω_ss Sun-synchronous reference")
    slope_deg_per_day = (ref["y"][-1] - ref["y"][0]) / ((ref["x"][-1] - ref["x"][0]) / 1440.0)
    assert slope_deg_per_day == pytest.approx(SUN_SYNC_DEG_PER_DAY, rel=2e-3)
    assert ref["y"][0] == pytest.approx(node_only["elements"]["raan_deg"][0], abs=1e-9)  # reference starts at the initial node
    err = trace_data(pg, "plot-sso", "node error Ω − Ω_ss")["y"]
    assert err == pytest.approx(node_only["node_error_deg"], rel=1e-12)
    inc = trace_data(pg, "plot-sso", "inclination error i − 90°")["y"]
    assert inc == pytest.approx(np.asarray(node_only["elements"]["i_deg"]) - 90.0, abs=1e-9)
    pg.locator("#plot-sso").locator("xpath=..").screenshot(path=str(page.artifacts / "22_control_sso_errors.png"))


def test_costates_with_units(page, node_only):
    pg = page.page
    info = plot_info(pg, "plot-costates")
    titles = [info["titles"][f"yaxis{k if k > 1 else ''}"] for k in range(1, 7)]
    assert titles == ["λ_r,x [cost/km]", "λ_v,x [cost·s/km]", "λ_r,y [cost/km]", "λ_v,y [cost·s/km]", "λ_r,z [cost/km]", "λ_v,z [cost·s/km]"]
    lam = np.asarray(node_only["costates"])
    for title, k in zip(titles, (0, 3, 1, 4, 2, 5)):
        assert trace_data(pg, "plot-costates", title)["y"] == pytest.approx(lam[:, k].tolist(), rel=1e-12)
    pg.locator("#plot-costates").locator("xpath=..").screenshot(path=str(page.artifacts / "23_control_costates.png"))


def test_dv_and_propellant(page, node_only):
    pg = page.page
    info = plot_info(pg, "plot-dv")
    assert info["titles"]["yaxis"] == "Δv [m/s]" and info["titles"]["yaxis2"] == "propellant [kg]"
    dv = trace_data(pg, "plot-dv", "Δv cumulative")["y"]
    assert dv == pytest.approx(node_only["dv_cumulative_ms"], rel=1e-12)
    assert dv[-1] == pytest.approx(node_only["dv_ms"], rel=1e-9)  # one converged arc: the running total ends at the job's Δv
    prop = trace_data(pg, "plot-dv", "propellant used (rocket equation)")["y"]
    assert prop[-1] == pytest.approx(node_only["propellant_kg"], rel=1e-9)
    assert f"reported propellant {node_only['propellant_kg']:.5g} kg" in scatter_names(info)
    # rocket equation, independently: m0 (1 − exp(−Δv / (Isp g0)))
    assert prop[-1] == pytest.approx(1000.0 * (1 - math.exp(-dv[-1] / (3000.0 * 9.80665))), rel=1e-12)
    pg.locator("#plot-dv").locator("xpath=..").screenshot(path=str(page.artifacts / "24_control_dv.png"))


def test_mode_timeline_and_per_arc_convergence(page, node_only):
    pg = page.page
    modes = plot_info(pg, "plot-modes")
    assert [t["name"] for t in modes["traces"]] == ["A-node"] and modes["titles"]["xaxis"] == "t [min]"
    arc = node_only["arcs"][0]
    info = plot_info(pg, "plot-arcs")
    assert info["titles"]["yaxis"] == "scaled residual ‖F‖/tol [–]" and info["titles"]["yaxis2"] == "iterations [–]"
    assert info["titles"]["xaxis"] == "iteration [–]"
    history = trace_data(pg, "plot-arcs", "arc 1 (A-node)")
    assert history["y"] == pytest.approx(arc["residual_history"], rel=1e-12)
    assert history["y"][-1] <= 1.0 < history["y"][0]  # converged: below the tolerance line, from above it
    assert trace_data(pg, "plot-arcs", "iterations")["y"] == [arc["iterations"]]
    assert "1 of 1 arcs converged" in pg.inner_text("#plot-arcs")
    pg.locator("#plot-arcs").scroll_into_view_if_needed()
    pg.locator("#plot-arcs").locator("xpath=..").screenshot(path=str(page.artifacts / "25_control_convergence.png"))


def test_control_3d_scene(page, node_only, server):
    pg = page.page
    pg.click("#tab-3d")
    frame_el = pg.wait_for_selector("iframe.viser-frame")
    assert frame_el.get_attribute("data-scene-url") == f"/api/jobs/{node_only['_job_id']}/scene.viser"
    frame_el.content_frame().wait_for_selector("canvas", timeout=60_000)
    pg.wait_for_timeout(3000)
    n_colors, covered = canvas_is_drawn(frame_el.screenshot())
    assert n_colors > 50 and covered > 0.02, (n_colors, covered)
    page.shot("26_control_3d")
    pg.click("#tab-results")


def test_shared_control_page_shows_the_control_views(page, node_only, browser, artifacts):
    pg = page.page
    pg.click("#share-button")
    pg.wait_for_selector("#share-row:not([hidden])")
    url = pg.input_value("#share-url")
    context = browser.new_context(viewport=VIEWPORT)  # a colleague: no localStorage, no session
    try:
        shared = context.new_page()
        rec = Recorder(shared, artifacts)
        shared.goto(url)
        shared.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
        drawn = shared.eval_on_selector_all(".plot[data-rendered=true]", "ps => ps.map(p => p.dataset.figure)")
        assert set(CONTROL_FIGURES) <= set(drawn)
        assert trace_data(shared, "plot-control", "|F| thrust magnitude")["y"] == pytest.approx(node_only["thrust_N"], rel=1e-12)
        assert shared.locator("iframe.viser-frame").get_attribute("data-scene-url").endswith("/scene.viser")
        shared.locator("#plot-control").scroll_into_view_if_needed()
        rec.shot("26b_shared_control_page")
        assert not rec.errors
    finally:
        context.close()


def test_scheduled_run_draws_a_and_b_bands(page, server):
    result = run_preset(page, server, SCHEDULED, duration_days=1)
    pg = page.page
    names = sorted({m["mode"] for m in result["modes"]})
    assert names == ["A-node", "B"]
    timeline = pg.evaluate("document.getElementById('plot-modes').data.map(t => ({ name: t.name, x: t.x, base: t.base }))")
    assert sorted(t["name"] for t in timeline) == names
    for tr in timeline:  # the bars cover exactly the job's intervals of that mode (hours)
        total_h = sum(m["t1_s"] - m["t0_s"] for m in result["modes"] if m["mode"] == tr["name"]) / 3600.0
        assert sum(tr["x"]) == pytest.approx(total_h, rel=1e-9)
    band = pg.evaluate("document.getElementById('plot-control').data.find(t => t.type === 'heatmap')")
    edges_s = np.asarray(band["x"]) * 3600.0
    switches = sorted({m["t0_s"] for m in result["modes"]} | {result["modes"][-1]["t1_s"]})
    assert len(edges_s) <= len(switches) and np.all(np.isin(np.round(edges_s, 3), np.round(switches, 3)))
    assert "A-node" in pg.inner_text(".mode-legend") and "B" in pg.inner_text(".mode-legend")
    converged = sum(a["converged"] for a in result["arcs"])
    assert f"{converged} of {len(result['arcs'])} arcs converged" in pg.inner_text("#plot-arcs")
    page.shot("27_scheduled_results_top")
    for fid in CONTROL_FIGURES:
        pg.locator(f"#plot-{fid}").scroll_into_view_if_needed()
        pg.locator(f"#plot-{fid}").locator("xpath=..").screenshot(path=str(page.artifacts / f"28_scheduled_{fid}.png"))
    assert not page.errors


def test_control_views_readable_at_1280x800_and_by_keyboard(page):
    pg = page.page
    assert pg.viewport_size == VIEWPORT
    panel = pg.evaluate("(() => { const r = document.getElementById('panel-results').getBoundingClientRect(); return [r.left, r.right]; })()")
    for fid in ["elements", "periapsis", *CONTROL_FIGURES]:
        box = pg.evaluate(f"(() => {{ const r = document.getElementById('plot-{fid}').getBoundingClientRect(); return [r.left, r.right]; }})()")
        assert panel[0] <= box[0] and box[1] <= panel[1], (fid, box, panel)  # no figure wider than the panel
        assert clipped_texts(pg, f"plot-{fid}") == [], fid  # no tick label, title or legend cut off
    has_hscroll = pg.evaluate("(() => { const p = document.getElementById('panel-results'); return p.scrollWidth > p.clientWidth + 1; })()")
    assert not has_hscroll
    # the figure index is reachable with Tab and jumps to the figure with Enter
    pg.focus("#tab-results")
    for _ in range(40):
        pg.keyboard.press("Tab")
        if pg.evaluate("document.activeElement.textContent") == "Thrust":
            break
    else:
        pytest.fail("the Thrust link of the figure index is not reachable with Tab")
    pg.keyboard.press("Enter")
    pg.wait_for_function("document.activeElement.id === 'plot-control'")
    assert "job=" in pg.evaluate("location.hash")  # the page's own hash (reopen the job on reload) is kept
    top = pg.evaluate("document.getElementById('plot-control').getBoundingClientRect().top")
    assert 0 <= top < VIEWPORT["height"] - 200
    page.shot("29_keyboard_jump_to_thrust")


W3_VALUES = [1, 3, 7, 12, 20]  # thesis Figs 5.4-5.8: the node-only case study in the control weight w3


def test_w3_case_study_as_one_compare_figure(page, server):
    """The thesis' w3 study from the editor's sweep form: thrust histories per w3 and mean/max thrust vs w3."""
    pg = page.page
    pick_preset(pg, NODE_ONLY)
    pg.click("#tab-compare")
    pg.select_option("#sweep-path", "controller.weights.w3")
    pg.fill("#sweep-values", ", ".join(str(v) for v in W3_VALUES))
    with pg.expect_response(lambda r: r.url.endswith("/api/sweeps") and r.request.method == "POST") as resp:
        pg.click("#sweep-run")
    sweep_id = resp.value.json()["id"]
    pg.wait_for_function(
        "n => { const p = document.getElementById('compare-plot'); return p.dataset.rendered === 'true' && p.data.filter(t => t.xaxis === 'x').length === n; }",
        arg=len(W3_VALUES), timeout=120_000,
    )
    sweep = httpx.get(f"{server}/api/sweeps/{sweep_id}", timeout=10).json()
    children = [httpx.get(f"{server}/api/jobs/{j}/result", timeout=30).json() for j in sweep["job_ids"]]
    w3 = [p["controller.weights.w3"] for p in sweep["parameters"]]
    assert w3 == W3_VALUES and all(c["status"] == "succeeded" for c in children)
    info = plot_info(pg, "compare-plot")
    lines = [t["name"] for t in info["traces"][: len(W3_VALUES)]]
    assert lines == [f"w3 = {v}" for v in W3_VALUES]
    assert info["titles"]["yaxis"] == "|F| thrust [N]" and info["titles"]["xaxis"] == "t [min]"
    assert info["titles"]["xaxis2"].startswith("controller.weights.w3") and info["titles"]["yaxis2"] == "mean and max thrust [N]"
    for v, child in zip(W3_VALUES, children):
        assert trace_data(pg, "compare-plot", f"w3 = {v}")["y"] == pytest.approx(child["thrust_N"], rel=1e-12)
    mean = trace_data(pg, "compare-plot", "mean thrust [N]")
    peak = trace_data(pg, "compare-plot", "max thrust [N]")
    assert mean["x"] == W3_VALUES and peak["x"] == W3_VALUES
    assert mean["y"] == pytest.approx([c["thrust_mean_N"] for c in children], rel=1e-12)
    assert peak["y"] == pytest.approx([c["thrust_max_N"] for c in children], rel=1e-12)
    # a heavier control weight buys less thrust (thesis §5.1): both curves fall monotonically
    assert all(a > b for a, b in zip(mean["y"], mean["y"][1:])) and all(a > b for a, b in zip(peak["y"], peak["y"][1:]))
    assert all(m < p for m, p in zip(mean["y"], peak["y"]))
    assert "mean and max thrust [N] vs controller.weights.w3" in pg.inner_text("#compare-title")
    assert clipped_texts(pg, "compare-plot") == []
    assert pg.locator("#compare-table tbody tr").count() == len(W3_VALUES)
    pg.locator("#compare-card").scroll_into_view_if_needed()
    page.shot("30_w3_case_study_compare")
    pg.locator("#compare-card").screenshot(path=str(page.artifacts / "31_w3_case_study_figure.png"))
    pg.click("#tab-results")
    assert not page.errors
