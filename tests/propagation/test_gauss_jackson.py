"""The fixed-step Gauss-Jackson integrator against the analytic Kepler orbit, a tight DOP853 on J2 and
25x25 fields, DOP853's events, and the Jacobi integral; and its choice through the job spec."""

from types import SimpleNamespace

import numpy as np
import pytest
from kepler_rhs import kepler_rhs

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job
from orbitdeck.jobs.specs import SpecError, parse_spec
from orbitdeck.physics.dynamics import build_force_model, jacobi_integral
from orbitdeck.physics.elements import elements_to_cartesian
from orbitdeck.physics.gravity.models import model_path
from orbitdeck.propagation.events import EventConfig
from orbitdeck.propagation.gauss_jackson import propagate_gauss_jackson
from orbitdeck.propagation.gauss_jackson_coefficients import position_series, velocity_series
from orbitdeck.propagation.propagate import propagate

MU = 4902.801056
LP = str(model_path("LP165P"))
JD = 2454160.50075446
DAY = 86400.0


def _point_mass_model():
    z = np.zeros((1, 1))
    return SimpleNamespace(model=(np.array([MU]), np.zeros(1, dtype=np.int64), z, z, z, np.zeros(1)))


def _kepler_state(a, e, i, raan, argp, M):
    """Analytic two-body state at mean anomaly M (Kepler's equation by Newton's method)."""
    E = M
    for _ in range(30):
        E -= (E - e * np.sin(E) - M) / (1.0 - e * np.cos(E))
    nu = 2.0 * np.arctan2(np.sqrt(1 + e) * np.sin(E / 2), np.sqrt(1 - e) * np.cos(E / 2))
    r, v = elements_to_cartesian(a, e, i, raan, argp, nu, MU)
    return np.concatenate([r, v])


def _thesis_orbit(fm):
    r, v = elements_to_cartesian(1837.4, 0.0013, np.pi / 2, np.radians(45), np.radians(45), 0.0, fm.mu)
    r, v = fm.inertial_to_rotating(0.0, r, v)
    return np.concatenate([r[0], v[0]])


def test_series_are_the_known_gauss_jackson_corrections():
    """The operator series reproduce Euler-Maclaurin's −1/12, 1/720 and Störmer's 1/12, −1/240."""
    assert [float(c) for _, c in velocity_series()[:2]] == [-1 / 12, 1 / 720]
    assert [float(c) for _, c in position_series()[:2]] == [1 / 12, -1 / 240]


@pytest.mark.parametrize("corrector,steps_per_rev", [("pec", 300), ("pece", 200)])  # the defaults' 20 s : 30 s
def test_kepler_orbit_matches_the_analytic_solution(corrector, steps_per_rev):
    a, e = 2200.0, 0.15
    n = np.sqrt(MU / a**3)
    T = 2 * np.pi / n
    y0 = _kepler_state(a, e, 1.2, 0.3, 0.5, 0.0)
    t_out = np.linspace(0.0, 10 * T, 37)
    traj = propagate_gauss_jackson(_point_mass_model(), 0.0, y0, t_out[-1], t_out, step_s=T / steps_per_rev, rhs=kepler_rhs,
                                   events=EventConfig(latitudes_deg=[], poles=False, impact_radius_km=1000.0),
                                   corrector=corrector)
    truth = np.array([_kepler_state(a, e, 1.2, 0.3, 0.5, n * t) for t in t_out])
    assert traj.status == "succeeded" and len(traj.t) == len(t_out)
    err = np.abs(traj.y[:, :3] - truth[:, :3]).max()
    assert err < 1e-8  # km after 10 revolutions of an e = 0.15 orbit
    # and the error grows at the method's high order when the step doubles (2^8 = 256)
    coarse = propagate_gauss_jackson(_point_mass_model(), 0.0, y0, t_out[-1], t_out, step_s=2 * T / steps_per_rev, rhs=kepler_rhs,
                                     events=EventConfig(latitudes_deg=[], poles=False, impact_radius_km=1000.0),
                                     corrector=corrector)
    err_coarse = np.abs(coarse.y[:, :3] - truth[:, :3]).max()
    assert err_coarse > 100 * err


@pytest.mark.parametrize("degree,order,days,step_s,tol_km,corrector", [
    (2, 0, 2.0, 30.0, 2e-8, "pece"), (25, 25, 1.0, 30.0, 5e-7, "pece"),
    (2, 0, 2.0, 20.0, 2e-8, "pec"), (25, 25, 1.0, 20.0, 5e-7, "pec")])
def test_matches_a_tight_dop853(degree, order, days, step_s, tol_km, corrector):
    fm = build_force_model(LP, degree, order, JD, days * DAY, False, False, "de421", "mean")
    y0 = _thesis_orbit(fm)
    t_out = np.arange(0.0, days * DAY + 1.0, 997.0)  # most outputs fall between nodes: dense output
    ref = propagate(fm, 0.0, y0, t_out[-1], t_out, rtol=1e-14, atol_km=1e-13)
    gj = propagate_gauss_jackson(fm, 0.0, y0, t_out[-1], t_out, step_s=step_s, corrector=corrector)
    assert gj.status == ref.status == "succeeded"
    assert np.abs(gj.y[:, :3] - ref.y[:, :3]).max() < tol_km
    assert np.abs(gj.y[:, 3:] - ref.y[:, 3:]).max() < tol_km * 1e-2
    per_step = 1.0 if corrector == "pec" else 2.0
    assert gj.rhs_evaluations < (per_step + 0.05) * days * DAY / step_s + 500


def test_pec_at_its_default_step_beats_pece_at_its_default():
    """The reason for the default (propagation/gauss_jackson.py): on the thesis orbit with LP165P 25x25, PEC at
    20 s is closer to a tight DOP853 than PECE at 30 s, with fewer evaluations."""
    fm = build_force_model(LP, 25, 25, JD, 3 * DAY, False, False, "de421", "mean")
    y0 = _thesis_orbit(fm)
    t_out = np.linspace(0.0, 3 * DAY, 13)
    ref = propagate(fm, 0.0, y0, t_out[-1], t_out, rtol=5e-15, atol_km=1e-13)
    pec = propagate_gauss_jackson(fm, 0.0, y0, t_out[-1], t_out)
    pece = propagate_gauss_jackson(fm, 0.0, y0, t_out[-1], t_out, corrector="pece")
    err = {name: np.abs(tr.y[:, :3] - ref.y[:, :3]).max() for name, tr in (("pec", pec), ("pece", pece))}
    assert err["pec"] < err["pece"] and pec.rhs_evaluations < 0.8 * pece.rhs_evaluations


@pytest.mark.parametrize("corrector", ["pec", "pece"])
def test_events_match_dop853(corrector):
    fm = build_force_model(LP, 10, 10, JD, 1.0 * DAY, True, True, "de421", "mean")
    y0 = _thesis_orbit(fm)
    ev = EventConfig(latitudes_deg=[0.0, 45.0, -60.0], poles=True, rotating_nodes_deg=[45.0, 90.0])
    t_out = np.array([0.0, DAY])
    ref = propagate(fm, 0.0, y0, DAY, t_out, rtol=1e-13, atol_km=1e-12, events=ev)
    gj = propagate_gauss_jackson(fm, 0.0, y0, DAY, t_out, step_s=30.0, events=ev, corrector=corrector)
    kinds = lambda tr: [(e["type"], e["value_deg"]) for e in tr.events]  # noqa: E731
    assert len(ref.events) > 40 and kinds(gj) == kinds(ref)
    dt = np.abs(np.array([e["t_s"] for e in gj.events]) - np.array([e["t_s"] for e in ref.events]))
    assert dt.max() < 1e-6  # s


def test_impact_is_a_terminal_event():
    fm = build_force_model(LP, 2, 0, JD, 0.2 * DAY, False, False, "de421", "mean")
    y0 = np.array([1800.0, 0.0, 0.0, -0.5, 0.3, 0.0])
    t_out = np.linspace(0.0, 0.2 * DAY, 100)
    ref = propagate(fm, 0.0, y0, t_out[-1], t_out, rtol=1e-13, atol_km=1e-12)
    gj = propagate_gauss_jackson(fm, 0.0, y0, t_out[-1], t_out, step_s=5.0)
    assert gj.status.startswith("impact at t = ") and gj.events[-1]["type"] == "impact"
    assert abs(gj.t_final - ref.t_final) < 1e-3
    assert abs(np.linalg.norm(gj.y_final[:3]) - 1737.4) < 1e-6
    assert len(gj.t) == len(ref.t) and gj.t[-1] <= gj.t_final


@pytest.mark.parametrize("corrector", ["pec", "pece"])
def test_jacobi_integral_over_20_days(corrector):
    """Moon only, uniform rotation: C is kept to the DOP853 level (and breaks when the step is too coarse)."""
    fm = build_force_model(LP, 4, 4, JD, 20 * DAY, False, False, "de421", "mean")
    y0 = _thesis_orbit(fm)
    t_out = np.linspace(0, 20 * DAY, 101)
    gj = propagate_gauss_jackson(fm, 0.0, y0, t_out[-1], t_out, step_s=30.0, corrector=corrector)
    C = jacobi_integral(gj.y, fm.model)
    drift = np.abs(C - C[0]).max() / abs(C[0])
    assert gj.status == "succeeded" and drift < 5e-13
    coarse = propagate_gauss_jackson(fm, 0.0, y0, t_out[-1], t_out, step_s=110.0, corrector=corrector)
    assert np.abs(jacobi_integral(coarse.y, fm.model) - C[0]).max() / abs(C[0]) > 10 * drift


def test_job_runs_gauss_jackson_and_agrees_with_dop853():
    spec = load_preset("thesis-table-3.1-20d-25x25")
    spec["duration_days"] = 0.5
    a = run_job(spec)
    spec["integrator"] = {"method": "gauss_jackson", "step_s": 30}
    b = run_job(spec)
    assert b["status"] == "succeeded" and b["spec"]["integrator"]["method"] == "gauss_jackson"
    assert np.abs(np.array(a["r_inertial_km"]) - np.array(b["r_inertial_km"])).max() < 1e-4
    ea = [e["t_s"] for e in a["events"]]
    eb = [e["t_s"] for e in b["events"]]
    assert len(ea) == len(eb) > 10 and np.abs(np.array(ea) - np.array(eb)).max() < 1e-3
    # a span shorter than the start (16 steps) is the DOP853 start alone
    spec["duration_days"] = 60.0 / DAY
    short = run_job(spec)
    assert short["status"] == "succeeded" and len(short["t_s"]) == 2


@pytest.mark.parametrize("integrator,needle", [
    ({"method": "gauss_jackson", "step_s": 200}, "steps per revolution"),
    ({"method": "gauss_jackson", "step_s": 0.1}, "allowed 0.5 <= step_s <= 600 s"),
    ({"method": "dop853", "step_s": 30}, "fixed step of method gauss_jackson"),
])
def test_step_is_validated(integrator, needle):
    spec = load_preset("thesis-table-3.1-20d-25x25")
    spec["integrator"] = integrator
    with pytest.raises(SpecError) as err:
        parse_spec(spec)
    assert err.value.errors[0]["loc"] == "integrator.step_s" and needle in err.value.errors[0]["msg"]


def test_corrector_is_validated_and_reported():
    spec = load_preset("thesis-table-3.1-20d-25x25")
    spec["integrator"] = {"method": "dop853", "corrector": "pec"}
    with pytest.raises(SpecError) as err:
        parse_spec(spec)
    assert err.value.errors[0]["loc"] == "integrator.corrector" and "corrector of method gauss_jackson" in \
        err.value.errors[0]["msg"]
    spec["integrator"] = {"method": "gauss_jackson", "corrector": "pecece"}
    with pytest.raises(SpecError) as err:
        parse_spec(spec)
    assert err.value.errors[0]["loc"] == "integrator.corrector" and "pece" in err.value.errors[0]["msg"]
    spec.update(duration_days=0.2, integrator={"method": "gauss_jackson"})
    assert run_job(spec)["stats"]["integrator"] == {"method": "gauss_jackson", "corrector": "pec", "step_s": 20.0}


def test_control_refuses_gauss_jackson():
    spec = load_preset("thesis-table-5.1-node-only")
    spec["integrator"] = {"method": "gauss_jackson"}
    with pytest.raises(SpecError) as err:
        parse_spec(spec)
    assert err.value.errors[0]["loc"] == "integrator.method"
