"""The Adams (LSODA) choice agrees with the compiled DOP853 on the same physics."""

import numpy as np

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job


def test_adams_and_dop853_agree_over_a_day():
    spec = load_preset("thesis-table-3.1-20d-25x25")
    spec["duration_days"] = 1.0
    a = run_job(spec)
    spec["integrator"]["method"] = "adams"
    b = run_job(spec)
    assert b["status"] == "succeeded" and b["spec"]["integrator"]["method"] == "adams"
    ra, rb = np.array(a["r_inertial_km"]), np.array(b["r_inertial_km"])
    assert ra.shape == rb.shape
    assert np.abs(ra - rb).max() < 1e-3  # km: two different integrators at rtol 1e-12
    ea = [e["t_s"] for e in a["events"] if e["type"] == "latitude"]
    eb = [e["t_s"] for e in b["events"] if e["type"] == "latitude"]
    assert len(ea) == len(eb) > 20 and np.abs(np.array(ea) - np.array(eb)).max() < 1e-3


def test_adams_stops_at_impact():
    spec = load_preset("thesis-table-3.1-20d-2x0")
    spec["duration_days"] = 0.2
    spec["integrator"]["method"] = "adams"
    spec["initial"] = {"frame": "rotating", "cartesian": {"r_km": [1800.0, 0.0, 0.0], "v_kms": [-0.5, 0.3, 0.0]}}
    res = run_job(spec)
    assert res["status"].startswith("impact at t = ")
    assert res["events"][-1]["type"] == "impact"
