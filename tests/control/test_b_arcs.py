"""Controller B arcs in scheduled runs: targets they can reach in their window (see controllers)."""

import numpy as np

from orbitdeck.control import cost as C
from orbitdeck.control.controllers import ControllerBPlane, atol_vector, controllable_rows
from orbitdeck.control.shooting import solve_arc
from orbitdeck.jobs.kinds.control import control_settings
from orbitdeck.jobs.kinds.propagate import force_model_for, initial_rotating_state
from orbitdeck.jobs.specs import parse_spec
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


def _fig_4_1(target: str, i_deg: float = 75.0) -> dict:
    spec = load_preset("thesis-fig-4.1-15deg-correction")
    spec["initial"]["elements"]["i_deg"] = i_deg
    spec["controller"]["terminal"] = {"target": target}
    return run_job(spec)


def _energy(res) -> float:
    """∫|u|² dt [km²/s³], the cost Controller B minimizes (w3 s² times it), by the trapezoid rule."""
    u = np.asarray(res["u_rotating_kms2"])
    return float(np.trapezoid((u * u).sum(axis=1), res["t_s"]))


def test_plane_only_b_corrects_15_degrees_in_144_minutes_cheaper_than_full_state():
    """Thesis Fig 4.1 with only (i, Ω) prescribed at tf: the target continuation reaches the plane, and a
    less constrained target cannot cost more (its feasible set contains the full-state target)."""
    full, plane = _fig_4_1("full-state"), _fig_4_1("plane")
    assert full["status"] == plane["status"] == "succeeded"
    arc = plane["arcs"][0]
    assert arc["converged"] and arc["residual_history"][-1] <= 1.0
    assert arc["continuation"] and arc["continuation"][-1] == {"s": 1.0, "iterations": arc["continuation"][-1][
        "iterations"], "converged": True}
    # the orbit plane at tf is the polar Sun-synchronous one (tolerance 1e-7°)
    assert abs(plane["inclination_error_deg"][-1]) < 1e-6 and abs(plane["node_error_deg"][-1]) < 1e-6
    assert abs(plane["elements"]["i_deg"][0] - 75.0) < 0.5
    # the minimized cost is lower, and so is Δv here (Δv ≤ is not guaranteed for the energy cost in general)
    assert _energy(plane) < _energy(full)
    assert plane["dv_ms"] <= full["dv_ms"]
    # impulsive lower bound for a 15° plane change at the orbit's speed
    v_ms = 1000.0 * np.sqrt(4902.8 / 1837.4)
    assert 2 * v_ms * np.sin(np.radians(7.5)) < plane["dv_ms"]


def test_plane_only_b_converges_where_direct_newton_fails():
    """20° in 144 minutes: Newton from λ(t0) = 0 (8 unknowns: λ(t0), ν) stalls; the target continuation converges."""
    spec = load_preset("thesis-fig-4.1-15deg-correction")
    spec["initial"]["elements"]["i_deg"] = 70.0
    spec["controller"]["terminal"] = {"target": "plane"}
    model = parse_spec(spec)
    fm = force_model_for(model)
    x0 = initial_rotating_state(model, fm)
    st = control_settings(model, fm, x0)
    cp = st.cp.copy()
    cp[C.CP_W1] = cp[C.CP_W2] = 0.0
    m = fm.model[:5] + (cp,)
    tau = float(np.sqrt(1837.4**3 / fm.mu))
    direct = solve_arc(ControllerBPlane(cp, tau, st.residual_rel, st.residual_abs_kms2, st.plane_tol_rad, 8640.0),
                       m, 0.0, 8640.0, x0, np.zeros(0), "stm", 12, st.rtol, atol_vector(st, cp))
    assert not direct.converged
    res = run_job(spec)
    assert res["status"] == "succeeded", res["status"]
    steps = res["arcs"][0]["continuation"]
    assert steps[-1]["s"] == 1.0 and steps[-1]["converged"]
    assert abs(res["inclination_error_deg"][-1]) < 1e-6 and abs(res["node_error_deg"][-1]) < 1e-6
    assert _energy(res) < _energy(_fig_4_1("full-state", i_deg=70.0))
