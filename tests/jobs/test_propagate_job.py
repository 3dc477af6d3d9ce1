"""The propagate job through the spec contract, the runner and the CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest

from orbitdeck.jobs.presets import list_presets, load_preset
from orbitdeck.jobs.runner import run_job
from orbitdeck.jobs.specs import SpecError, parse_spec

BASE = {
    "kind": "propagate", "epoch": "2007-03-01T00:00:00Z", "duration_days": 0.2,
    "initial": {"frame": "inertial", "elements": {"a_km": 1837.4, "e": 0.0013, "i_deg": 90, "raan_deg": 45,
                                                  "argp_deg": 45, "nu_deg": 0}},
    "gravity": {"model": "LP165P", "degree": 10, "order": 10},
    "perturbations": {"earth": True, "sun": True, "ephemeris": "de421"},
    "integrator": {"rtol": 1e-12, "atol_km": 1e-9}, "output_step_s": 600,
}


def _with(path, value, spec=None):
    spec = json.loads(json.dumps(spec or BASE))
    node = spec
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[k]
    if value is _DELETE:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return spec


_DELETE = object()


@pytest.mark.parametrize("path,value,loc,needle", [
    ("initial.elements.e", 1.2, "initial.elements.e", "less than 1"),
    ("initial.elements.e", 0.1, "initial.elements", "below the lunar surface"),
    ("gravity.degree", 200, "gravity", "allowed 0..165"),
    ("gravity.order", 30, "gravity", "exceeds degree"),
    ("duration_days", -1, "duration_days", "greater than 0"),
    ("gravity.model", "XYZ", "gravity", "unknown gravity model"),
    ("perturbations.ephemeris", "de440", "perturbations.ephemeris", "de421"),
    ("bogus", 1, "bogus", "unknown field"),
    ("epoch", "yesterday", "epoch", "ISO 8601"),
])
def test_invalid_specs_name_field_value_and_range(path, value, loc, needle):
    with pytest.raises(SpecError) as err:
        parse_spec(_with(path, value))
    first = err.value.errors[0]
    assert first["loc"] == loc
    assert needle in first["msg"]


def test_unknown_kind_is_refused():
    with pytest.raises(SpecError) as err:
        parse_spec(_with("kind", "teleport"))
    assert err.value.errors[0]["loc"] == "kind"


def test_result_contract_and_physics_sanity():
    res = run_job(BASE)
    assert res["status"] == "succeeded"
    n = len(res["t_s"])
    assert n == len(np.arange(0.0, 0.2 * 86400, 600)) + 1  # the step grid plus the end time
    for key in ("r_inertial_km", "v_inertial_kms", "r_rotating_km", "periapsis_alt_km"):
        assert len(res[key]) == n
    el = res["elements"]
    assert el["a_km"][0] == pytest.approx(1837.4, rel=1e-9)
    assert el["i_deg"][0] == pytest.approx(90.0, abs=1e-9)
    assert el["raan_deg"][0] == pytest.approx(45.0, abs=1e-9)
    # inertial and rotating positions coincide at the epoch (thesis Appendix B)
    assert np.allclose(res["r_inertial_km"][0], res["r_rotating_km"][0])
    assert any(e["type"] == "latitude" for e in res["events"]) and any(e["type"] == "pole" for e in res["events"])
    assert res["stats"]["steps"] > 0 and res["stats"]["rhs_evaluations"] > 12 * res["stats"]["steps"]
    # the rotating-frame node drifts at −ω_m relative to the inertial one
    d = (res["elements"]["raan_deg"][-1] - res["raan_rotating_deg"][-1]) % 360.0
    assert d == pytest.approx(np.degrees(2.661699e-6 * res["t_s"][-1]), abs=1e-6)


def test_equator_crossings_alternate_and_are_on_the_equator():
    res = run_job(_with("duration_days", 0.5))
    eq = [e for e in res["events"] if e["type"] == "latitude"]
    assert len(eq) >= 10
    assert all(a["direction"] != b["direction"] for a, b in zip(eq, eq[1:]))
    period = 2 * np.pi * np.sqrt(1837.4**3 / 4902.801056)
    gaps = np.diff([e["t_s"] for e in eq])
    assert np.allclose(gaps, period / 2, rtol=0.02)


def test_impact_ends_the_job_with_a_status():
    spec = _with("initial", {"frame": "rotating", "cartesian": {"r_km": [1800.0, 0.0, 0.0], "v_kms": [-0.5, 0.3, 0.0]}})
    res = run_job(spec)
    assert res["status"].startswith("impact at t = ")
    assert np.linalg.norm(res["r_rotating_km"][-1]) >= 1737.4
    assert res["events"][-1]["type"] == "impact"


@pytest.mark.parametrize("name", [p["name"] for p in list_presets() if p["kind"] == "propagate"])
def test_every_propagate_preset_runs_a_short_version(name):
    spec = load_preset(name)
    spec["duration_days"] = 0.05
    res = run_job(spec)
    assert res["status"] == "succeeded" and len(res["t_s"]) >= 2


def test_cli_exit_code_2_on_invalid_spec(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(_with("initial.elements.e", 1.5)))
    p = subprocess.run([sys.executable, "-m", "orbitdeck", "run", str(bad)], capture_output=True, text=True)
    assert p.returncode == 2
    assert "initial.elements.e" in p.stderr and "1.5" in p.stderr


def test_cli_runs_a_preset_with_override(tmp_path):
    out = tmp_path / "r.json"
    p = subprocess.run([sys.executable, "-m", "orbitdeck", "run", "--preset", "thesis-table-3.1-20d-2x0",
                        "--set", "duration_days=0.02", "--out", str(out), "--quiet"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    res = json.loads(out.read_text())
    assert res["status"] == "succeeded" and res["spec"]["gravity"]["degree"] == 2
