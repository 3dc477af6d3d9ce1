"""The compiled DOP853 against SciPy's DOP853 and the analytic Kepler orbit."""

import numba as nb
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orbitdeck.physics.elements import elements_to_cartesian
from kepler_rhs import kepler_rhs
from orbitdeck.propagation.integrator import EVENT_SIG, dop853

MU = 4902.801056


@nb.njit(EVENT_SIG, cache=True)
def _z_and_radius(t, y, m, g):
    g[0] = y[2]
    g[1] = np.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2) - m[0][1]


def _model(r_stop=0.0):
    z = np.zeros((1, 1))
    return (np.array([MU, r_stop]), np.zeros(1, dtype=np.int64), z, z, z, np.zeros(1))


def _kepler_case():
    a, e = 2200.0, 0.15
    r, v = elements_to_cartesian(a, e, 1.2, 0.3, 0.5, 0.0, MU)
    T = 2 * np.pi * np.sqrt(a**3 / MU)
    return np.concatenate([r, v]), T


def _run(y0, t_end, t_out, rtol=1e-11, atol=1e-11, n_ev=1, terminal=(0, 0), direction=(0, 0), r_stop=0.0):
    return dop853(kepler_rhs, _z_and_radius, _model(r_stop), 0.0, y0, t_end, t_out, rtol, np.full(6, atol), 0.0,
                  n_ev, np.array(terminal, dtype=np.int64), np.array(direction, dtype=np.int64), 10**7)


def test_matches_scipy_dop853_outputs_and_events():
    y0, T = _kepler_case()
    t_out = np.linspace(0, 5 * T, 73)
    y_out, n_out, ev_t, ev_k, ev_y, n_ev, status, nsteps, nfev, t_f, y_f = _run(y0, 5 * T, t_out)
    ref = solve_ivp(lambda t, y: np.r_[y[3:], -MU * y[:3] / np.linalg.norm(y[:3]) ** 3], (0, 5 * T), y0,
                    method="DOP853", rtol=1e-11, atol=1e-11, t_eval=t_out, events=lambda t, y: y[2])
    assert status == 0 and n_out == len(t_out)
    assert np.abs(ref.y.T - y_out).max() < 1e-6
    assert abs(nfev - ref.nfev) < 0.02 * ref.nfev  # same step-size control
    assert n_ev == len(ref.t_events[0]) and np.allclose(ev_t, ref.t_events[0], atol=1e-6)


def test_periodic_orbit_closes_and_energy_is_kept():
    y0, T = _kepler_case()
    t_out = np.array([0.0, 10 * T])
    y_out = _run(y0, 10 * T, t_out, rtol=1e-13, atol=1e-13)[0]
    assert np.abs(y_out[-1, :3] - y0[:3]).max() < 1e-6  # km after 10 revolutions
    E = lambda y: 0.5 * y[3:] @ y[3:] - MU / np.linalg.norm(y[:3])  # noqa: E731
    assert abs(E(y_out[-1]) - E(y0)) < 1e-12 * abs(E(y0))


def test_dense_output_is_seventh_order_accurate():
    """Outputs between steps (dense output) agree with outputs hit by steps at tight tolerance."""
    y0, T = _kepler_case()
    t_out = np.linspace(0, T, 1000)
    loose = _run(y0, T, t_out, rtol=1e-10, atol=1e-10)[0]
    tight = _run(y0, T, t_out, rtol=1e-13, atol=1e-13)[0]
    assert np.abs(loose - tight)[:, :3].max() < 1e-5


def test_terminal_event_stops_at_the_crossing():
    y0, T = _kepler_case()
    r_mid = 0.5 * (2200 * 0.85 + 2200 * 1.15)
    y_out, n_out, ev_t, ev_k, ev_y, n_ev, status, *_rest = _run(
        y0, 3 * T, np.linspace(0, 3 * T, 300), n_ev=2, terminal=(0, 1), direction=(0, 1), r_stop=r_mid)
    assert status == 1 and ev_k[-1] == 1
    assert np.linalg.norm(ev_y[-1, :3]) == pytest.approx(r_mid, abs=1e-6)
    assert n_out < 300 and t_out_last_before(ev_t[-1], n_out, 3 * T, 300)


def t_out_last_before(t_ev, n_out, t_end, n):
    grid = np.linspace(0, t_end, n)
    return grid[n_out - 1] <= t_ev < grid[n_out]
