"""Controller B (thesis §4.5): w1 = w2 = 0, so ∂L/∂x = 0 and λ̇ = −(∂f/∂x)ᵀλ (eq 4.62 as printed
drops the minus sign of 4.32; we keep it), with terminal conditions on the state:

- ``full-state`` (the thesis): x(tf) = x_target, six conditions (4.63). x_target is the
  uncontrolled state at tf (the first shooting iteration, λ(t0) = 0, is exactly that) with its
  inclination and node replaced by the polar Sun-synchronous values: the orbit keeps its own
  a, e, ω and phase, only its plane is moved.
- ``plane``: only the orbit normal ĥ(tf) (inertial velocity) is prescribed, ψ = [ĥ·n̂_ref,
  ĥ·(ĥ_ref × n̂_ref)] = 0; the other four state directions are free, so λ(tf) = (∂ψ/∂x)ᵀν
  (eq 4.11) with two multipliers ν among the unknowns. Newton from λ(t0) = 0 first; if it stalls (large
  plane changes, e.g. Fig 4.1's 15°), continuation of the target plane (``PlaneHomotopy``,
  ``_plane_b_solution``).
- under a thrust cap, a target out of reach is softened to the farthest target of a continuation that
  converges (``_softened``).
"""

from __future__ import annotations

from math import cos, sin, sqrt

import numpy as np

from orbitdeck.control import cost as C
from orbitdeck.control.arc_problem import FD_U_KMS2, CostateUnknowns, Tally, _CostateTolerance, _lam_scale, _stm_columns, atol_vector
from orbitdeck.control.costates import N_BASE as K_N_BASE
from orbitdeck.control.shooting import ArcSolution, integrate, solve_arc
from orbitdeck.control.scheduler import orbit_angles
from orbitdeck.physics.elements import elements_to_cartesian


def sun_synchronous_plane(t: float, cp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Target orbit normal ĥ_ref and node direction n̂_ref at t, rotating axes."""
    beta = C.reference_node_rotating(t, cp)
    ci = cp[C.CP_COSI_REF]
    si = sqrt(max(0.0, 1.0 - ci * ci))
    h_ref = np.array([si * sin(beta), -si * cos(beta), ci])
    n_ref = np.array([cos(beta), sin(beta), 0.0])
    return h_ref, n_ref


def full_state_target(t: float, x_nat: np.ndarray, cp: np.ndarray, mu: float) -> np.ndarray:
    """x_nat with its (inertial-velocity) inclination and node replaced by the reference ones."""
    wm = cp[C.CP_WM]
    a, e, _i, _raan, argp, nu = orbit_angles(x_nat, mu, wm)
    ci = cp[C.CP_COSI_REF]
    i_ref = float(np.arccos(np.clip(ci, -1, 1)))
    beta = C.reference_node_rotating(t, cp)
    rt, vt = elements_to_cartesian(a, e, i_ref, beta, argp, nu, mu)
    rt, vt = np.ravel(rt), np.ravel(vt)
    return np.concatenate([rt, [vt[0] + wm * rt[1], vt[1] - wm * rt[0], vt[2]]])


def _inertial_normal(x: np.ndarray, wm: float) -> np.ndarray:
    """ĥ = r × v_inertial / |…| of a rotating-frame state (rotating axes)."""
    r = x[:3]
    wx, wy, wz = x[3] - wm * r[1], x[4] + wm * r[0], x[5]
    h = np.array([r[1] * wz - r[2] * wy, r[2] * wx - r[0] * wz, r[0] * wy - r[1] * wx])
    return h / sqrt(h @ h)


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues rotation matrix: right-handed rotation by ``angle`` [rad] about the unit vector ``axis``."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + sin(angle) * K + (1.0 - cos(angle)) * (K @ K)


def plane_constraint(x: np.ndarray, t: float, cp: np.ndarray,
                     frame: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """ψ(x) (2) and ∂ψ/∂x (2×6) of the plane-only terminal condition (inertial h).

    ψ = [ĥ·c0, ĥ·c1] with c0 = n̂_ref, c1 = ĥ_ref × n̂_ref (the target plane's in-plane axes), or the
    rows of ``frame`` (2×3) instead (the continuation's intermediate targets).
    """
    wm = cp[C.CP_WM]
    r = x[:3]
    w = np.array([x[3] - wm * r[1], x[4] + wm * r[0], x[5]])
    h = np.cross(r, w)
    hn = np.linalg.norm(h)
    hh = h / hn
    if frame is None:
        h_ref, n_ref = sun_synchronous_plane(t, cp)
        cs = (n_ref, np.cross(h_ref, n_ref))
    else:
        cs = (frame[0], frame[1])
    psi = np.array([c @ hh for c in cs])
    jac = np.empty((2, 6))
    for k, c in enumerate(cs):
        gh = (c - (c @ hh) * hh) / hn
        gv = np.cross(gh, r)
        gr = np.cross(w, gh)
        gr[0] += wm * gv[1]
        gr[1] -= wm * gv[0]
        jac[k, :3], jac[k, 3:] = gr, gv
    return psi, jac


class PlaneHomotopy:
    """Continuation of the plane target from the orbit's own terminal plane (s = 0) to the reference (s = 1).

    The reference axes (c0, c1) are turned about k = ĥ_ref × ĥ_nat by (1 − s)·θ, θ = ∠(ĥ_ref, ĥ_nat), with
    ĥ_nat the orbit normal of the uncontrolled arc at tf: at s = 0 the uncontrolled arc (λ ≡ 0, ν = 0) solves
    the problem exactly, at s = 1 the target is the reference plane; every intermediate target is a plane
    θ·(1 − s) away from it. Each row keeps its meaning (node row, inclination row) along the path.
    """

    def __init__(self, t1: float, cp: np.ndarray, h_nat: np.ndarray):
        h_ref, n_ref = sun_synchronous_plane(t1, cp)
        self.c = np.array([n_ref, np.cross(h_ref, n_ref)])
        h_nat = h_nat / np.linalg.norm(h_nat)
        k = np.cross(h_ref, h_nat)
        self.theta = float(np.arctan2(np.linalg.norm(k), h_ref @ h_nat))
        self.axis = k / np.linalg.norm(k) if self.theta > 1e-15 else np.array([0.0, 0.0, 1.0])

    def frame(self, s: float) -> np.ndarray:
        return self.c @ rotation_about(self.axis, (1.0 - s) * self.theta).T

    def dframe_ds(self, s: float) -> np.ndarray:
        """d(frame rows)/ds = −θ k × c(s)."""
        return -self.theta * np.cross(self.axis, self.frame(s))


class ControllerBFull(CostateUnknowns):
    """x(tf) = x_target (eq 4.63); unknowns λ(t0), first guess 0 (the uncontrolled arc)."""

    name = "B"

    def __init__(self, cp, mu, pos_tol_km, vel_tol_kms, t1, target=None, guess=None):
        self.cp, self.mu, self.t1 = cp, mu, t1
        self.pos_tol_km, self.vel_tol_kms = pos_tol_km, vel_tol_kms
        self.scale = np.array([1 / pos_tol_km] * 3 + [1 / vel_tol_kms] * 3)
        self.target: np.ndarray | None = target
        self.lam_unit = _lam_scale(cp)
        self._set_guess(guess)

    def first_run_defines_target(self) -> bool:
        """The first integration (λ(t0) = 0, the uncontrolled arc) fixes x_target: it is integrated at the full
        tolerance (``shooting.solve_arc``)."""
        return self.target is None

    def residual(self, run, z, frozen=False):
        if self.target is None:
            self.target = full_state_target(self.t1, run.y_final[:6], self.cp, self.mu)
        return (run.y_final[:6] - self.target) * self.scale

    def jacobian(self, run, z):
        return _stm_columns(run.y_final)[0:6] * self.scale[:, None]

    def fd_steps(self, z):
        dlv = self.lam_unit * FD_U_KMS2 + 1e-6 * np.abs(z[3:6]).max()
        return np.array([dlv / 1000.0] * 3 + [dlv] * 3)


class ControllerBPlane(CostateUnknowns):
    """ψ(x(tf)) = 0 and λ(tf) = (∂ψ/∂x)ᵀν; unknowns [λ(t0), ν].

    ``rows`` picks the conditions: (0, 1) the whole plane; (0,) the node only
    (ψ0 = sin i sin(Ω − β)); (1,) the inclination only (ψ1 = cos i − cos i_ref for a polar target).
    """

    name = "B"

    def __init__(self, cp, tau_s, rel, abs_kms2, plane_tol_rad, t1, guess=None, rows=(0, 1), frame=None,
                 relax=1.0):
        self.cp, self.t1 = cp, t1
        self.rows = list(rows)
        self.k = len(self.rows)
        self.tol = _CostateTolerance(cp, tau_s, rel, abs_kms2)
        self.psi_scale = 1.0 / plane_tol_rad
        self.frame = frame     # None: the reference plane; 2×3 rows: an intermediate target (PlaneHomotopy)
        self.relax = relax     # residual × relax: an intermediate continuation step converges at 1/relax × tol
        self._set_guess(guess, 6 + self.k)

    def _psi(self, x):
        psi, jac = plane_constraint(x, self.t1, self.cp, self.frame)
        return psi[self.rows], jac[self.rows]

    def residual(self, run, z, frozen=False):
        if not frozen:
            self.tol.update(run, z[:6])
        psi, jac = self._psi(run.y_final[:6])
        trans = run.y_final[6:12] - jac.T @ z[6:]
        return np.concatenate([psi * self.psi_scale, trans * self.tol.row_scale()]) * self.relax

    def dresidual_ds(self, run, homotopy: "PlaneHomotopy", s: float) -> np.ndarray:
        """∂F/∂s of the continuation at fixed z: only the ψ rows move with the target frame."""
        hh = _inertial_normal(run.y_final[:6], self.cp[C.CP_WM])
        d = homotopy.dframe_ds(s)[self.rows] @ hh
        return np.concatenate([d * self.psi_scale, np.zeros(6)]) * self.relax

    def jacobian(self, run, z):
        phi = _stm_columns(run.y_final)
        xf = run.y_final[:6].copy()
        _, jac = self._psi(xf)
        nu = z[6:]
        k = self.k
        M = np.empty((6, 6))  # ∂(Ψ_xᵀν)/∂x by central differences
        for q in range(6):
            h = 1e-3 if q < 3 else 1e-6
            xp, xm = xf.copy(), xf.copy()
            xp[q] += h
            xm[q] -= h
            M[:, q] = (self._psi(xp)[1].T @ nu - self._psi(xm)[1].T @ nu) / (2 * h)
        J = np.zeros((6 + k, 6 + k))
        J[0:k, 0:6] = jac @ phi[0:6] * self.psi_scale
        rs = self.tol.row_scale()[:, None]
        J[k:, 0:6] = (phi[6:12] - M @ phi[0:6]) * rs
        J[k:, 6:] = -jac.T * rs
        return J * self.relax

    def fd_steps(self, z):
        s = self.tol.fd_steps(z[:6])
        return np.concatenate([s, [s[3] * 1.6] * self.k])


def controllable_rows(reason: str) -> tuple[int, ...]:
    """Terminal conditions of the "controllable" Controller B target, by window.

    Equator crossing (node-only regime): the inclination only (ψ1) — the node cannot be moved there
    (dΩ/dt ∝ sin θ), the inclination can (di/dt ∝ cos θ) and keeps the orbit polar (thesis §5.3).
    Pole crossing (inclination-only regime, thesis §5.4.1): none — the regime's element, the
    inclination, cannot be moved over the pole, and the node is by that regime's design not
    controlled; demanding it would make one 20°-arc pay the whole node error accumulated while the
    cos-form gradient faded (∝ sin β), the ≈70 N spikes. With no condition B coasts (λ ≡ 0, u = 0).
    """
    if "equator" in reason:
        return (1,)
    if "pole" in reason:
        return ()
    return (0, 1)


PLANE_DIRECT_ITERATIONS = 8      # plane-type B: Newton from λ(t0) = 0 first, at most this many iterations
HOMOTOPY_FIRST_STEP = 0.25      # then target continuation s: 0 → 1, first step Δs
HOMOTOPY_MIN_STEP = 1.0 / 256.0
HOMOTOPY_MAX_SOLVES = 40
HOMOTOPY_RELAX = 1e-3           # intermediate targets are solved to 1000 × the final tolerance


class TargetContinuation:
    """Step a target parameter s from 0 (solved by λ ≡ 0) to 1: Δs halved on a failed solve, doubled after a
    fast one (≤ 3 iterations); ``solve(s, s1, z)`` returns the ArcSolution at s1 from the last converged z."""

    def __init__(self, z0: np.ndarray, work: Tally, max_solves: int):
        self.s, self.ds, self.z, self.work, self.max_solves = 0.0, HOMOTOPY_FIRST_STEP, z0, work, max_solves
        self.solves, self.log, self.best, self.last = 0, [], None, None

    def run(self, solve, on_converged=None) -> "TargetContinuation":
        while self.s < 1.0 and self.solves < self.max_solves:
            s1 = min(1.0, self.s + self.ds)
            sol = solve(self.s, s1, self.z)
            self.solves += 1
            self.work.add(sol)
            self.log.append({"s": s1, "iterations": sol.iterations, "converged": sol.converged})
            self.last = sol
            if sol.converged:
                if on_converged is not None:
                    on_converged(s1, sol)
                self.s, self.z, self.best = s1, sol.z, sol
                if sol.iterations <= 3:
                    self.ds = min(2.0 * self.ds, 1.0)
            else:
                self.ds *= 0.5
                if self.ds < HOMOTOPY_MIN_STEP:
                    break
        return self


def _plane_b_solution(problem: "ControllerBPlane", m, t0, t1, x0, t_out, settings, h0: float = 0.0,
                      chord: bool = True, reduced: bool = True) -> ArcSolution:
    """Plane-type Controller B: Newton from λ(t0) = 0; if that stalls, continuation in the target plane.

    Why the continuation: ψ(x(tf)) = 0 with λ(tf) = Ψ_xᵀν is much more nonlinear than the full-state target
    over a large plane change: the free in-plane directions (the null space of Ψ_x, where λ(tf) must vanish)
    turn with the terminal plane, so a Newton step sized for the linearization overshoots. On the 15° Fig 4.1
    case the full step raises the residual ~300× and the damped steps crawl (17 iterations with a 12-iteration
    plateau; none within 12; 70° → 90° not at all). Turning the target from the uncontrolled arc's own terminal
    plane (exactly solved by λ ≡ 0) to the reference in steps Δs (halved on failure, doubled after fast steps),
    each started from the tangent predictor z + Δs·dz/ds (dz/ds = −J⁻¹ ∂F/∂s, J from the last converged
    solve), keeps every Newton solve in its quadratic range.
    """
    atol = atol_vector(settings, problem.cp)
    cap = min(settings.max_iterations, PLANE_DIRECT_ITERATIONS)
    direct = solve_arc(problem, m, t0, t1, x0, t_out, settings.solver, cap, settings.rtol, atol, h0=h0, chord=chord,
                       reduced=reduced)
    if direct.converged or problem.k == 0:
        return direct
    nat = integrate(m, t0, t1, x0, np.zeros(6), t_out, False, settings.rtol, atol)
    if not nat.ok:
        return direct
    path = PlaneHomotopy(t1, problem.cp, _inertial_normal(nat.y_final[:6], problem.cp[C.CP_WM]))
    work = Tally().add(direct)
    work.add_run(nat)
    capped = problem.cp[C.CP_UMAX] > 0
    state = {"slope": np.zeros(6 + problem.k), "step": None}

    def solve(s0, s1, z):
        final = s1 >= 1.0
        step = ControllerBPlane(problem.cp, problem.tol.tau, problem.tol.rel, problem.tol.abs,
                                1.0 / problem.psi_scale, t1, guess=z + (s1 - s0) * state["slope"], rows=problem.rows,
                                frame=path.frame(s1), relax=1.0 if final else HOMOTOPY_RELAX)
        state["step"] = step
        return solve_arc(step, m, t0, t1, x0, t_out if (final or capped) else t_out[:0], settings.solver,
                         settings.max_iterations, settings.rtol, atol, final_jacobian=True, need_dv=final or capped)

    def tangent(s1, sol):   # predictor dz/ds = −J⁻¹ ∂F/∂s from the variational equations
        state["slope"] = np.zeros(6 + problem.k)
        if sol.run.y_final.size > K_N_BASE:
            step = state["step"]
            try:
                state["slope"] = -np.linalg.solve(step.jacobian(sol.run, sol.z), step.dresidual_ds(sol.run, path, s1))
            except np.linalg.LinAlgError:
                pass

    cont = TargetContinuation(np.zeros(6 + problem.k), work, HOMOTOPY_MAX_SOLVES).run(solve, tangent)
    s, ds, solves, log, best = cont.s, cont.ds, cont.solves, cont.log, cont.best
    sol = cont.last or direct
    converged = s >= 1.0 and sol.converged
    if not converged and capped:
        return _softened(best, nat if best is None else None, s, work, m, t0, t1, x0, t_out, settings, problem.cp,
                         {"continuation": log, "plane_change_deg": float(np.degrees(path.theta))})
    msg = "" if converged else (
        f"plane target not reached: Newton from λ(t0) = 0 stalled ({direct.message}) and the target continuation "
        f"stopped at s = {s:.4g} of 1 after {solves} solves (last step Δs = {ds:.3g}): {sol.message}")
    out = work.solution(converged, sol.z, sol.run, msg,
                        {"continuation": log, "plane_change_deg": float(np.degrees(path.theta))})
    return out


def _softened(best: ArcSolution | None, nat, s: float, work: Tally, m, t0, t1, x0, t_out, settings, cp,
              extra: dict) -> ArcSolution:
    """A capped Controller B arc whose terminal target cannot be reached under the cap: the terminal condition
    is softened to the farthest target of the continuation that converged, s of the way (0 = coast: λ ≡ 0)."""
    if best is None:
        if nat is None or not nat.ok:
            nat = integrate(m, t0, t1, x0, np.zeros(6), t_out, False, settings.rtol, atol_vector(settings, cp))
        z = np.zeros(6)
        run = nat
        s = 0.0
    else:
        z, run = best.z, best.run
    extra = dict(extra, softened=True, terminal_reached_fraction=float(s))
    msg = (f"thrust cap binds: the terminal target is out of reach; softened to {s:.3g} of the way "
           "(the farthest continuation target that converged)")
    return work.solution(True, z, run, msg, extra)


FULL_B_MAX_SOLVES = 16


def _full_b_solution(problem: "ControllerBFull", m, t0, t1, x0, t_out, settings, h0: float = 0.0,
                     chord: bool = True, reduced: bool = True) -> ArcSolution:
    """Full-state Controller B (eq 4.63). Under a thrust cap, if Newton fails, the target is continued from the
    uncontrolled terminal state (s = 0, solved by λ ≡ 0) towards x_target (s = 1), x(s) = x_nat + s (x_target −
    x_nat), and the farthest converged target is kept (``_softened``)."""
    atol = atol_vector(settings, problem.cp)
    direct = solve_arc(problem, m, t0, t1, x0, t_out, settings.solver, settings.max_iterations, settings.rtol, atol,
                       h0=h0, chord=chord, reduced=reduced)
    if direct.converged or problem.cp[C.CP_UMAX] <= 0 or problem.target is None:
        return direct
    nat = integrate(m, t0, t1, x0, np.zeros(6), t_out, False, settings.rtol, atol)
    if not nat.ok:
        return direct
    x_nat, x_goal = nat.y_final[:6].copy(), problem.target.copy()
    work = Tally().add(direct)
    work.add_run(nat)

    def solve(s0, s1, z):
        step = ControllerBFull(problem.cp, problem.mu, problem.pos_tol_km, problem.vel_tol_kms, t1,
                               target=x_nat + s1 * (x_goal - x_nat), guess=z)
        return solve_arc(step, m, t0, t1, x0, t_out, settings.solver, settings.max_iterations, settings.rtol, atol)

    cont = TargetContinuation(np.zeros(6), work, FULL_B_MAX_SOLVES).run(solve)
    if cont.s >= 1.0:
        cont.best.extra["continuation"] = cont.log
        return cont.best
    s, best, log = cont.s, cont.best, cont.log
    return _softened(best, nat, s, work, m, t0, t1, x0, t_out, settings, problem.cp, {"continuation": log})
