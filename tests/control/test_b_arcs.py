"""Controller B arcs in scheduled runs: targets they can reach in their window (see controllers)."""

import numpy as np

from orbitdeck.control.controllers import controllable_rows
from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job


def test_controllable_rows_per_window():
    assert controllable_rows("equator crossing") == (1,)   # inclination: di/dt ∝ cos θ ≈ 1 there
    assert controllable_rows("pole crossing") == ()        # inclination unsteerable, node not weighted: coast
    assert controllable_rows("initial correction") == (0, 1)


def _b_peaks(res):
    t = np.asarray(res["t_s"])
    thrust = np.asarray(res["thrust_N"])
    out = []
    for a in res["arcs"]:
        if a["mode"] == "B":
            s = (t >= a["t0_s"]) & (t <= a["t1_s"])
            out.append((a["t1_s"] - a["t0_s"], thrust[s].max() if s.any() else 0.0, a["dv_ms"]))
    return out


def test_run_ending_inside_a_b_window_does_not_spike():
    """Well-posed 50-day preset cut 0.16 day in, inside an equator window: the last B arc is solved to its
    window end, so its thrust is that of a whole window, not the same correction squeezed into the stub."""
    spec = load_preset("control-50-day-well-posed")
    spec["duration_days"] = 0.4
    spec["output_step_s"] = 20
    full = run_job(spec)
    b_full = [a for a in full["arcs"] if a["mode"] == "B"]
    first = b_full[0]
    spec["duration_days"] = (first["t0_s"] + 0.3 * (first["t1_s"] - first["t0_s"])) / 86400.0
    cut = run_job(spec)
    assert cut["status"] == "succeeded" and cut["arcs"][-1]["mode"] == "B"
    last = cut["arcs"][-1]
    assert last["t1_s"] - last["t0_s"] < 0.35 * (first["t1_s"] - first["t0_s"])
    peaks_full = _b_peaks(full)
    peak_cut = _b_peaks(cut)[-1][1]
    # the stub follows the whole-window solution: same thrust where they overlap (to solver tolerance)
    t_f, t_c = np.asarray(full["t_s"]), np.asarray(cut["t_s"])
    s = (t_c >= last["t0_s"])
    common = np.isin(t_f, t_c[s])
    assert np.allclose(np.asarray(cut["thrust_N"])[s][: common.sum()], np.asarray(full["thrust_N"])[common],
                       rtol=1e-3, atol=1e-4)
    assert peak_cut <= 1.001 * peaks_full[0][1]
    assert last["dv_ms"] < first["dv_ms"]


def test_scheduled_thesis_run_pole_b_coasts_with_controllable_target():
    """Inside the inclination-only window (β within 4° of 180° near 3.36-4.02 d) B over the poles coasts."""
    spec = load_preset("thesis-fig-5.22-50-day-controllable-B")
    spec["duration_days"] = 3.6
    res = run_job(spec)
    assert res["status"] == "succeeded"
    poles = [a for a in res["arcs"] if a["mode"] == "B" and any(
        m["reason"] == "pole crossing" and m["t0_s"] == a["t0_s"] for m in res["modes"])]
    assert poles, "the run reaches the first inclination-only window"
    assert all(a["dv_ms"] == 0.0 and a["iterations"] == 0 for a in poles)
    assert res["thrust_max_N"] < 10.0
