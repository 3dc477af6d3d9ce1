"""Every control preset runs (shortened) to a converged result."""

from pathlib import Path

import pytest

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job

PRESETS = sorted(p.stem for p in (Path(__file__).parents[2] / "data" / "presets").glob("*.json")
                 if load_preset(p.stem).get("kind") == "control")


def test_the_control_presets_are_found():
    assert len(PRESETS) >= 20


@pytest.mark.parametrize("name", PRESETS)
def test_control_preset_runs_short(name):
    spec = load_preset(name)
    spec["duration_days"] = min(spec["duration_days"], 0.12)
    c = spec["controller"]
    if c.get("initial_correction_s"):
        c["initial_correction_s"] = min(c["initial_correction_s"], 0.5 * spec["duration_days"] * 86400.0)
    res = run_job(spec)
    assert res["status"] == "succeeded", res["status"]
    assert all(a["converged"] for a in res["arcs"]) and res["dv_ms"] >= 0
