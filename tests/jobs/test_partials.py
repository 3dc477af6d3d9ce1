"""Live histories (jobs/partials.py) and the envelope decimation of plotted results (jobs/results.py):
the partial samples a running job records are the final result's own samples (same keys, units and
values), and a decimated history keeps every column's extrema."""

from __future__ import annotations

import time

import numpy as np
import pytest

from orbitdeck.jobs import partials
from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.results import ResultFiles, downsample, keep_indices
from orbitdeck.jobs.runner import run_job

PROPAGATE = {
    "kind": "propagate", "epoch": "2007-03-01T00:00:00Z", "duration_days": 0.1,
    "initial": {"frame": "inertial", "elements": {"a_km": 1837.4, "e": 0.0013, "i_deg": 90, "raan_deg": 45,
                                                  "argp_deg": 45, "nu_deg": 0}},
    "gravity": {"model": "LP165P", "degree": 4, "order": 4},
    "perturbations": {"earth": True, "sun": True, "ephemeris": "analytic"},
    "integrator": {"rtol": 1e-10, "atol_km": 1e-8}, "output_step_s": 20,
}


def _recorded(spec, tmp_path, job_id):
    seen = []
    recorder = partials.PartialRecorder(lambda f, m="": seen.append((f, m)), tmp_path, job_id)
    recorder.phase("loading kernels")
    result = run_job(spec, recorder)
    live = partials.read_partial(tmp_path, job_id)
    first = partials.read_partial(tmp_path, job_id, since=live["next"] - 1)
    recorder.close()
    assert not partials.partial_path(tmp_path, job_id).exists()
    return result, live, first


def _at(result, t_s):
    idx = np.searchsorted(result["t_s"], t_s)
    assert np.array_equal(np.asarray(result["t_s"])[idx], t_s)  # the partial samples are output samples
    return idx


def test_partial_propagation_histories_are_the_results_samples(tmp_path):
    result, live, last = _recorded(PROPAGATE, tmp_path, "job-prop")
    assert [p["phase"] for p in live["phases"]] == ["loading kernels", "computing"]
    assert live["chunks"] >= 10 and live["next"] == live["chunks"]
    h = live["histories"]
    assert len(h["t_s"]) <= partials.PARTIAL_POINTS + 2 * live["chunks"]
    idx = _at(result, np.asarray(h["t_s"]))
    for key in ("a_km", "e", "i_deg", "raan_deg"):
        np.testing.assert_allclose(h["elements"][key], np.asarray(result["elements"][key])[idx], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(h["periapsis_alt_km"], np.asarray(result["periapsis_alt_km"])[idx], rtol=1e-12)
    # since=k returns only the chunks from k: here the last one, ending at the run's end
    assert last["chunks"] == 1 and last["histories"]["t_s"][-1] == result["t_s"][-1]


def test_partial_control_histories_are_the_results_samples(tmp_path):
    spec = load_preset("thesis-table-5.1-node-only")
    result, live, _ = _recorded(spec, tmp_path, "job-ctrl")
    h = live["histories"]
    assert live["chunks"] == len(result["arcs"])  # one chunk per arc
    idx = _at(result, np.asarray(h["t_s"]))
    for key in ("thrust_N", "node_error_deg", "inclination_error_deg", "dv_cumulative_ms", "mass_kg"):
        np.testing.assert_allclose(h[key], np.asarray(result[key])[idx], rtol=1e-9, atol=1e-12, err_msg=key)
    report = partials.progress_report(live, "running", 0.5, "A-node arc 2, t = 0.015 d", now=live["phases"][-1]["wall"] + 4.0)
    assert report["text"] == "computing: arc 2 of ≈ 4" and report["eta_s"] == pytest.approx(4.0)


def test_envelope_keeps_every_columns_extrema():
    n = 400_000
    t = np.linspace(0.0, 365 * 86400.0, n)
    z = 100.0 * np.sin(2 * np.pi * t / 7080.0) * (1 + 0.2 * np.sin(t / 86400.0))
    z[123_457] = 250.0    # a spike between any stride's samples
    cols = np.column_stack([t, z, np.cos(t / 7080.0)])
    stride = keep_indices(n, 5000)
    assert np.abs(z[stride]).max() < 250.0
    kept = keep_indices(n, 5000, cols)
    assert len(kept) == 5000 and kept[0] == 0 and kept[-1] == n - 1
    assert np.abs(z[kept]).max() == np.abs(z).max() and z[kept].min() == z.min()
    assert np.all(np.diff(kept) > 0)


def test_file_and_memory_decimation_agree(tmp_path):
    n = 20_000
    t = np.arange(n, dtype=float)
    x = np.sin(t / 37.0) + (t == 7777) * 3.0
    result = {"t_s": t.tolist(), "r_rel_m": np.column_stack([x, -x, 0 * x]).tolist(), "name": "x"}
    files = ResultFiles(tmp_path)
    files.write("abc123", result)
    import orjson

    from_file = orjson.loads(files.downsampled_json("abc123", 1000))
    again = orjson.loads(files.downsampled_json("abc123", 1000))   # the kept rows cached next to the result
    in_memory = downsample(result, 1000)
    assert from_file["t_s"] == in_memory["t_s"] == again["t_s"]
    assert max(r[0] for r in from_file["r_rel_m"]) == pytest.approx(x.max())
    assert (files.folder("abc123") / "kept-1000.npy").exists()


def test_an_unwritable_results_folder_only_loses_the_live_histories(tmp_path):
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    seen = []
    recorder = partials.PartialRecorder(lambda f, m="": seen.append(f), blocked, "job-x")
    recorder.phase("loading kernels")
    recorder.partial({"t_s": np.arange(3.0)})
    recorder(0.5, "half")
    recorder.close()
    assert seen == [0.5] and partials.read_partial(blocked, "job-x")["histories"] is None


def test_start_up_removes_only_stale_partial_files(tmp_path):
    import os
    import time

    files = ResultFiles(tmp_path)
    (tmp_path / "partial").mkdir()
    dead, live = tmp_path / "partial" / "dead.jsonl", tmp_path / "partial" / "live.jsonl"
    dead.write_text("{}\n")
    live.write_text("{}\n")
    old = time.time() - 2 * 86400
    os.utime(dead, (old, old))
    assert files.remove_partial_writes() == 1
    assert not dead.exists() and live.exists()


def test_a_job_shorter_than_the_hold_records_nothing_and_a_longer_one_every_chunk_in_order(tmp_path):
    """hold_s: chunks of the job's first seconds wait unconverted; a job over by then converts none,
    a job that outlasts the hold records each held chunk, in order, as a recorder without a hold does."""
    calls = []

    def convert(t, y):
        calls.append(len(t))
        return {"t_s": t, "x_km": y[:, 0]}

    short = partials.PartialRecorder(lambda f, m="": None, tmp_path, "job-short", hold_s=60.0)
    conv = partials.converting(short, convert)
    for k in range(5):
        conv.partial(np.arange(3.0) + 3 * k, np.ones((3, 6)))
    assert calls == [] and partials.read_partial(tmp_path, "job-short")["histories"] is None
    short.close()

    chunks = [(np.arange(3.0) + 3 * k, np.full((3, 6), float(k))) for k in range(4)]
    plain = partials.PartialRecorder(lambda f, m="": None, tmp_path, "job-plain")
    held = partials.PartialRecorder(lambda f, m="": None, tmp_path, "job-held", hold_s=0.2)
    conv_plain, conv_held = partials.converting(plain, convert), partials.converting(held, convert)
    for t, y in chunks[:3]:
        conv_plain.partial(t, y)
        conv_held.partial(t, y)
    assert partials.read_partial(tmp_path, "job-held")["chunks"] == 0
    time.sleep(0.25)
    conv_plain.partial(*chunks[3])
    conv_held.partial(*chunks[3])
    a, b = partials.read_partial(tmp_path, "job-plain"), partials.read_partial(tmp_path, "job-held")
    assert a["chunks"] == b["chunks"] == 4 and a["histories"] == b["histories"]
    assert b["histories"]["t_s"] == list(np.arange(12.0)) and b["histories"]["x_km"] == [0.0] * 3 + [1.0] * 3 + [2.0] * 3 + [3.0] * 3
    plain.close()
    held.close()
