"""The shooting solver's economies change the work, not the answer: Δv left out of the step control in the
Newton iterates (no cap), chord steps with the Jacobian of the last integration with columns, warm first steps."""

from math import radians

import numpy as np
import pytest

from orbitdeck.control import cost as C
from orbitdeck.control import shooting as S
from orbitdeck.control.controllers import ControllerA, ControllerBFull, atol_vector
from orbitdeck.control.shooting import dv_feeds_back, integrate, solve_arc
from orbitdeck.control.simulation import ControlSettings
from tests.control.test_costates_and_shooting import SS, _model, _scenario


@pytest.fixture(scope="module")
def b_arc():
    """A converged full-state Controller B arc over an equator crossing, correcting a 0.05° node error: the normal
    thrust ∝ sin θ reverses at the equator, λ_v passes near zero and |u| has a kink there."""
    fm, x0 = _scenario(i=90.0, nu=-20.0, argp=0.0)
    cp = C.make_params(omega0_rad=radians(45.05), ss_rate_rad_s=SS, omega_m_rad_s=fm.omega, mu=fm.mu, w3=1.0,
                       u_scale=1000.0)
    m = fm.model[:5] + (cp,)
    atol = atol_vector(ControlSettings(None, cp), cp)
    prob = ControllerBFull(cp, fm.mu, 1e-5, 1e-8, 800.0)
    sol = solve_arc(prob, m, 0.0, 800.0, x0, np.zeros(0), "transition-matrix", 12, 1e-12, atol)
    assert sol.converged
    return fm, x0, m, cp, atol, sol


def test_dv_out_of_the_step_control_keeps_the_state_and_costates(b_arc):
    fm, x0, m, cp, atol, sol = b_arc
    assert not dv_feeds_back(cp)
    exact = integrate(m, 0.0, 800.0, x0, sol.z, np.zeros(0), False, 1e-12, atol)
    loose = integrate(m, 0.0, 800.0, x0, sol.z, np.zeros(0), False, 1e-12, atol, exact_dv=False)
    assert exact.dv_exact and not loose.dv_exact
    assert loose.rhs_evaluations < 0.5 * exact.rhs_evaluations      # the kink of |u| is not resolved
    np.testing.assert_allclose(loose.y_final[:3], exact.y_final[:3], rtol=0, atol=1e-8)      # km
    np.testing.assert_allclose(loose.y_final[3:6], exact.y_final[3:6], rtol=0, atol=1e-11)   # km/s
    lam = np.abs(exact.y_final[6:12]).max()
    np.testing.assert_allclose(loose.y_final[6:12], exact.y_final[6:12], rtol=0, atol=1e-8 * lam)
    # the same with the variational columns
    stm = integrate(m, 0.0, 800.0, x0, sol.z, np.zeros(0), True, 1e-12, atol, exact_dv=False)
    np.testing.assert_allclose(stm.y_final[:3], exact.y_final[:3], rtol=0, atol=1e-8)


def test_accepted_arc_integrates_dv_to_the_tolerance(b_arc):
    """With samples asked for, the accepted run is sampled and its Δv exact; with none, every run's Δv is exact."""
    fm, x0, m, cp, atol, ref = b_arc
    exact = integrate(m, 0.0, 800.0, x0, ref.z, np.zeros(0), False, 1e-12, atol)
    t_out = np.linspace(0.0, 800.0, 81)
    for samples in (np.zeros(0), t_out):
        sol = solve_arc(ControllerBFull(cp, fm.mu, 1e-5, 1e-8, 800.0), m, 0.0, 800.0, x0, samples, "stm", 12,
                        1e-12, atol)
        assert sol.converged and sol.run.dv_exact and len(sol.run.t_out) == len(samples)
        assert sol.run.y_final[12] == pytest.approx(exact.y_final[12], rel=1e-6)
        np.testing.assert_allclose(sol.run.y_final[:3], exact.y_final[:3], rtol=0, atol=2e-5)   # position tol 1e-5 km


def test_chord_steps_converge_to_the_newton_answer(full25, monkeypatch):
    """Uncapped: the stm solver takes chord steps (one integration with columns, at λ(t0) = 0); its converged
    λ(t0) is the transition-matrix method's."""
    fm, x0 = full25
    m, cp = _model(fm, w1=1.0, w2=1.0, w3=1.0, u_scale=1000.0, point_mass=True)
    atol = atol_vector(ControlSettings(None, cp), cp)
    with_columns = []

    def counted(*args, **kw):
        with_columns.append(args[6])
        return integrate(*args, **kw)

    monkeypatch.setattr(S, "integrate", counted)
    sols = {s: solve_arc(ControllerA(cp, 1100.0, 1e-6, 1e-12), m, 0.0, 1800.0, x0, np.zeros(0), s, 12, 1e-12,
                         atol) for s in ("transition-matrix", "stm")}
    for s in sols.values():
        assert s.converged and s.residual_history[-1] <= 1.0
    chord = sols["stm"]
    assert chord.iterations >= 2 and sum(with_columns) == 1
    a, b = sols["transition-matrix"].z, chord.z
    assert np.abs(a - b).max() < 1e-5 * np.abs(a).max()


@pytest.fixture(scope="module")
def full25():
    return _scenario()


def test_warm_first_step_saves_steps_not_accuracy(full25):
    fm, x0 = full25
    m, cp = _model(fm, w2=1.0, w3=1.0, u_scale=1000.0, point_mass=True)
    atol = atol_vector(ControlSettings(None, cp), cp)
    lam = np.array([2e-4, -1e-4, 5e-5, 0.3, -0.2, 0.1])
    cold = integrate(m, 0.0, 1800.0, x0, lam, np.zeros(0), False, 1e-12, atol)
    warm = integrate(m, 0.0, 1800.0, x0, lam, np.zeros(0), False, 1e-12, atol, h0=1800.0 / cold.steps)
    assert warm.steps < cold.steps
    np.testing.assert_allclose(warm.y_final[:3], cold.y_final[:3], rtol=0, atol=1e-8)
    np.testing.assert_allclose(warm.y_final[12], cold.y_final[12], rtol=0, atol=5e-11)   # km/s: 50 × its atol


def _a_arc(full25):
    fm, x0 = full25
    m, cp = _model(fm, w1=1.0, w2=1.0, w3=1.0, u_scale=1000.0, point_mass=True)
    return m, cp, x0, atol_vector(ControlSettings(None, cp), cp)


def test_reduced_tolerance_iterates_keep_the_answer(full25, monkeypatch):
    """Newton iterates at 100 × the tolerances steer the solve; the accepted arc is a full-tolerance integration
    and the converged λ(t0) is the full-tolerance solve's to well within the residual tolerance."""
    m, cp, x0, atol = _a_arc(full25)
    t_out = np.linspace(0.0, 1800.0, 19)
    rtols = []

    def counted(*args, **kw):
        rtols.append(args[7])
        return integrate(*args, **kw)

    monkeypatch.setattr(S, "integrate", counted)
    reduced = solve_arc(ControllerA(cp, 1100.0, 1e-6, 1e-12), m, 0.0, 1800.0, x0, t_out, "stm", 12, 1e-12, atol)
    assert max(rtols) == pytest.approx(1e-10) and reduced.run.tolerance_factor == 1.0
    monkeypatch.setattr(S, "ITERATE_TOL_FACTOR", 1.0)
    full = solve_arc(ControllerA(cp, 1100.0, 1e-6, 1e-12), m, 0.0, 1800.0, x0, t_out, "stm", 12, 1e-12, atol)
    assert reduced.converged and full.converged
    assert np.abs(reduced.z - full.z).max() < 1e-6 * np.abs(full.z).max()
    np.testing.assert_allclose(reduced.run.y_final[:3], full.run.y_final[:3], rtol=0, atol=1e-7)


def test_an_iterate_converged_at_the_reduced_tolerance_is_judged_at_the_full_one(full25, monkeypatch):
    """Without the forecast every iterate is unsampled, so the converging one is integrated at the reduced
    tolerance: it is integrated again at the full tolerance and the solve ends on that residual."""
    m, cp, x0, atol = _a_arc(full25)
    monkeypatch.setattr(S, "converges_next", lambda history, rate_exponent=1.5: False)
    prob = ControllerA(cp, 1100.0, 1e-6, 1e-12)
    sol = solve_arc(prob, m, 0.0, 1800.0, x0, np.zeros(0), "stm", 12, 1e-12, atol)
    assert sol.converged and sol.run.tolerance_factor == 1.0
    assert sol.residual_history[-1] == pytest.approx(float(np.abs(prob.residual(sol.run, sol.z, frozen=True)).max()))


def test_a_misleading_reduced_tolerance_is_reported_and_can_be_turned_off(full25, monkeypatch):
    """When an iterate that met the tolerance at the reduced tolerance fails at the full one, the solve goes on at the
    full tolerance and says so (``reduced_missed``: the scheduler then solves that mode's next arcs without it);
    with ``reduced=False`` no iterate is integrated at the reduced tolerance at all."""
    m, cp, x0, atol = _a_arc(full25)
    prob = ControllerA(cp, 1100.0, 1e-6, 1e-12)
    real = prob.residual

    def flattering(run, z, frozen=False):   # a reduced-tolerance iterate looks converged, as a misleading one would
        F = real(run, z, frozen=frozen)
        return F * 1e-6 if run.tolerance_factor != 1.0 else F

    monkeypatch.setattr(prob, "residual", flattering)
    sol = solve_arc(prob, m, 0.0, 1800.0, x0, np.zeros(0), "stm", 12, 1e-12, atol)
    assert sol.converged and sol.run.tolerance_factor == 1.0 and sol.extra["reduced_missed"]
    assert float(np.abs(real(sol.run, sol.z, frozen=True)).max()) <= 1.0
    factors = []

    def recorded(*args, **kw):
        res = integrate(*args, **kw)
        factors.append(args[7] / 1e-12)
        return res

    monkeypatch.setattr(S, "integrate", recorded)
    plain = solve_arc(ControllerA(cp, 1100.0, 1e-6, 1e-12), m, 0.0, 1800.0, x0, np.zeros(0), "stm", 12, 1e-12, atol,
                      reduced=False)
    assert plain.converged and max(factors) == pytest.approx(1.0)
