"""Dense output of the compiled integrators and event location on it.

Two forms of a step's continuous solution: DOP853's (SciPy's Dop853DenseOutput, 7th order,
``F`` the (7, n) array of the step) and a plain polynomial Σ_p P[p] x^p in the step fraction x
(the Gauss-Jackson interpolant). A sign change of an event component between a step's ends is
refined on it by the Illinois-modified regula falsi.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from orbitdeck.propagation import status

DENSE_DOP853, DENSE_POLYNOMIAL = 0, 1
# what a step's events ask of the integrator: its status codes
EVENTS_NONE, EVENTS_TERMINAL, EVENTS_BUFFER_FULL = (status.STATUS_DONE, status.STATUS_TERMINAL_EVENT,
                                                    status.STATUS_EVENT_BUFFER_FULL)


@nb.njit(cache=True)
def dop853_dense(F, y_old, x, out):
    """DOP853 dense output at fraction x of the step (SciPy's Dop853DenseOutput)."""
    n = y_old.shape[0]
    for i in range(n):
        out[i] = 0.0
    for j in range(7):
        row = 6 - j
        for i in range(n):
            out[i] += F[row, i]
            out[i] *= x if j % 2 == 0 else (1.0 - x)
    for i in range(n):
        out[i] += y_old[i]


@nb.njit(cache=True)
def polynomial_dense(P, y_old, x, out):
    """Σ_p P[p] x^p by Horner (``y_old`` unused: the polynomial holds the step's start)."""
    n = out.shape[0]
    top = P.shape[0] - 1
    for i in range(n):
        out[i] = P[top, i]
    for p in range(top - 1, -1, -1):
        for i in range(n):
            out[i] = out[i] * x + P[p, i]


@nb.njit(cache=True, inline="always")
def dense_eval(kind, D, y_old, x, out):
    if kind == DENSE_DOP853:
        dop853_dense(D, y_old, x, out)
    else:
        polynomial_dense(D, y_old, x, out)


@nb.njit(cache=True)
def event_crossed(g0, g1, direction):
    """True when g goes through zero between g0 and g1 in the allowed direction (+1, −1, 0 both)."""
    if direction >= 0 and g0 < 0.0 <= g1:
        return True
    if direction <= 0 and g0 > 0.0 >= g1:
        return True
    return False


@nb.njit(cache=True)
def locate_crossing(kind, D, y_old, event, m, k, t, hs, ga, gb, ytmp, g_tmp):
    """Fraction x ∈ [0, 1] of the step [t, t + hs] where component k of ``event`` vanishes, given its
    values ga, gb at the ends, on the dense output of form ``kind`` (DENSE_DOP853 or DENSE_POLYNOMIAL)."""
    xa, xb = 0.0, 1.0
    side = 0
    xc = 1.0
    for _ in range(100):
        x_prev = xc
        xc = xb - gb * (xb - xa) / (gb - ga) if gb != ga else 0.5 * (xa + xb)
        if not (xa <= xc <= xb):
            xc = 0.5 * (xa + xb)
        dense_eval(kind, D, y_old, xc, ytmp)
        event(t + xc * hs, ytmp, m, g_tmp)
        gc = g_tmp[k]
        if gc == 0.0 or abs(xc - x_prev) * hs < 1e-10 or (xb - xa) * hs < 1e-10:
            break
        if (gc < 0.0) == (ga < 0.0):
            xa, ga = xc, gc
            if side == -1:
                gb *= 0.5
            side = -1
        else:
            xb, gb = xc, gc
            if side == 1:
                ga *= 0.5
            side = 1
    return xc


@nb.njit(cache=True)
def record_step_events(kind, D, y_old, event, m, t, hs, g_old, g_new, n_events, ev_terminal, ev_direction, root_t,
                       ev_t, ev_k, ev_y, n_ev, ytmp, g_tmp):
    """Locate every crossing of the step [t, t + hs] on its dense output and append them in time order
    to (ev_t, ev_k, ev_y) from row n_ev. Returns (n_ev, status, t_stop): EVENTS_TERMINAL at a terminal
    event (t_stop its time), EVENTS_BUFFER_FULL when the buffers are full (t_stop the first event left
    out), else EVENTS_NONE (t_stop unused)."""
    for k in range(n_events):
        root_t[k] = np.inf
        if event_crossed(g_old[k], g_new[k], ev_direction[k]):
            root_t[k] = t + hs * locate_crossing(kind, D, y_old, event, m, k, t, hs, g_old[k], g_new[k], ytmp, g_tmp)
    order = np.argsort(root_t[:n_events])
    for q in range(n_events):
        k = order[q]
        if root_t[k] == np.inf:
            break
        if n_ev >= ev_t.shape[0]:
            return n_ev, EVENTS_BUFFER_FULL, root_t[k]
        dense_eval(kind, D, y_old, (root_t[k] - t) / hs, ytmp)
        ev_t[n_ev] = root_t[k]
        ev_k[n_ev] = k
        ev_y[n_ev] = ytmp
        n_ev += 1
        if ev_terminal[k] != 0:
            return n_ev, EVENTS_TERMINAL, root_t[k]
    return n_ev, EVENTS_NONE, t + hs
