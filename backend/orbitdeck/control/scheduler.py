"""When to use which controller: the switching scheme of thesis §4.6 and §5.4.1.

- Controller B (terminal state) from ``switch_latitude`` before to ``switch_latitude`` after each
  equator crossing while the node is weighted, and around each pole crossing while the
  inclination is weighted: there the weighted element cannot be steered by out-of-plane thrust
  (dΩ/dt ∝ sin θ, di/dt ∝ cos θ with θ the argument of latitude).
- Scheduled mode (§5.4): node-only Controller A, switched to inclination-only while the
  rotating-frame reference node β(t) (eq 4.46) is within ``node_window`` of 0° or 180°, where the
  thesis' cos-form node error has no gradient (§5.4.1). Inside those windows B therefore sits
  around the poles (the thesis' sentence "equator crossings rather than pole crossings" in §5.4.1
  contradicts its own §4.6 rule for inclination control; we follow §4.6).

The windows are in latitude: a latitude φ is reached at argument of latitude θ with
sin φ = sin i sin θ. The time the spacecraft reaches a window edge is predicted from its
osculating two-body orbit at the start of the segment (Kepler's equation); the latitude actually
reached is recorded in the timeline. Regime changes use the reference β(t), known in closed form.

Light (issue 16 §4): with a power model the simulation gives the scheduler ``window_power(t0, t1, x)``, the mean
power factor over a window on the predicted path (``control.light_windows``). A B window where the thruster
cannot run (the Moon's shadow) is not planned: Controller A flies through it and B corrects at the next lit
crossing; ``moved`` lists every such window (the result's ``b_windows_moved``).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import asin, atan2, cos, hypot, pi, sin, sqrt

import numpy as np


TWO_PI = 2.0 * pi
EDGE_TOL_RAD = np.radians(0.25)   # a state this close to a window edge counts as at the edge
MIN_SEGMENT_S = 1.0
_EPS = 1e-12                      # equatorial / circular thresholds of physics.elements


@dataclass(frozen=True)
class ScheduleSettings:
    mode: str                      # node-only | inclination-only | combined | scheduled | terminal
    w1: float
    w2: float
    switch_latitude_rad: float
    node_window_rad: float
    arc_s: float | None
    initial_correction_s: float | None
    omega0_rad: float              # reference node at t0 (rotating = inertial axes at t0)
    ss_rate_rad_s: float
    omega_m_rad_s: float
    mu: float


@dataclass(frozen=True)
class Segment:
    t0_s: float
    t1_s: float
    controller: str   # "A" or "B"
    mode: str         # "A-node" | "A-inclination" | "A-combined" | "B"
    w1: float
    w2: float
    reason: str
    t_solve_s: float | None = None   # B: end of the window the terminal target belongs to (>= t1_s)

    @property
    def horizon_s(self) -> float:
        """End of the two-point problem: the window end for B, even when the run stops inside it."""
        return self.t1_s if self.t_solve_s is None else max(self.t1_s, self.t_solve_s)


def a_mode_label(w1: float, w2: float) -> str:
    if w1 > 0 and w2 > 0:
        return "A-combined"
    return "A-node" if w2 > 0 else "A-inclination"


def orbit_angles(x_rot: np.ndarray, mu: float, omega_m: float):
    """Osculating inertial elements (a, e, i, Ω, ω, ν) of a rotating-frame state (same axes).

    ``physics.elements.cartesian_to_elements`` (eqs A.13-A.21, its conventions for equatorial and circular
    orbits) written out for one state in float arithmetic: called once per arc, where numpy's per-call cost
    on 3-vectors (≈0.1 ms) was 5 % of a 50-day run (tests/control/test_scheduler.py compares the two)."""
    rx, ry, rz = float(x_rot[0]), float(x_rot[1]), float(x_rot[2])
    vx, vy, vz = float(x_rot[3]) - omega_m * ry, float(x_rot[4]) + omega_m * rx, float(x_rot[5])
    rn = sqrt(rx * rx + ry * ry + rz * rz)
    v2 = vx * vx + vy * vy + vz * vz
    rv = rx * vx + ry * vy + rz * vz
    hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    hn = sqrt(hx * hx + hy * hy + hz * hz)
    a = mu * rn / (2.0 * mu - rn * v2)
    c1 = v2 - mu / rn
    ex, ey, ez = (c1 * rx - rv * vx) / mu, (c1 * ry - rv * vy) / mu, (c1 * rz - rv * vz) / mu
    e = sqrt(ex * ex + ey * ey + ez * ez)
    hxy = hypot(hx, hy)
    inc = atan2(hxy, hz)
    raan = 0.0 if hxy < _EPS * hn else atan2(hx, -hy)
    cO, sO = cos(raan), sin(raan)
    qx, qy, qz = -hz / hn * sO, hz / hn * cO, (hx * sO - hy * cO) / hn    # q̂ = ĥ × p̂, p̂ = (cos Ω, sin Ω, 0)
    u = atan2(rx * qx + ry * qy + rz * qz, rx * cO + ry * sO)
    argp = 0.0 if e < _EPS else atan2(ex * qx + ey * qy + ez * qz, ex * cO + ey * sO)
    return a, e, inc, raan % TWO_PI, argp % TWO_PI, (u - argp) % TWO_PI


def _mean_anomaly(nu: float, e: float) -> float:
    E = 2.0 * atan2(sqrt(1.0 - e) * sin(nu / 2.0), sqrt(1.0 + e) * cos(nu / 2.0))
    return E - e * sin(E)


def time_to_argument_of_latitude(elements, theta_target: float, mu: float) -> float:
    """Two-body time until the argument of latitude next equals ``theta_target`` (> 0) [s]."""
    a, e, _i, _raan, argp, nu = elements
    n = sqrt(mu / a**3)
    m_now = _mean_anomaly(nu, e)
    m_target = _mean_anomaly(theta_target - argp, e)
    dm = (m_target - m_now) % TWO_PI
    if dm < 1e-9:
        dm += TWO_PI
    return dm / n


class Scheduler:
    """Decides, at the end of each arc, the next segment: which controller, which weights, until when."""

    def __init__(self, settings: ScheduleSettings, t_start: float, t_end: float, window_power=None,
                 dark_below: float = 0.05):
        self.s = settings
        self.t_start, self.t_end = t_start, t_end
        self.window_power = window_power      # (t0, t1, x_rot) → mean power factor on the window, or None
        self.dark_below = dark_below
        self.moved: list[dict] = []

    # --- regimes of the scheduled mode (closed form in β) ---------------------------------
    def reference_node(self, t: float) -> float:
        return self.s.omega0_rad + (self.s.ss_rate_rad_s - self.s.omega_m_rad_s) * (t - self.t_start)

    def _distance_to_singular_node(self, t: float) -> float:
        b = self.reference_node(t) % pi
        return min(b, pi - b)

    def in_node_window(self, t: float) -> bool:
        return self.s.node_window_rad > 0 and self._distance_to_singular_node(t) < self.s.node_window_rad

    def next_regime_change(self, t: float) -> float:
        """First time after t at which β(t) enters or leaves a node window (inf if never)."""
        rate = self.s.ss_rate_rad_s - self.s.omega_m_rad_s
        if self.s.node_window_rad <= 0 or rate == 0.0:
            return float("inf")
        b = self.reference_node(t)
        w = self.s.node_window_rad
        edges = []
        k0 = np.floor(b / pi)
        for k in range(int(k0) - 1, int(k0) + 3):
            for edge in (k * pi - w, k * pi + w):
                dt = (edge - b) / rate
                if dt > 1e-6:
                    edges.append(dt)
        return t + min(edges)

    def active_weights(self, t: float) -> tuple[float, float]:
        s = self.s
        if s.mode == "node-only":
            return 0.0, s.w2
        if s.mode == "inclination-only":
            return s.w1, 0.0
        if s.mode == "combined":
            return s.w1, s.w2
        if s.mode == "scheduled":
            return (s.w1, 0.0) if self.in_node_window(t) else (0.0, s.w2)
        return 0.0, 0.0

    # --- latitude windows ---------------------------------------------------------------------
    def b_windows(self, w1: float, w2: float, inc: float) -> list[tuple[float, float]]:
        """Controller B windows as (θ_start, θ_end) in argument of latitude [rad]."""
        sin_i = max(abs(sin(inc)), 1e-9)
        lat = self.s.switch_latitude_rad
        wins = []
        if w2 > 0:  # equator crossings: |φ| < lat
            th = asin(min(1.0, sin(lat) / sin_i))
            wins += [(-th, th), (pi - th, pi + th)]
        if w1 > 0:  # pole crossings: |φ| > φ_max − lat
            phi_max = min(inc, pi - inc)
            th = asin(min(1.0, max(0.0, sin(phi_max - lat)) / sin_i))
            wins += [(th, pi - th), (pi + th, TWO_PI - th)]
        return wins

    def next_segment(self, t: float, x_rot: np.ndarray, elements=None) -> Segment:
        """The segment from t; ``elements``: ``orbit_angles`` of x_rot when the caller has them already."""
        s = self.s
        t_end = self.t_end
        if s.initial_correction_s is not None and t < self.t_start + s.initial_correction_s - MIN_SEGMENT_S:
            return Segment(t, min(t_end, self.t_start + s.initial_correction_s), "B", "B", 0.0, 0.0,
                           "initial correction")
        if s.mode == "terminal":
            t1 = t_end if s.arc_s is None else min(t_end, t + s.arc_s)
            return Segment(t, t1, "B", "B", 0.0, 0.0, "terminal mode")
        w1, w2 = self.active_weights(t + 1e-3)
        if s.mode != "scheduled":
            t1 = t_end if s.arc_s is None else min(t_end, t + s.arc_s)
            return Segment(t, t1, "A", a_mode_label(w1, w2), w1, w2, s.mode)
        el = orbit_angles(x_rot, s.mu, s.omega_m_rad_s) if elements is None else elements
        inc, argp, nu = el[2], el[4], el[5]
        theta = (argp + nu) % TWO_PI
        wins = self.b_windows(w1, w2, inc)
        for lo, hi in wins:
            # position within the window, measured from its start, in [0, 2π)
            d = (theta - lo + EDGE_TOL_RAD) % TWO_PI
            if d < (hi - lo):  # inside (a state just before the start counts as inside)
                t_win = t + time_to_argument_of_latitude(el, hi % TWO_PI, s.mu)
                where = "equator" if w2 > 0 and abs(((lo + hi) / 2) % pi) < 1e-6 else "pole"
                if self.window_power is not None:
                    phi = self.window_power(t, t_win, x_rot)
                    if phi < self.dark_below:
                        self.moved.append({"t0_s": t, "t1_s": min(t_end, t_win), "window": f"{where} crossing",
                                           "power_factor_mean": phi})
                        return Segment(t, min(t_end, t_win), "A", a_mode_label(w1, w2), w1, w2,
                                       f"{where} crossing in shadow: B moved to the next lit crossing")
                return Segment(t, min(t_end, t_win), "B", "B", 0.0, 0.0, f"{where} crossing", t_solve_s=t_win)
        dts = [time_to_argument_of_latitude(el, lo % TWO_PI, s.mu) for lo, _ in wins]
        t1 = min([t_end, self.next_regime_change(t)] + [t + dt for dt in dts])
        if s.arc_s is not None:
            t1 = min(t1, t + s.arc_s)
        reason = "inclination-only window" if w2 == 0 else "node control"
        return Segment(t, t1, "A", a_mode_label(w1, w2), w1, w2, reason)
