"""∂²L/∂x² of the running cost (``cost_hessian``) against central finite differences of the analytic gradient
and against second differences of L itself, for every term and convention of ``cost``."""

from math import radians

import numpy as np
import pytest

from orbitdeck.control import cost as C
from orbitdeck.control.cost_hessian import state_cost_hessian
from tests.control.test_cost import CASES, OMEGA_M, SS, _state  # the same states and cost conventions

STEPS = np.array([1e-4] * 3 + [1e-7] * 3)   # km, km/s


def _fd_hessian(t, x, cp):
    """Column k: central difference of the analytic gradient along x_k."""
    H = np.empty((6, 6))
    gp, gm = np.empty(6), np.empty(6)
    for k in range(6):
        xp, xm = x.copy(), x.copy()
        xp[k] += STEPS[k]
        xm[k] -= STEPS[k]
        C.state_cost_and_gradient(t, xp, cp, gp)
        C.state_cost_and_gradient(t, xm, cp, gm)
        H[:, k] = (gp - gm) / (2 * STEPS[k])
    return H


@pytest.mark.parametrize("kw", CASES)
def test_hessian_matches_finite_differences_of_the_gradient(kw):
    rng = np.random.default_rng(11)
    cp = C.make_params(omega0_rad=radians(45.0), ss_rate_rad_s=SS, omega_m_rad_s=OMEGA_M, **kw)
    for _ in range(20):
        x = _state(rng)
        t = rng.uniform(0.0, 5e5)
        H = np.empty((6, 6))
        state_cost_hessian(t, x, cp, H)
        Hfd = _fd_hessian(t, x, cp)
        # compare in units where r and v are O(1): H_ij s_i s_j with s = (1 km, 1 m/s)
        s = np.array([1.0] * 3 + [1e-3] * 3)
        Hs, Hfds = H * np.outer(s, s), Hfd * np.outer(s, s)
        scale = np.abs(Hfds).max()
        assert scale > 0.0
        np.testing.assert_allclose(Hs, Hfds, rtol=0, atol=1e-7 * scale)
        np.testing.assert_allclose(H, H.T, rtol=1e-12, atol=1e-12 * np.abs(H).max())


def test_hessian_matches_second_differences_of_the_cost():
    """Independent of the gradient code: (L(x+h) − 2L(x) + L(x−h))/h² along random directions."""
    rng = np.random.default_rng(5)
    cp = C.make_params(w1=1.0, w2=0.8, w_a=2.0, w_e=3.0, a_ref_km=1850.0, e_ref=(0.001, 0.0, 0.0005),
                       inertial_h=True, omega0_rad=radians(30.0), ss_rate_rad_s=SS, omega_m_rad_s=OMEGA_M)
    g = np.empty(6)
    for _ in range(20):
        x = _state(rng)
        t = rng.uniform(0.0, 5e5)
        H = np.empty((6, 6))
        state_cost_hessian(t, x, cp, H)
        d = rng.normal(size=6) * np.array([1.0] * 3 + [1e-3] * 3)
        h = 1e-2
        L0 = C.state_cost_and_gradient(t, x, cp, g)
        Lp = C.state_cost_and_gradient(t, x + h * d, cp, g)
        Lm = C.state_cost_and_gradient(t, x - h * d, cp, g)
        second = (Lp - 2 * L0 + Lm) / h**2
        assert d @ H @ d == pytest.approx(second, rel=1e-4, abs=1e-9 * abs(L0) + 1e-14)


def test_no_weights_no_curvature():
    """Controller B (w1 = w2 = w_a = w_e = 0): the cost does not depend on the state."""
    cp = C.make_params(omega_m_rad_s=OMEGA_M)
    H = np.full((6, 6), 7.0)
    state_cost_hessian(0.0, _state(np.random.default_rng(1)), cp, H)
    assert not H.any()
