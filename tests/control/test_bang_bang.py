"""Beyond the thesis (§7): constant-thrust on/off (minimum-fuel) Controller A with a thrust cap in N."""

import numpy as np
import pytest

from orbitdeck.control import cost as C
from orbitdeck.control.controllers import bang_bang_epsilons
from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job
from orbitdeck.jobs.specs import SpecError, parse_spec

CAP_N = 0.5


def _spec(eps=1e-2):
    spec = load_preset("thesis-table-5.1-node-only")
    spec["controller"].update({"solver": "stm", "thrust_profile": "bang-bang", "thrust_max_N": CAP_N,
                               "bang_bang_epsilon": eps})
    spec["controller"]["weights"]["w3"] = 3e-4
    return spec


@pytest.mark.parametrize("kw", [dict(), dict(u_max_kms2=3e-7), dict(u_max_kms2=5e-7, bang_bang_eps=0.05)])
def test_control_jacobian_matches_finite_differences(kw):
    cp = C.make_params(w3=3e-4 if "bang_bang_eps" in kw else 1.0, u_scale=1000.0, **kw)
    D = np.empty((3, 3))
    rng = np.random.default_rng(1)
    u_p, u_m = np.empty(3), np.empty(3)
    for _ in range(30):
        lam = rng.normal(size=3) * (0.4 if "bang_bang_eps" in kw else 1.0)
        C.control_jacobian(lam, cp, D)
        fd = np.empty((3, 3))
        for j in range(3):
            lp, lm = lam.copy(), lam.copy()
            lp[j] += 1e-7
            lm[j] -= 1e-7
            C.optimal_control(lp, cp, u_p)
            C.optimal_control(lm, cp, u_m)
            fd[:, j] = (u_p - u_m) / 2e-7
        assert np.abs(D - fd).max() <= 1e-5 * np.abs(fd).max() + 1e-20


def test_bang_bang_node_control_switches_between_off_and_the_cap():
    res = run_job(_spec())
    assert res["status"] == "succeeded"
    thrust = np.asarray(res["thrust_N"])
    assert thrust.max() <= CAP_N * (1 + 1e-12)
    assert res["thrust_on_fraction"] > 0.2 and res["thrust_off_fraction"] > 0.2
    assert res["thrust_on_fraction"] + res["thrust_off_fraction"] > 0.95   # on/off, a thin ramp between
    # Pontryagin: on where the switching function |λ_v|/(w3 s) − 1 > ε, off where < −ε
    S = np.linalg.norm(np.asarray(res["costates"])[:, 3:6], axis=1) / (3e-4 * 1000.0) - 1.0
    assert np.all(thrust[S > 1e-2] >= CAP_N * (1 - 1e-9))
    assert np.all(thrust[S < -1e-2] == 0.0)
    # it still turns the node the Sun-synchronous way (thesis ≈ +0.03° in 0.03 day)
    assert 0.02 < res["summary"]["node_change_deg"] < 0.045
    # Δv = cap/mass × time on (the thrust is either off or at the cap)
    t = np.asarray(res["t_s"])
    dv_on = np.trapezoid(thrust, t) / 1000.0
    assert res["dv_ms"] == pytest.approx(dv_on, rel=2e-2)


def test_bang_bang_solution_converges_as_the_smoothing_shrinks():
    a, b = run_job(_spec(4e-2)), run_job(_spec(1e-2))
    assert abs(a["dv_ms"] - b["dv_ms"]) < 0.05 * b["dv_ms"]
    assert bang_bang_epsilons(1e-2) == [1.0, 0.25, 0.0625, 0.015625, 0.01]


def test_bang_bang_needs_a_thrust_level_and_an_a_mode():
    spec = _spec()
    del spec["controller"]["thrust_max_N"]
    with pytest.raises(SpecError) as e:
        parse_spec(spec)
    assert e.value.errors[0]["loc"] == "controller.thrust_max_N"
    spec = load_preset("thesis-fig-5.22-50-day")
    spec["controller"].update({"thrust_profile": "bang-bang", "thrust_max_N": 1.0})
    with pytest.raises(SpecError) as e:
        parse_spec(spec)
    assert e.value.errors[0]["loc"] == "controller.thrust_profile"
