"""The compiled kernels of the Gauss-Jackson integrator (``gauss_jackson.py`` drives them: the method,
its start, dense output and events are described there)."""

from __future__ import annotations

import numba as nb
import numpy as np
from numba import types

from orbitdeck.propagation.dense_output import DENSE_POLYNOMIAL, event_crossed, record_step_events
from orbitdeck.propagation.dense_output import polynomial_dense as _dense_eval
from orbitdeck.propagation.gauss_jackson import DENSE_TERMS, NODES, ROW_DENSE_R, ROW_DENSE_V
from orbitdeck.propagation.integrator import MODEL_TYPE, EventType, RhsType
from orbitdeck.propagation.status import MAX_EVENTS, STATUS_DONE, STATUS_EVENT_BUFFER_FULL

f8 = types.float64
i8 = types.int64
vec = types.float64[::1]
mat = types.float64[:, ::1]
ivec = types.int64[::1]

GJ_RESULT_TYPE = types.Tuple((mat, i8, vec, ivec, mat, i8, i8, i8, i8, f8, vec))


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
                        mat, i8), cache=True)
def gauss_jackson_steps(rhs, event, m, t0, h, k_begin, k_end, k_last, t_last, y, acc, sums, t_out, n_events,
                        ev_terminal, ev_direction, coef, evaluate_corrected):
    """Steps from node k_begin to k_end (t_k = t0 + k h; node k_last is exactly t_last, the end of the
    run) with Gauss-Jackson: PECE when ``evaluate_corrected`` is 1 (the acceleration kept for the
    stencil is evaluated again at the corrected state), PEC when 0 (the predicted state's is kept: one
    evaluation a step).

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
    status = STATUS_DONE
    if n_events > 0:
        event(t0 + k_begin * h, y, m, g_old)
    k = k_begin
    t_stop = t0 + k * h
    while k < k_end:
        if n_ev + n_events > MAX_EVENTS:
            status = STATUS_EVENT_BUFFER_FULL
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
        # Correct with the stencil n−7 … n+1 (PECE: and evaluate again)
        for i in range(q):
            s1_new[i] = sums[0, i] + 0.5 * (acc[NODES - 2, i] + acc[NODES - 1, i])
            y_new[i] = h2 * (s2_new[i] + _weighted(coef, 2, acc, i))
            y_new[q + i] = h * (s1_new[i] + _weighted(coef, 3, acc, i))
        nfev += 1
        if evaluate_corrected != 0:
            rhs(t_new, y_new, m, f)
            nfev += 1
            for i in range(q):
                acc[NODES - 1, i] = f[q + i]
        for i in range(q):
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
            if ev_status != STATUS_DONE:
                status, t_stop = ev_status, ev_stop
        while out_i < n_out_total and t_out[out_i] <= t_stop:
            x = (t_out[out_i] - t_n) / h
            if x >= 1.0 - 1e-12:
                y_out[out_i] = y_new
            else:
                _dense_eval(P, y_old, x, y_out[out_i])
            out_i += 1
        if status != STATUS_DONE:
            _dense_eval(P, y_old, (t_stop - t_n) / h, ytmp)
            y[:] = ytmp
            break
        if n_events > 0:
            g_old[:n_events] = g_new[:n_events]
    return (y_out, out_i, ev_t[:n_ev].copy(), ev_k[:n_ev].copy(), ev_y[:n_ev].copy(), n_ev, status, k, nfev,
            t_stop, y.copy())
