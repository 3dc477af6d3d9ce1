"""Indirect single shooting for one arc: find the unknown initial costates (thesis §4.2).

Two Newton solvers on the same residual F(z) (z = λ(t0), plus multipliers for some terminal
conditions; F is built by the controller, see ``controllers``):

- ``transition-matrix``: the thesis' algorithm, steps 1-7 of §4.2: integrate with the guess
  (first guess λ(t0) = 0), build the transition matrix ∂F/∂z column by column from n further
  integrations with one unknown perturbed (finite differences), correct z by eq 4.17-4.18,
  repeat. n + 1 integrations of the 13-D system per iteration.
- ``stm``: the same Newton step with ∂F/∂z from the variational equations integrated along
  (``costates.state_costate_stm_rhs``), one 85-D integration per iteration, with step halving
  when a full step would increase the residual; an iterate forecast to converge is integrated
  13-D only (its Jacobian is not needed); without a thrust cap, chord steps (``solve_arc``).

Every residual is scaled by its tolerance, so convergence means ‖F‖∞ ≤ 1. An arc that does not
converge in ``max_iterations`` returns ``converged = False`` with its residual history; callers
must surface it (never use the result silently).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from orbitdeck.control import cost as C
from orbitdeck.control import costates as K
from orbitdeck.propagation import integrator as itg

_NO_EVENTS = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))


@dataclass
class Integration:
    t_out: np.ndarray
    y_out: np.ndarray         # (n_out, 13) samples at t_out
    y_final: np.ndarray       # 13 or 85
    steps: int
    rhs_evaluations: int
    status: int
    step_s: float = 0.0       # the step size to continue with (a warm first step for the next integration)
    dv_exact: bool = True     # Δv = ∫|u| dt integrated to the tolerance (False: left out of the error control)
    tolerance_factor: float = 1.0   # > 1: a Newton iterate integrated at rtol, atol × this (``solve_arc``)

    @property
    def ok(self) -> bool:
        return self.status == itg.STATUS_DONE


@dataclass
class ArcSolution:
    converged: bool
    iterations: int
    residual_history: list[float]
    integrations: int
    steps: int
    rhs_evaluations: int
    wall_s: float
    z: np.ndarray
    run: Integration
    message: str = ""
    extra: dict = field(default_factory=dict)


def dv_feeds_back(cp: np.ndarray) -> bool:
    """Whether the arc's Δv enters its dynamics: through the thrust cap u_max(Δv) = F_max/m(t) (and the power
    model, which needs the cap). Without a cap Δv = ∫|u| dt is a quadrature the state and costates never read."""
    return bool(cp[C.CP_UMAX] > 0.0)


def integrate(m, t0: float, t1: float, x0: np.ndarray, lam0: np.ndarray, t_out: np.ndarray, with_stm: bool,
              rtol: float, atol13: np.ndarray, max_steps: int = 2_000_000, h0: float = 0.0,
              exact_dv: bool = True) -> Integration:
    """Integrate state + costates (and optionally the variational columns) from t0 to t1.

    ``h0`` > 0: the first trial step [s] (0: Hairer's automatic guess, which starts ~1e3× too small and takes
    4-5 steps to reach the arc's step). ``exact_dv`` False leaves the Δv quadrature out of the step-size control
    (only where it does not feed back, ``dv_feeds_back``): |u| has a kink wherever λ_v passes near zero
    (every B arc), which the control resolves with 10-15 rejected steps; a Newton iterate whose Δv is not
    used need not pay them. The other components keep the same RMS tolerance."""
    n_ctrl = K.N_BASE if exact_dv else K.N_BASE - 1    # components under the error control
    atol_base = np.ascontiguousarray(atol13, dtype=np.float64)
    if not exact_dv:
        atol_base = atol_base.copy()
        atol_base[K.IDX_DV] = 1e30
    if with_stm:
        y0 = np.zeros(K.N_STM)
        for j in range(K.N_UNKNOWN):
            y0[K.N_BASE + 12 * j + 6 + j] = 1.0  # ∂λ(t0)/∂λ_j(t0) = e_j
        factor = np.sqrt(n_ctrl / K.N_STM)       # the RMS error norm counts every component
        atol = np.full(K.N_STM, 1e30)
        atol[: K.N_BASE] = atol_base * factor
        rhs = K.state_costate_stm_rhs
    else:
        y0 = np.zeros(K.N_BASE)
        factor = np.sqrt(n_ctrl / K.N_BASE)
        atol = atol_base * factor if not exact_dv else atol_base
        rhs = K.state_costate_rhs
    rt = rtol * factor
    y0[0:6] = x0
    y0[6:12] = lam0
    t_out = np.ascontiguousarray(t_out, dtype=np.float64)
    # dop853_h takes the rhs as a typed function pointer (RHS_SIG): no specialization on our rhs is
    # compiled into (and cached with) the integrator; function_pointer resolves its address once
    r = itg.dop853_h(itg.function_pointer(rhs), itg.function_pointer(itg.no_events), m, float(t0), y0, float(t1),
                     t_out, rt, atol, 0.0, 0, _NO_EVENTS[0], _NO_EVENTS[1], max_steps, min(float(h0), t1 - t0))
    y_out, n_out, _et, _ek, _ey, _ne, status, nsteps, nfev, _tf, y_final, h_next = r
    return Integration(t_out[:n_out], np.ascontiguousarray(y_out[:n_out, : K.N_BASE]), y_final.copy(), int(nsteps),
                       int(nfev), int(status), float(h_next), exact_dv)


ITERATE_TOL_FACTOR = 100.0   # stm solver, no cap: iterates not forecast to converge at rtol, atol × this …
ITERATE_RTOL_MAX = 1e-10     # … but never above this rtol


def converges_next(history: list[float], rate_exponent: float = 1.5) -> bool:
    """Whether the next Newton iterate is expected to meet the tolerance (scaled residual ≤ 1): the
    last reduction ratio q applied as q^1.5 (between a repeated linear rate, q, and quadratic
    convergence, q²), with a margin of 10. On the thesis' 50-day arcs (q ≈ 1e-4, last residual 2-90)
    and the 365-day campaign's (q ≈ 2e-3, last residual 500-650) it foresees every final iterate.
    A chord step converges linearly: ``rate_exponent`` 1."""
    if len(history) < 2 or history[-2] <= 0.0:
        return False
    return 10.0 * history[-1] * (history[-1] / history[-2]) ** rate_exponent < 1.0


def solve_arc(problem, m, t0: float, t1: float, x0: np.ndarray, t_out: np.ndarray, solver: str,
              max_iterations: int, rtol: float, atol13: np.ndarray, final_jacobian: bool = False,
              h0: float = 0.0, need_dv: bool = True, chord: bool = True, reduced: bool = True) -> ArcSolution:
    """Newton on problem.residual(z) = 0 for one arc; see the module docstring.

    With the ``stm`` solver, an iterate forecast to converge (``converges_next``) is integrated without
    the variational columns (13-D instead of 85-D: 55 % of the CPU time); if it does not converge after
    all, it is integrated again with them for the next Newton step. ``final_jacobian`` keeps the
    columns on every iterate (for callers that use the converged arc's Jacobian). Only an iterate
    forecast to converge, or a nonzero first guess (a warm start), is sampled at ``t_out`` (dense
    output: 3 more evaluations per step); an accepted arc without its samples is integrated once
    more with them.

    With ``chord`` and where Δv does not feed back (no thrust cap: the problem is smooth and mildly nonlinear,
    Newton's first step cuts the residual by 1e-4 on the thesis' arcs) the ``stm`` solver takes chord steps: the
    Jacobian of the last integration with columns (at its z, with the current residual scaling) serves the
    following iterates, which are integrated 13-D only, while the last ratio, applied linearly, foresees
    convergence at the next iterate (``converges_next`` with exponent 1); otherwise the columns are integrated
    at the current iterate and Newton goes on (``extra["chord_missed"]``: callers may then skip the chord on
    similar arcs). The converged arc is the same to the tolerance.

    With the ``stm`` solver and no cap, an iterate not forecast to converge is integrated at
    ``ITERATE_TOL_FACTOR`` × the tolerances (rtol ≤ ``ITERATE_RTOL_MAX``; 8th order: 1.8× longer steps): its
    residual (≫ 1 in tolerance units) and Jacobian only steer Newton, and an integration error of ~1e-2 of the
    residual tolerance costs nothing there. An iterate that meets the tolerance all the same is integrated
    again at the full tolerance and judged on that residual (if it fails there, the solve goes on at the full
    tolerance, and ``extra["reduced_missed"]`` tells the caller, who may then solve similar arcs without it
    (``reduced`` False): on the in-plane periapsis-hold preset it happened on A-node arcs again and again, whose
    iterations went from 2-3 to 5-6); the accepted arc is always a full-tolerance integration. The first integration is at the full
    tolerance where it defines the target (``problem.first_run_defines_target``: Controller B's full state).
    Under a cap (saturated, switching controls) the reduced tolerance misleads Newton: not used.

    Only a sampled iterate (or any, when Δv feeds back: ``dv_feeds_back``) integrates Δv to the tolerance: the
    Newton residuals never read it, and the accepted arc is always a sampled integration when samples are asked
    for. With ``t_out`` empty every iterate integrates it, unless ``need_dv`` is False (a continuation's
    intermediate target). Each integration after the first starts at the previous one's mean step; ``h0`` is the
    first one's (0: automatic)."""
    wall = time.perf_counter()
    z = problem.guess()
    history: list[float] = []
    n_int = steps = nfev = 0
    use_stm = solver == "stm"
    dv_coupled = dv_feeds_back(m[5])
    f_iter = min(ITERATE_TOL_FACTOR, ITERATE_RTOL_MAX / rtol)
    reduced_ok = reduced and use_stm and not dv_coupled and f_iter > 1.0   # iterates at the reduced tolerance
    h_start = {1.0: h0, f_iter: h0 * max(f_iter, 1.0) ** 0.125}   # first steps, by tolerance factor

    def run(zz, stm, samples=True, full_tolerance=False):
        nonlocal n_int, steps, nfev
        f = 1.0 if (samples or full_tolerance or not reduced_ok) else f_iter
        res = integrate(m, t0, t1, x0, problem.lam0(zz), t_out if samples else t_out[:0], stm, rtol * f, atol13 * f,
                        h0=h_start[f], exact_dv=dv_coupled or (need_dv and (samples or len(t_out) == 0)))
        res.tolerance_factor = f
        n_int += 1
        steps += res.steps
        nfev += res.rhs_evaluations
        if res.ok and res.steps > 0:
            h_start[f] = (t1 - t0) / res.steps     # the next integration at f starts at this one's mean step
        return res

    first_exact = bool(getattr(problem, "first_run_defines_target", lambda: False)())
    cur = run(z, use_stm, samples=bool(np.any(z)), full_tolerance=first_exact)  # a warm start may be accepted as it is
    if not cur.ok:
        return ArcSolution(False, 0, history, n_int, steps, nfev, time.perf_counter() - wall, z, cur,
                           f"integration failed (status {cur.status})")
    F = problem.residual(cur, z)
    history.append(float(np.max(np.abs(F))))
    iterations = 0
    chord = chord and use_stm and not final_jacobian and not dv_coupled
    chord_missed = reduced_missed = False
    jac_run, jac_z, stale = None, z, True      # the integration (with columns) the Jacobian comes from, and its z
    while True:
        while history[-1] > 1.0 and iterations < max_iterations:
            if chord and not stale and not converges_next(history, 1.0):
                stale, chord, chord_missed = True, False, True    # the chord would need more steps: Newton from here
            if use_stm and stale:
                if cur.y_final.size == K.N_BASE:  # forecast missed or chord too slow: the Jacobian at z after all
                    cur = run(z, True, samples=False)
                    if not cur.ok:
                        break
                    F = problem.residual(cur, z)
                jac_run, jac_z, stale = cur, z, not chord
            if use_stm:
                J = problem.jacobian(jac_run, jac_z)   # with the current residual scaling
            else:
                J = np.empty((F.size, z.size))
                steps_fd = problem.fd_steps(z)
                for j in range(z.size):
                    zp = z.copy()
                    zp[j] += steps_fd[j]
                    pert = run(zp, False, samples=False)
                    J[:, j] = (problem.residual(pert, zp, frozen=True) - F) / steps_fd[j]
            try:
                dz = np.linalg.solve(J, -F)
            except np.linalg.LinAlgError:
                dz = np.linalg.lstsq(J, -F, rcond=None)[0]
            iterations += 1
            alpha = 1.0
            base = float(np.linalg.norm(F))
            final_next = converges_next(history, 1.0 if (chord and jac_z is not z) else 1.5)
            stm_next = use_stm and (final_jacobian or not (final_next or chord))
            for _halving in range(6 if use_stm else 1):
                z_try = z + alpha * dz
                nxt = run(z_try, stm_next, samples=final_next)
                # accept on the 2-norm with the current scaling (the tolerance scale moves with max|u|)
                ok = nxt.ok and (not use_stm or alpha < 0.05
                                 or float(np.linalg.norm(problem.residual(nxt, z_try, frozen=True))) < base)
                if ok:
                    break
                alpha *= 0.5
            if not nxt.ok:
                return ArcSolution(False, iterations, history, n_int, steps, nfev, time.perf_counter() - wall, z, cur,
                                   f"integration failed (status {nxt.status}) during iteration {iterations}")
            z, cur, F = z_try, nxt, problem.residual(nxt, z_try)
            history.append(float(np.max(np.abs(F))))
            if not np.isfinite(history[-1]):
                break
            if use_stm and not chord:
                stale = True
        if history[-1] <= 1.0 and cur.ok and cur.tolerance_factor != 1.0:
            # met the tolerance on a reduced-tolerance iterate: judged again at the full tolerance
            cur = run(z, use_stm and final_jacobian, samples=True, full_tolerance=True)
            if not cur.ok:
                return ArcSolution(False, iterations, history, n_int, steps, nfev, time.perf_counter() - wall, z, cur,
                                   f"integration failed (status {cur.status}) at the full tolerance")
            F = problem.residual(cur, z)
            history[-1] = float(np.max(np.abs(F)))
            stale = True
            reduced_ok = history[-1] <= 1.0     # the reduced tolerance misled the solve: full tolerance from here
            reduced_missed = reduced_missed or not reduced_ok   # and the caller's next arcs of this mode without it
            continue
        break
    converged = history[-1] <= 1.0
    if len(cur.t_out) < len(t_out) and cur.ok:  # the accepted arc was integrated without its samples (or Δv)
        cur = run(z, use_stm and final_jacobian)
    msg = "" if converged else (
        f"not converged after {iterations} iterations: scaled residual {history[-1]:.3g} (tolerance 1)"
    )
    return ArcSolution(converged, iterations, history, n_int, steps, nfev, time.perf_counter() - wall, z, cur, msg,
                       {"chord_missed": chord_missed, "reduced_missed": reduced_missed})
