"""Receding-horizon LQR about the uncontrolled orbit against indirect shooting (thesis Table 5.1 case)."""

import numpy as np
import pytest

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job
from orbitdeck.jobs.specs import SpecError, parse_spec


def test_receding_lqr_matches_shooting_on_the_node_only_case_without_a_costate_guess():
    spec = load_preset("thesis-table-5.1-node-only")
    shoot = run_job(spec)
    spec["controller"].update({"solver": "receding-lqr", "lqr_replan_s": 900.0})
    lqr = run_job(spec)
    assert lqr["status"] == "succeeded" and lqr["arcs"][0]["iterations"] == 0
    us, ul = np.asarray(shoot["u_rotating_kms2"]), np.asarray(lqr["u_rotating_kms2"])
    scale = np.linalg.norm(us, axis=1).max()
    # the LQ expansion neglects λᵀ∂²f/∂x² and higher cost curvature: small, not zero
    assert 0 < np.abs(ul - us).max() < 5e-3 * scale
    assert lqr["summary"]["node_change_deg"] == pytest.approx(shoot["summary"]["node_change_deg"], abs=1e-4)
    assert lqr["dv_ms"] == pytest.approx(shoot["dv_ms"], rel=1e-3)
    # λ(tf) = 0 at the horizon end: the last control vanishes
    assert np.linalg.norm(ul[-1]) < 1e-6 * scale


def test_receding_lqr_refused_where_controller_b_is_needed():
    spec = load_preset("thesis-fig-5.22-50-day")
    spec["controller"]["solver"] = "receding-lqr"
    with pytest.raises(SpecError) as e:
        parse_spec(spec)
    assert e.value.errors[0]["loc"] == "controller.solver" and "allowed modes" in e.value.errors[0]["msg"]
