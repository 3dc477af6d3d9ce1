"""The arc-by-arc simulation: the scheduler picks Controller A or B, each arc is solved, flown and
sampled densely; the spacecraft's mass burns and the thrust stays under the thruster's cap.

Mass (rocket equation, ``propulsion.rocket``): m(t) = m0 exp(−Δv(t)/c), c = Isp g0, Δv the
integrated ∫|u| dt every arc already carries; the cap on the acceleration is F_max/m(t)
(``cost.acceleration_cap``), so the thrust F = m|u| never exceeds F_max in any arc or solver.

Dense evaluation: every arc is sampled at ≤ ``DENSE_STEP_S`` inside the solver's last integration
(its dense output), whatever the output step; peak and mean thrust, the cap check, propellant
exhaustion and the per-arc series come from those samples, the peak refined by a parabola through
the three samples around the largest one.

Light and power (``control.power``, ``control.battery``): the cap follows the arrays' power; the battery's state
of charge is integrated on each arc's dense samples and carried to the next arc; where the thrusters would draw
it below its reserve the arc is solved again with their battery use cut there (≤ ``BATTERY_REFITS`` times).
With a power model the scheduler is told the light on every B window (``control.light_windows``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from math import ceil, sqrt
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from orbitdeck.control import cost as C
from orbitdeck.control.controllers import (
    ControllerA,
    ControllerBFull,
    ControllerBPlane,
    _bang_bang_solution,
    _full_b_solution,
    _inertial_normal,
    _plane_b_solution,
    _receding_lqr_solution,
    atol_vector,
    controllable_rows,
    sun_synchronous_plane,
)
from orbitdeck.control import battery as BAT
from orbitdeck.control.light_windows import DARK_MEAN, window_power_factor
from orbitdeck.control.power import PW_BAT_UNTIL_S, law_with_power, power_params
from orbitdeck.control.scheduler import Scheduler, ScheduleSettings, Segment, orbit_angles
from orbitdeck.control.shooting import ArcSolution, integrate, solve_arc
from orbitdeck.propulsion.rocket import exhaust_velocity_ms

DENSE_STEP_S = 10.0        # dense samples inside every arc at most this far apart [s]
DENSE_MIN_INTERVALS = 32   # … and at least this many per arc
DENSE_KEEP = 24            # samples per arc kept in the result's dense series (plus the arc's peak)
CHORD_RETRY_ARCS = 16      # after a chord solve fell back to Newton (or a reduced-tolerance iterate misled it),
#                            this many arcs of its mode go without that economy


@dataclass(frozen=True)
class Vehicle:
    """The spacecraft as the controllers see it: wet mass, exhaust, the thrust cap and the tank."""

    mass_kg: float
    isp_s: float
    thrust_cap_N: float | None = None     # None: uncapped (the thesis' controllers)
    dry_mass_kg: float | None = None      # None: the tank never runs dry
    thrust_available_N: float | None = None   # the thruster's maximum the run is judged against (even uncapped)
    thrust_min_N: float | None = None     # its throttle floor
    power: dict | None = None             # solar-electric: {array_power_1au_kW, power_min_kW, power_max_kW,
                                          #  thrust_min_fraction, count, throttle, conical} (control/power.py)

    @property
    def exhaust_kms(self) -> float:
        return exhaust_velocity_ms(self.isp_s) / 1000.0


@dataclass
class ControlSettings:
    """Everything the simulation needs, in internal units (km, s, rad)."""

    schedule: ScheduleSettings
    cp: np.ndarray                 # base parameter vector (weights w1, w2 are set per segment)
    solver: str = "stm"               # stm | transition-matrix | receding-lqr (Controller A only)
    lqr_replan_s: float = 600.0
    max_iterations: int = 12
    residual_rel: float = 1e-6
    residual_abs_kms2: float = 1e-12
    terminal_target: str = "full-state"
    position_tol_km: float = 1e-5
    velocity_tol_kms: float = 1e-8
    plane_tol_rad: float = 1e-9
    rtol: float = 1e-12
    atol_km: float = 1e-9
    vehicle: Vehicle = field(default_factory=lambda: Vehicle(1000.0, 3000.0))
    warm_start: bool = False       # Controller A: first guess λ(t0) of the previous A arc of the same mode (else 0)


@dataclass
class Arc:
    t0_s: float
    t1_s: float
    mode: str
    reason: str
    solution: ArcSolution
    lam0: np.ndarray
    dv_kms: float
    latitude_start_deg: float
    latitude_end_deg: float
    mass_start_kg: float = 0.0
    mass_end_kg: float = 0.0
    thrust_peak_N: float = 0.0
    thrust_peak_t_s: float = 0.0
    cap_bound: bool = False
    softened: bool = False
    terminal_reached_fraction: float | None = None
    plane_error_end_deg: float | None = None    # B arcs: angle of the orbit normal from the reference at the arc end
    on_time_s: float = 0.0             # dense: time firing (F > 1e-3 of the thruster's maximum, or of 1 mN uncapped)
    below_min_time_s: float = 0.0      # dense: time asking 1e-3 F_min < F < F_min (throttle floor)
    first_over_available_s: float | None = None   # dense: first t with F above the thruster's maximum
    node_error_max_deg: float = 0.0    # dense: max |Ω − Ω_ref| (inertial h) and |i − i_ref| on the arc, and when
    node_error_max_t_s: float = 0.0
    inclination_error_max_deg: float = 0.0
    inclination_error_max_t_s: float = 0.0
    dense_t: np.ndarray = field(default_factory=lambda: np.empty(0))
    dense_thrust_N: np.ndarray = field(default_factory=lambda: np.empty(0))
    dense_mass_kg: np.ndarray = field(default_factory=lambda: np.empty(0))
    dense_power_factor: np.ndarray = field(default_factory=lambda: np.empty(0))   # available thrust / cap [-]
    lit_time_s: float = 0.0            # dense: ∫ φ dt, the thrust-weighted time the light allows
    runnable_time_s: float = 0.0       # dense: time the thruster can run at all (φ > 0)
    dv_true_kms: float = 0.0           # dense ∫|u| dt (= dv_kms unless the Isp follows the power)
    impulse_Ns: float = 0.0            # dense ∫F dt
    dense_power: dict = field(default_factory=dict)   # kept samples: arrays, thrusters available/used [kW], Isp, SoC
    battery: object | None = None      # control.battery.BatteryTrack of the arc (full dense samples)
    battery_refits: int = 0            # re-solves with the thrusters' battery use cut at the reserve


@dataclass
class Simulation:
    t: np.ndarray
    y: np.ndarray                  # (N, 13): state, costates, cumulative Δv [km/s]
    u: np.ndarray                  # (N, 3): control [km/s²] by the law of each sample's arc (A: bang-bang if set)
    mass_kg: np.ndarray            # (N,): spacecraft mass at the output samples [kg]
    arcs: list[Arc] = field(default_factory=list)
    status: str = "succeeded"
    t_final: float = 0.0
    x_final: np.ndarray | None = None
    wall_s: float = 0.0
    exhausted_at_s: float | None = None
    b_windows_moved: list = field(default_factory=list)   # B windows in shadow flown by A (scheduler.moved)


def _latitude_deg(x: np.ndarray) -> float:
    return float(np.degrees(np.arcsin(x[2] / np.linalg.norm(x[:3]))))


def dense_grid(t0: float, t1: float) -> np.ndarray:
    """Uniform samples of [t0, t1], ≤ DENSE_STEP_S apart and ≥ DENSE_MIN_INTERVALS intervals."""
    n = max(DENSE_MIN_INTERVALS, int(ceil((t1 - t0) / DENSE_STEP_S)))
    return np.linspace(t0, t1, n + 1)


def _members(grid: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Mask of the entries of the sorted ``grid`` that are in ``values`` (each value is one of them)."""
    mask = np.zeros(len(grid), dtype=bool)
    mask[np.searchsorted(grid, values)] = True
    return mask


def refined_peak(t: np.ndarray, f: np.ndarray) -> tuple[float, float]:
    """Largest value of a densely sampled smooth f: the parabola through the top sample and its neighbours."""
    k = int(np.argmax(f))
    if 0 < k < len(f) - 1:
        f0, f1, f2 = f[k - 1], f[k], f[k + 1]
        den = f0 - 2.0 * f1 + f2
        if den < 0.0:
            x = 0.5 * (f0 - f2) / den            # vertex offset in samples, |x| ≤ 1/2
            return float(f1 - 0.25 * (f0 - f2) * x), float(t[k] + x * (t[k + 1] - t[k]))
    return float(f[k]), float(t[k])


def _arc_params(settings: ControlSettings, seg, mass_kg: float) -> np.ndarray:
    cp = settings.cp.copy()
    veh = settings.vehicle
    cp[C.CP_UMAX] = 0.0 if veh.thrust_cap_N is None else veh.thrust_cap_N / mass_kg / 1000.0
    cp[C.CP_EXHAUST] = veh.exhaust_kms
    if veh.power is not None and veh.thrust_cap_N is not None:
        pw = veh.power
        cp[C.CP_POWER_1AU], cp[C.CP_P_MIN], cp[C.CP_P_MAX] = pw["array_power_1au_kW"], pw["power_min_kW"], pw["power_max_kW"]
        cp[C.CP_F_MIN_FRAC], cp[C.CP_COUNT], cp[C.CP_THROTTLE] = pw["thrust_min_fraction"], pw["count"], pw["throttle"]
        cp[C.CP_CONICAL] = 1.0 if pw.get("conical", True) else 0.0
        cp = np.concatenate([cp[:C.CP_SIZE], power_params(pw)])
    if seg.controller == "A":
        cp[C.CP_W1], cp[C.CP_W2] = seg.w1, seg.w2
    else:
        cp[C.CP_W1] = cp[C.CP_W2] = cp[C.CP_WA] = cp[C.CP_WE] = 0.0
        cp[C.CP_BANG_EPS] = 0.0        # B keeps the quadratic law (saturated at the cap)
    return cp


def _exhaustion_time(m, t0, td, yd, x0, lam0, dv_empty, settings, cp, lqr: bool) -> float:
    """First t in the arc where its Δv reaches dv_empty (the tank is empty): bracketed by the dense samples,
    refined by re-integrating the arc (Brent) for shooting arcs; linear between samples for LQR arcs."""
    k = int(np.searchsorted(yd[:, 12], dv_empty))
    k = min(max(k, 1), len(td) - 1)
    ta, tb, da, db = td[k - 1], td[k], yd[k - 1, 12], yd[k, 12]
    t_lin = ta + (dv_empty - da) / (db - da) * (tb - ta) if db > da else tb
    if lqr or tb - ta < 1e-6:
        return float(t_lin)
    atol = atol_vector(settings, cp)

    def g(tt):
        if tt <= t0:
            return -dv_empty
        return integrate(m, t0, tt, x0, lam0, np.empty(0), False, settings.rtol, atol).y_final[12] - dv_empty

    try:
        return float(brentq(g, ta, tb, xtol=1e-6, rtol=1e-14))
    except ValueError:
        return float(t_lin)


def _dense_stats(td, yd, F, cp, veh: Vehicle, phi) -> dict:
    """Time on, time below the throttle floor, first excess over the thruster, element errors: dense samples."""
    out: dict = {}
    if len(td) < 2:
        return out
    w = np.empty(len(td))        # trapezoid weights: Σ w = arc length
    dt = np.diff(td)
    w[0], w[-1] = 0.5 * dt[0], 0.5 * dt[-1]
    w[1:-1] = 0.5 * (dt[:-1] + dt[1:])
    ref = veh.thrust_available_N if veh.thrust_available_N is not None else 1e-3
    out["on_time_s"] = float(w[F > 1e-3 * ref].sum())
    out["lit_time_s"] = float((w * phi).sum())
    out["runnable_time_s"] = float(w[phi > 0.0].sum())
    if veh.thrust_min_N is not None:
        out["below_min_time_s"] = float(w[(F < veh.thrust_min_N) & (F > 1e-3 * veh.thrust_min_N)].sum())
    if veh.thrust_available_N is not None:
        over = np.nonzero(F > veh.thrust_available_N * phi * (1.0 + 1e-9) + 1e-12)[0]
        out["first_over_available_s"] = float(td[over[0]]) if len(over) else None
    inc, node = C.plane_angles(yd[:, :6], cp[C.CP_WM], True)
    ref_node = cp[C.CP_OMEGA0] + (cp[C.CP_SSRATE] - cp[C.CP_WM]) * (td - cp[C.CP_T0])
    dn = np.degrees(np.abs((node - ref_node + np.pi) % (2 * np.pi) - np.pi))
    di = np.degrees(np.abs(inc - np.arccos(np.clip(cp[C.CP_COSI_REF], -1.0, 1.0))))
    kn, ki = int(np.argmax(dn)), int(np.argmax(di))
    out.update(node_error_max_deg=float(dn[kn]), node_error_max_t_s=float(td[kn]),
               inclination_error_max_deg=float(di[ki]), inclination_error_max_t_s=float(td[ki]))
    return out


def _solve_segment(settings: ControlSettings, seg, m, cp, t: float, x: np.ndarray, t_query: np.ndarray,
                   tau: float, lqr: bool, guess, h0: float = 0.0, chord: bool = True, reduced: bool = True):
    """One arc's two-point problem solved (the controller the segment names) → (solution, problem).

    ``h0``: the first trial step of the arc's first integration (the previous arc's mean step; 0: automatic);
    ``chord``, ``reduced``: whether the Newton solve may take chord steps, and integrate iterates at the reduced
    tolerance (``shooting.solve_arc``)."""
    if seg.controller == "A":
        problem = ControllerA(cp, tau, settings.residual_rel, settings.residual_abs_kms2, guess)
    elif settings.terminal_target in ("plane", "controllable", "coast"):
        rows = {"plane": (0, 1), "coast": ()}.get(settings.terminal_target)
        if rows is None:
            rows = controllable_rows(seg.reason)
        problem = ControllerBPlane(cp, tau, settings.residual_rel, settings.residual_abs_kms2,
                                   settings.plane_tol_rad, seg.horizon_s, rows=rows)
    else:
        problem = ControllerBFull(cp, settings.schedule.mu, settings.position_tol_km, settings.velocity_tol_kms,
                                  seg.horizon_s)
    if lqr:
        sol = _receding_lqr_solution(m, cp, t, seg.horizon_s, x, t_query, settings)
    elif isinstance(problem, ControllerBPlane):
        sol = _plane_b_solution(problem, m, t, seg.horizon_s, x, t_query, settings, h0, chord, reduced)
    elif isinstance(problem, ControllerBFull):
        sol = _full_b_solution(problem, m, t, seg.horizon_s, x, t_query, settings, h0, chord, reduced)
    elif cp[C.CP_BANG_EPS] > 0:
        sol = _bang_bang_solution(m, cp, t, seg.horizon_s, x, t_query, settings, tau)
        problem = sol.extra["problem"]
    else:
        sol = solve_arc(problem, m, t, seg.horizon_s, x, t_query, settings.solver, settings.max_iterations,
                        settings.rtol, atol_vector(settings, cp), h0=h0, chord=chord, reduced=reduced)
    return sol, problem


_B_PROBE = Segment(0.0, 0.0, "B", "B", 0.0, 0.0, "light probe")
BATTERY_REFITS = 3      # re-solves of an arc with the thrusters' battery use cut where it reaches the reserve


def _battery_track(veh: Vehicle, td, pw: dict, e0_Wh: float):
    """The arc's battery track on its dense samples (None without a battery)."""
    bat = (veh.power or {}).get("battery")
    if bat is None or len(td) < 2:
        return None
    net = pw["array_kW"] - veh.power.get("bus_load_kW", 0.0) - pw["thruster_used_kW"]
    return BAT.track(td, net, pw["from_battery"], e0_Wh, bat)


def simulate(force_model, settings: ControlSettings, x0: np.ndarray, t_out: np.ndarray, t_end: float,
             progress: Callable[[float, str], None] | None = None) -> Simulation:
    """Run the controllers arc by arc from t = 0 to t_end, switching per ``scheduler``."""
    wall = time.perf_counter()
    pf, pi, grav, eph, rot, _ = force_model.model
    mu = force_model.mu
    veh = settings.vehicle
    window_power = None
    if veh.power is not None and veh.thrust_cap_N is not None and settings.terminal_target != "coast":
        def window_power(t0, t1, xx):     # B windows where the thruster cannot run are not planned (issue 16 §4)
            cpw = _arc_params(settings, _B_PROBE, mass)
            if battery is not None and energy_Wh <= battery["soc_min"] * battery["capacity_Wh"]:
                cpw[PW_BAT_UNTIL_S] = t0
            return window_power_factor((pf, pi, grav, eph, rot, cpw), cpw, t0, t1, xx, mu, settings.cp[C.CP_WM])
    sched = Scheduler(settings.schedule, 0.0, t_end, window_power, DARK_MEAN)
    battery = (veh.power or {}).get("battery") if veh.thrust_cap_N is not None else None
    energy_Wh = battery["soc_initial"] * battery["capacity_Wh"] if battery else 0.0
    c_kms = veh.exhaust_kms
    t, x = 0.0, np.asarray(x0, dtype=float).copy()
    dv_total, mass = 0.0, veh.mass_kg
    ts, ys, us, ms, arcs = [], [], [], [], []
    status, exhausted_at = "succeeded", None
    last_lam0: dict[str, np.ndarray] = {}      # warm start: the last converged λ(t0) of each A mode
    h_hint = 0.0                               # first trial step of the next arc's first integration [s]
    no_chord: dict[str, int] = {}              # arcs of each mode still to be solved without chord steps
    no_reduced: dict[str, int] = {}            # … and without reduced-tolerance iterates
    while t < t_end - 1e-9:
        elements = orbit_angles(x, mu, settings.cp[C.CP_WM])
        seg = sched.next_segment(t, x, elements)
        cp = _arc_params(settings, seg, mass)
        m = (pf, pi, grav, eph, rot, cp)
        tau = sqrt(abs(elements[0]) ** 3 / mu)
        lqr = settings.solver == "receding-lqr" and seg.controller == "A"
        guess = last_lam0.get(seg.mode) if (settings.warm_start and seg.controller == "A") else None
        last = seg.t1_s >= t_end - 1e-9
        sel = (t_out >= t) & ((t_out <= seg.t1_s) if last else (t_out < seg.t1_s))
        # a B arc is solved to the end of its window even when the run stops inside it: its terminal target
        # belongs to the window end (a shortened horizon would demand the same correction in less time)
        t_out_seg = t_out[sel]
        t_dense = dense_grid(t, seg.t1_s)
        t_query = np.union1d(t_out_seg, t_dense)
        is_out = _members(t_query, t_out_seg)      # which query times are output samples, which dense ones
        is_dense = _members(t_query, t_dense)
        if battery is not None and energy_Wh <= battery["soc_min"] * battery["capacity_Wh"]:
            cp[PW_BAT_UNTIL_S] = t            # at the reserve: the battery no longer runs the thrusters
        refits = 0
        while True:
            chord, reduced = no_chord.get(seg.mode, 0) == 0, no_reduced.get(seg.mode, 0) == 0
            sol, problem = _solve_segment(settings, seg, m, cp, t, x, t_query, tau, lqr, guess, h_hint, chord,
                                          reduced)
            if battery is None or cp[C.CP_POWER_1AU] <= 0.0 or not sol.run.ok or refits >= BATTERY_REFITS:
                break
            sel_d = is_dense[: len(sol.run.t_out)]
            rd, td_try = sol.run.y_out[sel_d], sol.run.t_out[sel_d]
            pw_try = law_with_power(rd[:, 9:12], cp, rd[:, 12], td_try, rd[:, :6], m)[2]
            tr = _battery_track(veh, td_try, pw_try, energy_Wh)
            if tr is None or tr.reserve_reached_s is None or tr.reserve_reached_s >= cp[PW_BAT_UNTIL_S] - 1e-3:
                break
            cp[PW_BAT_UNTIL_S] = tr.reserve_reached_s
            refits += 1
        for missed, off, allowed in (("chord_missed", no_chord, chord), ("reduced_missed", no_reduced, reduced)):
            if sol.extra.get(missed):
                off[seg.mode] = CHORD_RETRY_ARCS      # that economy cost work on this mode: not on its next arcs
            elif not allowed:
                off[seg.mode] -= 1
        run = sol.run
        if run.ok and run.steps > 0:
            h_hint = (seg.horizon_s - t) / run.steps     # the next arc's first integration starts at this step
        run_t, rows = run.t_out, run.y_out
        complete = len(run_t) == len(t_query)
        truncated = seg.horizon_s > seg.t1_s + 1e-9   # only the last segment: t1 = t_end
        y_end = rows[-1].copy() if (truncated and complete) else run.y_final[:13].copy()
        lam0 = problem.lam0(sol.z)
        out_mask = is_out[: len(run_t)].copy()     # the run's samples are the first of t_query
        dense_mask = is_dense[: len(run_t)]
        td, yd = run_t[dense_mask], rows[dense_mask]
        # tank: the arc empties it where its Δv reaches c ln(m_arc/m_dry)
        arc_end_t = seg.t1_s
        if veh.dry_mass_kg is not None and len(td) > 1 and complete:
            dv_empty = c_kms * np.log(mass / veh.dry_mass_kg) if mass > veh.dry_mass_kg else 0.0
            if y_end[12] > dv_empty:
                t_x = _exhaustion_time(m, t, td, yd, x, lam0, dv_empty, settings, cp, lqr)
                if lqr:
                    y_end = np.array([np.interp(t_x, td, yd[:, q]) for q in range(13)])
                else:
                    y_end = integrate(m, t, t_x, x, lam0, np.empty(0), False, settings.rtol,
                                      atol_vector(settings, cp)).y_final[:13].copy()
                y_end[12] = dv_empty
                keep_o, keep_d = run_t <= t_x, td < t_x
                out_mask &= keep_o
                td, yd = np.append(td[keep_d], t_x), np.vstack([yd[keep_d], y_end])
                arc_end_t, exhausted_at = t_x, t_x
        y_seg, t_seg = rows[out_mask].copy(), run_t[out_mask]
        u_seg = law_with_power(y_seg[:, 9:12], cp, y_seg[:, 12], t_seg, y_seg[:, :6], m)[0] if len(y_seg) else np.empty((0, 3))
        m_seg = mass * np.exp(-y_seg[:, 12] / c_kms)
        y_seg[:, 12] += dv_total
        ts.append(t_seg)
        ys.append(y_seg)
        us.append(u_seg)
        ms.append(m_seg)
        emit = getattr(progress, "partial", None)  # live histories (jobs/partials.py), when recorded
        if emit is not None and len(t_seg):
            emit(t_seg, y_seg, u_seg, m_seg)
        arc_dv = float(y_end[12])
        # dense thrust of the arc: F = m(t) |u(t)|
        u_d, phi_d, pw_d = law_with_power(yd[:, 9:12], cp, yd[:, 12], td, yd[:, :6], m)
        m_d = mass * np.exp(-yd[:, 12] / c_kms)
        un_d = np.linalg.norm(u_d, axis=1)
        F_d = un_d * 1000.0 * m_d
        track = _battery_track(veh, td, pw_d, energy_Wh)
        if track is not None:
            energy_Wh = float(track.energy_Wh[-1])
            pw_d["soc"] = track.energy_Wh / battery["capacity_Wh"]
        peak, t_peak = refined_peak(td, F_d) if len(F_d) else (0.0, t)
        cap = veh.thrust_cap_N
        if cap is not None and len(F_d):     # the parabola may overshoot a flat saturated top; a real excess shows
            peak = min(peak, max(cap, float(F_d.max())))
        keep = np.unique(np.concatenate([np.linspace(0, len(td) - 1, min(len(td), DENSE_KEEP)).astype(int),
                                         [int(np.argmax(F_d))] if len(F_d) else []])).astype(int)
        x_end = y_end[:6].copy()
        mass_end = mass * np.exp(-arc_dv / c_kms)
        stats = _dense_stats(td, yd, F_d, cp, veh, phi_d)
        dv_true = float(np.sum(0.5 * (un_d[1:] + un_d[:-1]) * np.diff(td))) if len(td) > 1 else 0.0
        impulse = float(np.sum(0.5 * (F_d[1:] + F_d[:-1]) * np.diff(td))) if len(td) > 1 else 0.0
        arc = Arc(t, arc_end_t, seg.mode, seg.reason, sol, lam0, arc_dv, _latitude_deg(x), _latitude_deg(x_end),
                  mass_start_kg=mass, mass_end_kg=mass_end, thrust_peak_N=peak, thrust_peak_t_s=t_peak,
                  cap_bound=bool(cap is not None and len(F_d) and F_d.max() >= cap * (1.0 - 1e-6)),
                  softened=bool(sol.extra.get("softened", False)),
                  terminal_reached_fraction=sol.extra.get("terminal_reached_fraction"),
                  dense_t=td[keep], dense_thrust_N=F_d[keep], dense_mass_kg=m_d[keep],
                  dense_power_factor=phi_d[keep], battery=track, battery_refits=refits, impulse_Ns=impulse,
                  dv_true_kms=dv_true if cp[C.CP_POWER_1AU] > 0.0 and (veh.power or {}).get("isp_follows_power") else arc_dv,
                  dense_power={k: np.asarray(v)[keep] for k, v in pw_d.items()} if cp[C.CP_POWER_1AU] > 0.0 else {},
                  **stats)
        if seg.controller == "B":
            h_ref, _n = sun_synchronous_plane(seg.horizon_s, cp)
            hh = _inertial_normal(run.y_final[:6], cp[C.CP_WM])
            arc.plane_error_end_deg = float(np.degrees(np.arccos(np.clip(hh @ h_ref, -1.0, 1.0))))
        arcs.append(arc)
        if not sol.converged:
            status = (f"not converged: arc {len(arcs)} ({seg.mode}, t = {t:.1f}-{seg.t1_s:.1f} s): {sol.message}")
            t, x = seg.t1_s, x_end
            break
        dv_total += arc_dv
        mass = mass_end
        if seg.controller == "A" and not lqr:
            last_lam0[seg.mode] = np.asarray(lam0, dtype=float).copy()
        t, x = arc_end_t, x_end
        if exhausted_at is not None:
            status = f"propellant exhausted at t = {t:.1f} s ({t / 86400.0:.3f} d)"
            break
        if progress is not None:
            progress(min(1.0, t / t_end), f"{seg.mode} arc {len(arcs)}, t = {t / 86400.0:.3f} d, m = {mass:.3f} kg")
    cat = (lambda parts, shape: np.concatenate(parts) if parts else np.empty(shape))
    return Simulation(cat(ts, 0), cat(ys, (0, 13)), cat(us, (0, 3)), cat(ms, 0), arcs, status, t, x,
                      time.perf_counter() - wall, exhausted_at, list(sched.moved))
