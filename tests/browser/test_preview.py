"""The live preview of the scenario being edited (issue 6 §4, "a live view for the scenario being
edited"): a two-body conic drawn in the browser from the editor's fields, checked against the
geometry of the entered elements / state, redrawn on every change without asking the service."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.browser.helpers import clipped_texts, pick_preset

MU = 4902.801056  # LP165P GM, km^3/s^2
R_MOON = 1737.4
OMEGA_MOON = 2.661699e-6  # rad/s


@pytest.fixture(scope="module")
def page(editor):
    """This module's own editor page (conftest's module-scoped ``editor``)."""
    return editor


def orbit_points(pg) -> np.ndarray:
    xyz = pg.evaluate("(() => { const t = document.getElementById('preview-plot').data.find(t => t.name === 'initial orbit (two-body)'); return [t.x, t.y, t.z]; })()")
    return np.array(xyz).T


def marker(pg, name: str) -> np.ndarray:
    return np.array(pg.evaluate(f"(() => {{ const t = document.getElementById('preview-plot').data.find(t => t.name === '{name}'); return [t.x[0], t.y[0], t.z[0]]; }})()"))


def redrawn_after(pg, action) -> None:
    """Runs ``action`` and waits until the preview shows it (the latest edit drawn)."""
    version = pg.get_attribute("#preview-plot", "data-version")
    action()
    pg.wait_for_function("v => { const p = document.getElementById('preview-plot'); return p.dataset.pending === 'false' && p.dataset.version !== v; }", arg=version)


def geometry(points: np.ndarray) -> dict:
    r = np.linalg.norm(points, axis=1)
    n = np.cross(points[0], points[len(points) // 4])
    n /= np.linalg.norm(n)
    node = np.cross([0.0, 0.0, 1.0], n)  # ascending node direction
    return {"rmin": r.min(), "rmax": r.max(), "i_deg": math.degrees(math.acos(n[2])),
            "raan_deg": math.degrees(math.atan2(node[1], node[0])) % 360.0}


def test_preview_is_shown_for_the_scenario_being_edited(page):
    pg = page.page
    pick_preset(pg, "thesis-table-3.1-20d-10x10")
    assert pg.get_attribute("#tab-preview", "aria-selected") == "true"  # no result open yet: the preview is the view
    pg.wait_for_selector("#preview-plot[data-rendered=true]", state="attached")
    a, e = float(pg.input_value('input[name="initial.elements.a_km"]')), float(pg.input_value('input[name="initial.elements.e"]'))
    g = geometry(orbit_points(pg))
    assert g["rmin"] == pytest.approx(a * (1 - e), rel=1e-9) and g["rmax"] == pytest.approx(a * (1 + e), rel=1e-9)
    assert g["i_deg"] == pytest.approx(float(pg.input_value('input[name="initial.elements.i_deg"]')), abs=1e-6)
    types = pg.evaluate("document.getElementById('preview-plot').data.map(t => t.type)")
    assert "surface" in types and "scatter3d" in types  # the Moon sphere and the orbit
    assert f"{(a * (1 - e) - R_MOON):.4g}" in pg.inner_text("#preview-facts").replace(",", "")
    page.shot("40_preview_initial_orbit")
    assert not page.errors


def test_preview_follows_element_edits_without_the_service(page):
    pg = page.page
    requests = []
    # the editor's debounced dry run (POST /api/jobs/validate) checks the spec as it changes; the preview needs nothing
    pg.on("request", lambda r: requests.append(r.url) if "/api/" in r.url and not r.url.endswith("/api/jobs/validate") else None)
    redrawn_after(pg, lambda: pg.fill('input[name="initial.elements.i_deg"]', "30"))
    redrawn_after(pg, lambda: pg.fill('input[name="initial.elements.raan_deg"]', "120"))
    redrawn_after(pg, lambda: pg.fill('input[name="initial.elements.a_km"]', "3000"))
    redrawn_after(pg, lambda: pg.fill('input[name="initial.elements.e"]', "0.3"))
    g = geometry(orbit_points(pg))
    assert g["i_deg"] == pytest.approx(30.0, abs=1e-6) and g["raan_deg"] == pytest.approx(120.0, abs=1e-6)
    assert g["rmin"] == pytest.approx(2100.0, rel=1e-9) and g["rmax"] == pytest.approx(3900.0, rel=1e-9)
    # the spacecraft sits at ν from periapsis, at the conic's radius p / (1 + e cos ν)
    nu = math.radians(float(pg.input_value('input[name="initial.elements.nu_deg"]')))
    sc, peri = marker(pg, "spacecraft at the epoch"), marker(pg, "periapsis")
    assert np.linalg.norm(sc) == pytest.approx(3000 * (1 - 0.09) / (1 + 0.3 * math.cos(nu)), rel=1e-9)
    assert np.linalg.norm(peri) == pytest.approx(2100.0, rel=1e-9)
    period_min = 2 * math.pi * math.sqrt(3000.0**3 / MU) / 60
    assert f"{period_min:.5g} min" in pg.inner_text("#preview-facts")
    assert requests == []  # drawn in the page: no server round-trip
    page.shot("41_preview_after_edits")
    assert clipped_texts(pg, "preview-plot") == []


def test_preview_of_a_cartesian_state_in_the_rotating_frame(page):
    pg = page.page
    pg.click('input[type=radio][value="cartesian"]')
    r0 = R_MOON + 100.0
    v_circ = math.sqrt(MU / r0)
    for k, (rk, vk) in enumerate(zip([r0, 0, 0], [0, v_circ, 0])):
        pg.fill(f'input[name="initial.cartesian.r_km[{k}]"]', str(rk))
        pg.fill(f'input[name="initial.cartesian.v_kms[{k}]"]', str(vk))
    redrawn_after(pg, lambda: pg.select_option('select[name="initial.frame"]', '"inertial"'))
    g = geometry(orbit_points(pg))
    assert g["rmin"] == pytest.approx(r0, rel=1e-9) and g["rmax"] == pytest.approx(r0, rel=1e-9)  # circular
    assert g["i_deg"] == pytest.approx(0.0, abs=1e-6)  # equatorial
    # the same numbers as a rotating-frame state: the inertial speed gains ω_m r, so the orbit rises at apoapsis (vis-viva)
    redrawn_after(pg, lambda: pg.select_option('select[name="initial.frame"]', '"rotating"'))
    v_in = v_circ + OMEGA_MOON * r0
    a = 1.0 / (2.0 / r0 - v_in**2 / MU)
    g = geometry(orbit_points(pg))
    assert g["rmin"] == pytest.approx(r0, rel=1e-9) and g["rmax"] == pytest.approx(2 * a - r0, rel=1e-9)
    page.shot("42_preview_cartesian_rotating")
    # an impossible state is named, not drawn
    pg.fill('input[name="initial.cartesian.v_kms[1]"]', str(2.0 * v_circ))
    pg.wait_for_function("(() => { const p = document.getElementById('preview-plot'); return p.dataset.pending === 'false' && p.dataset.state === 'error'; })()")
    assert "escape trajectory" in pg.inner_text("#preview-message")
    assert not page.errors
