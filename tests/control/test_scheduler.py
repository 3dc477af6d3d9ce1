"""The switching timeline (thesis §4.6, §5.4.1) on a two-body polar orbit, where it is known exactly."""

from math import asin, degrees, pi, radians, sqrt

import numpy as np
import pytest

from orbitdeck.control.scheduler import Scheduler, ScheduleSettings
from orbitdeck.physics.elements import elements_to_cartesian

MU = 4902.801056
WM = 2.661699e-6
SS = radians(0.9856) / 86400.0
A, E, I = 1837.4, 0.0013, radians(90.0)


def _kepler_state(t, argp=radians(15.0), nu0=radians(10.0), raan=radians(45.0), inc=I):
    """Rotating-frame state of an unperturbed orbit at time t (axes coincide at t = 0)."""
    n = sqrt(MU / A**3)
    E0 = 2 * np.arctan2(np.sqrt(1 - E) * np.sin(nu0 / 2), np.sqrt(1 + E) * np.cos(nu0 / 2))
    M = E0 - E * np.sin(E0) + n * t
    Ek = M
    for _ in range(30):
        Ek = Ek - (Ek - E * np.sin(Ek) - M) / (1 - E * np.cos(Ek))
    nu = 2 * np.arctan2(np.sqrt(1 + E) * np.sin(Ek / 2), np.sqrt(1 - E) * np.cos(Ek / 2))
    r, v = elements_to_cartesian(A, E, inc, raan, argp, nu, MU)
    c, s = np.cos(-WM * t), np.sin(-WM * t)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    rr = Rz @ r
    vr = Rz @ v - np.cross([0, 0, WM], rr)
    return np.concatenate([rr, vr])


def _settings(**kw):
    base = dict(mode="scheduled", w1=1.0, w2=1.0, switch_latitude_rad=radians(10.0), node_window_rad=radians(4.0),
                arc_s=None, initial_correction_s=None, omega0_rad=radians(45.0), ss_rate_rad_s=SS,
                omega_m_rad_s=WM, mu=MU)
    base.update(kw)
    return ScheduleSettings(**base)


def _timeline(sched, t_end, **kepler):
    t, out = 0.0, []
    while t < t_end - 1e-6:
        seg = sched.next_segment(t, _kepler_state(t, **kepler))
        assert seg.t1_s > seg.t0_s
        out.append(seg)
        t = seg.t1_s
    return out


def _latitude(x):
    return degrees(asin(x[2] / np.linalg.norm(x[:3])))


def test_node_only_orbit_switches_to_B_at_10_deg_around_each_equator_crossing():
    period = 2 * pi * sqrt(A**3 / MU)
    sched = Scheduler(_settings(), 0.0, 3 * period)
    segs = _timeline(sched, 3 * period)
    modes = [s.mode for s in segs]
    # starts after the ascending node (θ = 25°): A-node, then B around the descending node, ...
    assert modes[:6] == ["A-node", "B", "A-node", "B", "A-node", "B"]
    for s in segs:
        lat0, lat1 = _latitude(_kepler_state(s.t0_s)), _latitude(_kepler_state(s.t1_s))
        if s.mode == "B":
            assert abs(abs(lat0) - 10.0) < 0.01 and abs(abs(lat1) - 10.0) < 0.01
            assert np.sign(lat0) != np.sign(lat1)  # through the equator
            # 20° of a near-circular orbit
            assert s.t1_s - s.t0_s == pytest.approx(period * 20 / 360, rel=5e-3)
        elif s.t1_s < 3 * period - 1:
            assert abs(abs(lat1) - 10.0) < 0.01


def test_inclination_only_window_around_rotating_node_180():
    """β = 45° − 12.19°/day·t reaches 4° at 3.36 days: inclination-only, B around the poles, until −4°."""
    rate = SS - WM
    t_in = (radians(4.0) - radians(45.0)) / rate
    t_out = (radians(-4.0) - radians(45.0)) / rate
    period = 2 * pi * sqrt(A**3 / MU)
    sched = Scheduler(_settings(), 0.0, 10 * 86400.0)
    assert not sched.in_node_window(t_in - 1.0) and sched.in_node_window(t_in + 1.0)
    assert sched.next_regime_change(0.0) == pytest.approx(t_in, rel=1e-12)
    assert sched.next_regime_change(t_in + 1.0) == pytest.approx(t_out, rel=1e-12)
    start = t_in + 0.3 * period
    segs = []
    t = start
    while t < start + 2 * period:
        seg = sched.next_segment(t, _kepler_state(t))
        segs.append(seg)
        t = seg.t1_s
    assert {s.mode for s in segs} == {"A-inclination", "B"}
    for s in segs:
        if s.mode == "B":
            lat0, lat1 = _latitude(_kepler_state(s.t0_s)), _latitude(_kepler_state(s.t1_s))
            assert abs(abs(lat0) - 80.0) < 0.01 and abs(abs(lat1) - 80.0) < 0.01
            assert np.sign(lat0) == np.sign(lat1)  # over a pole
    # the regime ends where β leaves the window
    seg = sched.next_segment(t_out - 60.0, _kepler_state(t_out - 60.0))
    assert seg.t1_s <= t_out + 1e-6


def test_unscheduled_modes_and_initial_correction():
    sched = Scheduler(_settings(mode="node-only", arc_s=600.0, initial_correction_s=4320.0), 0.0, 8640.0)
    segs = _timeline(sched, 8640.0)
    assert segs[0].mode == "B" and segs[0].t1_s == 4320.0 and segs[0].reason == "initial correction"
    assert all(s.mode == "A-node" and s.t1_s - s.t0_s <= 600.0 + 1e-9 for s in segs[1:])
    assert segs[-1].t1_s == 8640.0


def test_b_window_cut_by_the_run_end_keeps_its_window_horizon():
    """A run that stops inside a B window: the segment stops at t_end, its two-point problem does not."""
    period = 2 * pi * sqrt(A**3 / MU)
    sched = Scheduler(_settings(), 0.0, 3 * period)
    segs = _timeline(sched, 3 * period)
    b = next(s for s in segs if s.mode == "B")
    t_stop = 0.5 * (b.t0_s + b.t1_s)
    cut = Scheduler(_settings(), 0.0, t_stop).next_segment(b.t0_s, _kepler_state(b.t0_s))
    assert cut.mode == "B" and cut.t1_s == pytest.approx(t_stop)
    assert cut.horizon_s == pytest.approx(b.t1_s, rel=1e-9)
    assert all(s.horizon_s == s.t1_s for s in segs if s.mode != "B")


def test_orbit_angles_match_cartesian_to_elements():
    """The scheduler's scalar element conversion against physics.elements on random, equatorial and circular states."""
    from orbitdeck.control.scheduler import orbit_angles
    from orbitdeck.physics.elements import cartesian_to_elements

    rng = np.random.default_rng(7)
    states = [_kepler_state(t, argp=rng.uniform(0, 2 * pi), nu0=rng.uniform(0, 2 * pi), inc=rng.uniform(0.1, 3.0))
              for t in rng.uniform(0, 1e5, 20)]
    r, v = elements_to_cartesian(A, 0.0, 0.0, 0.0, 0.0, 1.0, MU)            # circular equatorial
    states.append(np.concatenate([np.ravel(r), np.ravel(v)]))
    r, v = elements_to_cartesian(A, 0.01, radians(30.0), 1.0, 0.0, 2.0, MU)   # periapsis at the node
    states.append(np.concatenate([np.ravel(r), np.ravel(v)]))
    for x in states:
        vi = np.array([x[3] - WM * x[1], x[4] + WM * x[0], x[5]])
        ref = [float(q) for q in cartesian_to_elements(x[:3], vi, MU)]
        got = orbit_angles(x, MU, WM)
        assert got[0] == pytest.approx(ref[0], rel=1e-13)
        assert got[1] == pytest.approx(ref[1], rel=1e-9, abs=1e-13)
        for g, q in zip(got[2:], ref[2:]):   # angles, compared on the circle
            assert abs((g - q + pi) % (2 * pi) - pi) < 1e-9
