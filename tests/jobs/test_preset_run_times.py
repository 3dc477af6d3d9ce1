"""Every preset carries the compute time measured for it (benchmarks/preset_run_times.py --write),
served by GET /api/presets as expected_run_s with the machine and date it was measured on."""

from __future__ import annotations

import json

from orbitdeck.jobs.presets import list_presets, run_times_path


def test_every_preset_has_a_measured_run_time():
    record = json.loads(run_times_path().read_text())
    assert record["measured_on"] and record["date"] and record["code_version"]
    presets = list_presets()
    missing = [p["name"] for p in presets if p["expected_run_s"] is None]
    assert not missing, f"run benchmarks/preset_run_times.py --only NAME --write for {missing}"
    for p in presets:
        assert p["expected_run_s"] == record["seconds"][p["name"]] and p["expected_run_s"] > 0
        assert record["date"] in p["run_time_note"] and record["measured_on"] in p["run_time_note"]


def test_a_preset_without_a_measurement_says_so(tmp_path, monkeypatch):
    presets = tmp_path / "presets"
    presets.mkdir()
    (presets / "a.json").write_text(json.dumps({"kind": "propagate", "title": "A"}))
    (presets / "b.json").write_text(json.dumps({"kind": "propagate", "title": "B"}))
    (tmp_path / "preset_run_times.json").write_text(json.dumps(
        {"measured_on": "2 cores", "date": "2026-12-16", "code_version": "x", "seconds": {"a": 1.5}}))
    monkeypatch.setenv("ORBITDECK_DATA_DIR", str(tmp_path))
    by_name = {p["name"]: p for p in list_presets()}
    assert by_name["a"]["expected_run_s"] == 1.5 and "2026-12-16" in by_name["a"]["run_time_note"]
    assert by_name["b"]["expected_run_s"] is None and by_name["b"]["run_time_note"] == ""
