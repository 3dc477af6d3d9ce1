"""A compiled fixed-step 8th-order Gauss-Jackson integrator (summed Störmer-Cowell, PECE) for
r̈ = a(t, r, ṙ), with a DOP853 start, dense output and the DOP853 integrator's events.

Why Gauss-Jackson (and not a variable-step Adams-Bashforth-Moulton): the lunar orbits of this
product are near-circular, where a fixed step loses nothing to a variable one, and for a
second-order system the double summation integrates the position directly, with a local error
O(h^10) and a far smaller error constant than an 8th-order Adams method applied to the
first-order system, at two acceleration evaluations per step (predict, evaluate, correct,
evaluate). Velocity-dependent terms (Coriolis in the rotating frame) enter through the
predicted and corrected velocity, as in Berry & Healy (J. Astronaut. Sci. 52, 2004) §4.

- Start: nine nodes t_0 … t_0 + 8h from the compiled DOP853 at rtol ``START_RTOL`` (events and
  outputs inside the start come from DOP853's own dense output); the sums are initialised at the
  centred node 4 and carried to node 8 (Berry & Healy eqs 73-74).
- Step: ²s_{n+1} = ²s_n + ¹s_n + a_n/2; predictor r, v from the stencil n−8…n extrapolated to
  n+1; a_{n+1} evaluated; corrector with the stencil n−7…n+1; a_{n+1} evaluated again and
  ¹s_{n+1} = ¹s_n + (a_n + a_{n+1})/2 (coefficients: ``gauss_jackson_coefficients``).
- Dense output inside [t_n, t_{n+1}]: r(t_n + σh) = r_n + σh v_n + h² Σ_k J_k(σ) a_k,
  v = v_n + h Σ_k I_k(σ) a_k, the double and single integrals of the degree-8 interpolant of the
  stencil n−7…n+1 (local error O(h^10), the method's own order).
- Events: the sign of each event component is checked at every node and a crossing is located
  on the dense output (``event_location``), exactly as DOP853 does.

The step is fixed: h = span / ceil(span / step_s), so t_end is a node. A span of fewer than
``MIN_STEPS`` steps is integrated by the start (DOP853) alone.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numba as nb
import numpy as np
from numba import types

from orbitdeck.propagation import integrator as itg
from orbitdeck.propagation.dense_output import DENSE_POLYNOMIAL, event_crossed, record_step_events
from orbitdeck.propagation.dense_output import polynomial_dense as _dense_eval
from orbitdeck.propagation.integrator import MAX_EVENTS, MODEL_TYPE, EventType, RhsType

f8 = types.float64
i8 = types.int64
vec = types.float64[::1]
mat = types.float64[:, ::1]
ivec = types.int64[::1]

NODES = 9  # stencil: 8th order
DENSE_TERMS = NODES + 2  # σ^0 … σ^10
START_RTOL = 1e-14  # DOP853 tolerance of the nine start nodes (their error enters the sums once)
START_ATOL_KM = 1e-12
MIN_STEPS = 2 * NODES
DEFAULT_STEP_S = 30.0

# coef rows: 0 α predictor, 1 β predictor, 2 α corrector, 3 β corrector, 4 α start, 5 β start (first
# NODES columns); 6 … 6+NODES−1 dense velocity I_k(σ); 6+NODES … 6+2·NODES−1 dense position J_k(σ)
ROW_DENSE_V = 6
ROW_DENSE_R = 6 + NODES

GJ_RESULT_TYPE = types.Tuple((mat, i8, vec, ivec, mat, i8, i8, i8, i8, f8, vec))


def coefficient_matrix() -> np.ndarray:
    """The rows above as one C-contiguous array for the compiled stepper."""
    from orbitdeck.propagation.gauss_jackson_coefficients import gauss_jackson_tables

    tab = gauss_jackson_tables()
    coef = np.zeros((6 + 2 * NODES, DENSE_TERMS))
    for row, name in enumerate(("alpha_predictor", "beta_predictor", "alpha_corrector", "beta_corrector",
                                "alpha_start", "beta_start")):
        coef[row, :NODES] = tab[name]
    coef[ROW_DENSE_V:ROW_DENSE_R] = tab["dense_velocity"]
    coef[ROW_DENSE_R:] = tab["dense_position"]
    return coef


@nb.njit(cache=True)
def _dense_polynomial(coef, acc, y_old, h, P):
    """σ-polynomial coefficients of r and v on [t_n, t_n + h] from the stencil n−7…n+1 in ``acc``."""
    q = acc.shape[1]
    h2 = h * h
    for p in range(DENSE_TERMS):
        for i in range(q):
            sv = 0.0
            sr = 0.0
            for k in range(NODES):
                sv += coef[ROW_DENSE_V + k, p] * acc[k, i]
                sr += coef[ROW_DENSE_R + k, p] * acc[k, i]
            P[p, i] = h2 * sr
            P[p, q + i] = h * sv
    for i in range(q):
        P[0, i] += y_old[i]
        P[1, i] += h * y_old[q + i]
        P[0, q + i] += y_old[q + i]


@nb.njit(cache=True, inline="always")
def _weighted(coef, row, acc, i):
    s = 0.0
    for k in range(NODES):
        s += coef[row, k] * acc[k, i]
    return s


@nb.njit(types.void(RhsType, MODEL_TYPE, f8, f8, mat, mat, mat, mat), cache=True)
def gauss_jackson_start(rhs, m, t0, h, nodes, acc, sums, coef):
    """Accelerations at the nine start nodes (rows of ``nodes``) and the sums ¹s, ²s at node 8,
    initialised at the centred node 4 (Berry & Healy eqs 73-74)."""
    n = nodes.shape[1]
    q = n // 2
    f = np.empty(n)
    for k in range(NODES):
        rhs(t0 + k * h, nodes[k].copy(), m, f)
        for i in range(q):
            acc[k, i] = f[q + i]
    for i in range(q):
        s1 = nodes[4, q + i] / h - _weighted(coef, 5, acc, i)
        s2 = nodes[4, i] / (h * h) - _weighted(coef, 4, acc, i)
        for k in range(4, NODES - 1):
            s2 = s2 + s1 + 0.5 * acc[k, i]
            s1 = s1 + 0.5 * (acc[k, i] + acc[k + 1, i])
        sums[0, i] = s1
        sums[1, i] = s2


@nb.njit(GJ_RESULT_TYPE(RhsType, EventType, MODEL_TYPE, f8, f8, i8, i8, i8, f8, vec, mat, mat, vec, i8, ivec, ivec,
                        mat), cache=True)
def gauss_jackson_steps(rhs, event, m, t0, h, k_begin, k_end, k_last, t_last, y, acc, sums, t_out, n_events,
                        ev_terminal, ev_direction, coef):
    """Steps from node k_begin to k_end (t_k = t0 + k h; node k_last is exactly t_last, the end of the
    run) with PECE Gauss-Jackson.

    ``y`` (state at node k_begin), ``acc`` (accelerations at nodes k−8…k) and ``sums`` (¹s, ²s at
    node k) are updated in place, so that the next call continues. Returns the DOP853-shaped
    (y_out, n_out, ev_t, ev_k, ev_y, n_ev, status, k_reached, nfev, t_final, y_final) for the
    output times ``t_out`` (sorted, inside (t_k_begin, t_k_end])."""
    n = y.shape[0]
    q = n // 2
    h2 = h * h
    n_out_total = t_out.shape[0]
    y_out = np.empty((n_out_total, n))
    ev_t = np.empty(MAX_EVENTS)
    ev_k = np.empty(MAX_EVENTS, dtype=np.int64)
    ev_y = np.empty((MAX_EVENTS, n))
    ne = max(n_events, 1)
    g_old = np.empty(ne)
    g_new = np.empty(ne)
    g_tmp = np.empty(ne)
    root_t = np.empty(ne)
    y_old = y.copy()
    y_new = np.empty(n)
    ytmp = np.empty(n)
    f = np.empty(n)
    P = np.empty((DENSE_TERMS, n))
    s1_new = np.empty(q)
    s2_new = np.empty(q)
    n_ev = 0
    out_i = 0
    nfev = 0
    status = itg.STATUS_DONE
    if n_events > 0:
        event(t0 + k_begin * h, y, m, g_old)
    k = k_begin
    t_stop = t0 + k * h
    while k < k_end:
        if n_ev + n_events > MAX_EVENTS:
            status = itg.STATUS_EVENT_BUFFER_FULL
            break
        t_n = t0 + k * h
        t_new = t_last if k + 1 == k_last else t0 + (k + 1) * h
        y_old[:] = y
        # Predict
        for i in range(q):
            s2_new[i] = sums[1, i] + sums[0, i] + 0.5 * acc[NODES - 1, i]
            y_new[i] = h2 * (s2_new[i] + _weighted(coef, 0, acc, i))
            y_new[q + i] = h * (sums[0, i] + 0.5 * acc[NODES - 1, i] + _weighted(coef, 1, acc, i))
        rhs(t_new, y_new, m, f)
        for j in range(NODES - 1):
            for i in range(q):
                acc[j, i] = acc[j + 1, i]
        for i in range(q):
            acc[NODES - 1, i] = f[q + i]
        # Correct with the stencil n−7 … n+1, evaluate again
        for i in range(q):
            s1_new[i] = sums[0, i] + 0.5 * (acc[NODES - 2, i] + acc[NODES - 1, i])
            y_new[i] = h2 * (s2_new[i] + _weighted(coef, 2, acc, i))
            y_new[q + i] = h * (s1_new[i] + _weighted(coef, 3, acc, i))
        rhs(t_new, y_new, m, f)
        nfev += 2
        for i in range(q):
            acc[NODES - 1, i] = f[q + i]
            sums[0, i] = sums[0, i] + 0.5 * (acc[NODES - 2, i] + acc[NODES - 1, i])
            sums[1, i] = s2_new[i]
        y[:] = y_new
        k += 1
        t_stop = t_new
        # Events at the new node; dense output only when a crossing or an output time is inside
        n_cross = 0
        if n_events > 0:
            event(t_new, y_new, m, g_new)
            for e in range(n_events):
                if event_crossed(g_old[e], g_new[e], ev_direction[e]):
                    n_cross += 1
        need_dense = n_cross > 0 or (out_i < n_out_total and t_out[out_i] < t_new)
        if need_dense:
            _dense_polynomial(coef, acc, y_old, h, P)
        if n_cross > 0:
            n_ev, ev_status, ev_stop = record_step_events(DENSE_POLYNOMIAL, P, y_old, event, m, t_n, h, g_old, g_new,
                                                          n_events, ev_terminal, ev_direction, root_t, ev_t, ev_k,
                                                          ev_y, n_ev, ytmp, g_tmp)
            if ev_status != itg.STATUS_DONE:
                status, t_stop = ev_status, ev_stop
        while out_i < n_out_total and t_out[out_i] <= t_stop:
            x = (t_out[out_i] - t_n) / h
            if x >= 1.0 - 1e-12:
                y_out[out_i] = y_new
            else:
                _dense_eval(P, y_old, x, y_out[out_i])
            out_i += 1
        if status != itg.STATUS_DONE:
            _dense_eval(P, y_old, (t_stop - t_n) / h, ytmp)
            y[:] = ytmp
            break
        if n_events > 0:
            g_old[:n_events] = g_new[:n_events]
    return (y_out, out_i, ev_t[:n_ev].copy(), ev_k[:n_ev].copy(), ev_y[:n_ev].copy(), n_ev, status, k, nfev,
            t_stop, y.copy())


def grid_step(span_s: float, step_s: float) -> tuple[int, float]:
    """The number of steps n and the step h = span / n ≤ ``step_s`` (node n is t_end)."""
    n = max(1, math.ceil(span_s / step_s - 1e-9))
    return n, span_s / n


def propagate_gauss_jackson(force_model, t0: float, y0: np.ndarray, t_end: float, t_out: np.ndarray,
                            step_s: float = DEFAULT_STEP_S, progress: Callable[[float, str], None] | None = None,
                            events=None, rhs=None, chunks: int = 50):
    """Gauss-Jackson from t0 to t_end with outputs at ``t_out``: the ``Trajectory`` of
    :func:`orbitdeck.propagation.propagate.propagate` (``steps`` counts the Gauss-Jackson steps)."""
    from orbitdeck.physics.dynamics import state_rhs
    from orbitdeck.propagation.events import EventConfig, lunar_events
    from orbitdeck.propagation.propagate import STATUS_TEXT, Trajectory, atol_vector, event_model, propagate

    rhs = itg.function_pointer(state_rhs if rhs is None else rhs)
    event_fn = itg.function_pointer(lunar_events)
    events = EventConfig() if events is None else events
    n_grid, h = grid_step(t_end - t0, step_s)
    if n_grid < MIN_STEPS:
        return propagate(force_model, t0, y0, t_end, t_out, START_RTOL, START_ATOL_KM, progress, events, rhs,
                         chunks=1)
    wall = time.perf_counter()
    m, labels, term, direc = event_model(force_model, events)
    n_ev = len(labels)
    y = np.ascontiguousarray(y0, dtype=np.float64)
    n = y.size
    t_out = np.ascontiguousarray(t_out, dtype=np.float64)
    ts, ys, evs = [], [], []

    def collect(y_rows, t_rows, ev_t, ev_k, ev_y):
        ys.append(y_rows)
        ts.append(t_rows)
        for j in range(len(ev_t)):
            kind, value = labels[int(ev_k[j])]
            evs.append({"type": kind, "value_deg": value, "t_s": float(ev_t[j]), "state": ev_y[j].tolist()})

    # Start: DOP853 through the nine nodes (and the outputs and events among them)
    t_start_end = t0 + (NODES - 1) * h
    grid = t0 + h * np.arange(NODES)
    user = t_out[t_out <= t_start_end]
    merged = np.union1d(grid, user)
    r = itg.dop853_h(rhs, event_fn, m, t0, y, t_start_end, merged, START_RTOL, atol_vector(n, START_ATOL_KM),
                     0.0, n_ev, term, direc, 10**7, 0.0)
    y_rows, n_rows, ev_t, ev_k, ev_y, _, code, _, nfev, t_fin, y_fin, _ = r
    keep = np.isin(merged[:n_rows], user)
    collect(y_rows[:n_rows][keep], merged[:n_rows][keep], ev_t, ev_k, ev_y)
    status = "succeeded"
    t, steps = t_fin, 0
    if code == itg.STATUS_TERMINAL_EVENT:
        status = f"impact at t = {t:.1f} s ({t / 86400.0:.4f} days)"
    elif code != itg.STATUS_DONE:
        status = STATUS_TEXT.get(code, f"stopped (status {code})")
    else:
        coef = coefficient_matrix()
        q = n // 2
        acc = np.empty((NODES, q))
        sums = np.empty((2, q))
        gauss_jackson_start(rhs, m, t0, h, np.ascontiguousarray(y_rows[np.isin(merged[:n_rows], grid)]), acc,
                            sums, coef)
        nfev += NODES
        y = np.ascontiguousarray(y_fin)
        k = NODES - 1
        out_start = int(np.searchsorted(t_out, t_start_end, side="right"))
        bounds = np.unique(np.linspace(k, n_grid, max(1, chunks) + 1).round().astype(np.int64))
        for k_end in bounds[1:]:
            while k < k_end:
                sel_end = int(np.searchsorted(t_out, t0 + k_end * h, side="right")) if k_end < n_grid else len(t_out)
                chunk_out = t_out[out_start:sel_end]
                r = gauss_jackson_steps(rhs, event_fn, m, t0, h, k, int(k_end), n_grid, t_end, y, acc, sums,
                                        chunk_out, n_ev, term, direc, coef)
                y_rows, n_rows, ev_t, ev_k, ev_y, _, code, k_reached, nf, t_fin, y_fin = r
                collect(y_rows[:n_rows], chunk_out[:n_rows], ev_t, ev_k, ev_y)
                out_start += n_rows
                nfev += nf
                steps += k_reached - k
                k, t = k_reached, t_fin
                if code != itg.STATUS_EVENT_BUFFER_FULL:
                    break
            if code == itg.STATUS_TERMINAL_EVENT:
                status = f"impact at t = {t:.1f} s ({t / 86400.0:.4f} days)"
                y = y_fin
                break
            if progress is not None:
                progress((t - t0) / (t_end - t0), f"t = {t / 86400.0:.3f} d")
        y_fin = y
    return Trajectory(
        t=np.concatenate(ts) if ts else np.empty(0),
        y=np.concatenate(ys) if ys else np.empty((0, n)),
        events=evs, status=status, t_final=float(t), y_final=np.asarray(y_fin).copy(), steps=steps,
        rhs_evaluations=nfev, wall_s=time.perf_counter() - wall,
    )
