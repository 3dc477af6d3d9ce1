"""A compiled, adaptive Dormand-Prince 8(5,3) integrator (DOP853, Hairer-Nørsett-Wanner II.4)
with 7th-order dense output and event location, generic over the right-hand side.

The Butcher tableau, error estimators and dense-output coefficients are SciPy's
(``scipy.integrate._ivp.dop853_coefficients``); the step-size control follows SciPy's DOP853
(which follows Hairer's Fortran code), so ``tests/propagation/test_integrator.py`` can check
this implementation against ``scipy.integrate.solve_ivp(method="DOP853")`` step for step.

The right-hand side and the event function are numba first-class functions with the fixed
signatures ``RHS_SIG``/``EVENT_SIG`` and a force-model tuple ``MODEL_TYPE``; any dimension
works (6-D state, 12-D state + costate, 42-D with the state-transition matrix). Compiled code
is cached on disk (numba ``cache=True``), so only the first run on a machine pays compilation.
Integration runs forward in time (t_end > t0).
"""

from __future__ import annotations

import importlib.util
import sys
from functools import lru_cache
from pathlib import Path

import numba as nb
import numpy as np
from numba import types

from orbitdeck.propagation.dense_output import DENSE_DOP853, EVENTS_NONE, event_crossed, record_step_events
from orbitdeck.propagation.dense_output import dop853_dense as _dense_eval
from orbitdeck.propagation.status import (  # noqa: F401  (the status codes' former home)
    MAX_EVENTS,
    STATUS_DONE,
    STATUS_EVENT_BUFFER_FULL,
    STATUS_MAX_STEPS,
    STATUS_STEP_TOO_SMALL,
    STATUS_TERMINAL_EVENT,
)

f8 = types.float64
i8 = types.int64
vec = types.float64[::1]
mat = types.float64[:, ::1]
ivec = types.int64[::1]

#: The force model passed through to every rhs: (pf, pi, grav, eph, rot, extra)
MODEL_TYPE = types.Tuple((vec, ivec, mat, mat, mat, vec))
RHS_SIG = types.void(f8, vec, MODEL_TYPE, vec)
EVENT_SIG = types.void(f8, vec, MODEL_TYPE, vec)
RhsType = types.FunctionType(RHS_SIG)
EventType = types.FunctionType(EVENT_SIG)


@lru_cache(maxsize=None)
def function_pointer(fn):
    """A compiled rhs or event function (one explicit signature) as a numba wrapper-address object, built once.

    Passed as a first-class function, a dispatcher is resolved by numba on every call of the
    integrator (compile-result and two LLVM symbol look-ups, 0.2-0.4 ms: 1.2 s of a 10-day control
    run of 1449 arc integrations, measured with cProfile); this object holds the address, and its
    numba type is computed once (numba's own typeof of a wrapper object rebuilds it: 0.7 ms a call).
    """
    cls = _function_pointer_class()
    return fn if isinstance(fn, cls) else cls(fn.overloads[fn.signatures[0]])


@lru_cache(maxsize=1)
def _function_pointer_class():
    from numba.core.types.function_type import CompileResultWAP
    from numba.core.typing.typeof import typeof_impl

    class FunctionPointer(CompileResultWAP):
        def __init__(self, cres):
            super().__init__(cres)
            self.numba_type = types.FunctionType(cres.signature)

    @typeof_impl.register(FunctionPointer)
    def _typeof_function_pointer(val, c):
        return val.numba_type

    return FunctionPointer


def _scipy_dop853_coefficients():
    """SciPy's DOP853 tableau module, executed from its file: importing it by name would first import
    all of scipy.integrate (0.3-0.5 s of a process start, measured with -X importtime) for six arrays."""
    name = "scipy.integrate._ivp.dop853_coefficients"
    if name in sys.modules:
        return sys.modules[name]
    path = Path(importlib.util.find_spec("scipy").origin).parent / "integrate" / "_ivp" / "dop853_coefficients.py"
    spec = importlib.util.spec_from_file_location("orbitdeck_scipy_dop853_coefficients", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_dc = _scipy_dop853_coefficients()
A = np.ascontiguousarray(_dc.A, dtype=np.float64)  # (16, 16)
B = np.ascontiguousarray(_dc.B, dtype=np.float64)  # (12,)
C = np.ascontiguousarray(_dc.C, dtype=np.float64)  # (16,)
E3 = np.ascontiguousarray(_dc.E3, dtype=np.float64)  # (13,)
E5 = np.ascontiguousarray(_dc.E5, dtype=np.float64)
D = np.ascontiguousarray(_dc.D, dtype=np.float64)  # (4, 16)
N_STAGES = 12
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0

RESULT_TYPE = types.Tuple((mat, i8, vec, ivec, mat, i8, i8, i8, i8, f8, vec, f8))


@nb.njit(EVENT_SIG, cache=True)
def no_events(t, y, m, g):
    """The event function of a run without events (n_events = 0)."""
    return None


@nb.njit(cache=True)
def _rms_norm(x, scale):
    s = 0.0
    for i in range(x.shape[0]):
        q = x[i] / scale[i]
        s += q * q
    return np.sqrt(s / x.shape[0])


@nb.njit(cache=True, inline="always")
def _stage(rhs, m, s, t, h, y, K, ytmp):
    """Runge-Kutta stage s: K[s] = f(t + c_s h, y + h Σ_j a_sj K[j])."""
    for i in range(y.shape[0]):
        acc = 0.0
        for j in range(s):
            acc += A[s, j] * K[j, i]
        ytmp[i] = y[i] + h * acc
    rhs(t + C[s] * h, ytmp, m, K[s])


@nb.njit(RESULT_TYPE(RhsType, EventType, MODEL_TYPE, f8, vec, f8, vec, f8, vec, f8, i8, ivec, ivec, i8, f8),
         cache=True)
def dop853_h(rhs, event, m, t0, y0, t_end, t_out, rtol, atol, h_max, n_events, ev_terminal, ev_direction,
             max_steps, h0):
    """DOP853 from t0 to t_end; see :func:`dop853`. ``h0`` > 0 is the first trial step (0: automatic);
    the last element of the result is the step size to continue with."""
    n = y0.shape[0]
    K = np.empty((16, n))
    F = np.empty((7, n))
    y = y0.copy()
    y_new = np.empty(n)
    ytmp = np.empty(n)
    f = np.empty(n)
    scale = np.empty(n)
    err5 = np.empty(n)
    err3 = np.empty(n)
    n_out_total = t_out.shape[0]
    y_out = np.empty((n_out_total, n))
    ev_t = np.empty(MAX_EVENTS)
    ev_k = np.empty(MAX_EVENTS, dtype=np.int64)
    ev_y = np.empty((MAX_EVENTS, n))
    g_old = np.empty(max(n_events, 1))
    g_new = np.empty(max(n_events, 1))
    g_tmp = np.empty(max(n_events, 1))
    root_t = np.empty(max(n_events, 1))
    n_ev = 0
    out_i = 0
    nfev = 0
    nsteps = 0
    status = STATUS_DONE
    t = t0
    rhs(t, y, m, f)
    nfev += 1
    if n_events > 0:
        event(t, y, m, g_old)
    while out_i < n_out_total and t_out[out_i] <= t0:
        y_out[out_i] = y
        out_i += 1

    # Initial step (Hairer's heuristic, as SciPy's select_initial_step)
    h = h0
    if h <= 0.0:
        for i in range(n):
            scale[i] = atol[i] + abs(y[i]) * rtol
        d0 = _rms_norm(y, scale)
        d1 = _rms_norm(f, scale)
        hh = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        hh = min(hh, t_end - t0)
        for i in range(n):
            ytmp[i] = y[i] + hh * f[i]
        rhs(t + hh, ytmp, m, err5)
        nfev += 1
        for i in range(n):
            err3[i] = err5[i] - f[i]
        d2 = _rms_norm(err3, scale) / hh
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, hh * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h = min(100.0 * hh, h1)
    if h_max > 0.0:
        h = min(h, h_max)

    while t < t_end:
        if nsteps >= max_steps:
            status = STATUS_MAX_STEPS
            break
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h < min_step:
            status = STATUS_STEP_TOO_SMALL
            break
        rejected = False
        while True:
            t_new = t + h
            if t_new > t_end:
                t_new = t_end
            hs = t_new - t
            for i in range(n):
                K[0, i] = f[i]
            for s in range(1, N_STAGES):
                _stage(rhs, m, s, t, hs, y, K, ytmp)
            for i in range(n):
                acc = 0.0
                for j in range(N_STAGES):
                    acc += B[j] * K[j, i]
                y_new[i] = y[i] + hs * acc
            rhs(t_new, y_new, m, K[N_STAGES])
            nfev += N_STAGES
            for i in range(n):
                scale[i] = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
                a5 = 0.0
                a3 = 0.0
                for j in range(N_STAGES + 1):
                    a5 += E5[j] * K[j, i]
                    a3 += E3[j] * K[j, i]
                err5[i] = a5 / scale[i]
                err3[i] = a3 / scale[i]
            e5 = 0.0
            e3 = 0.0
            for i in range(n):
                e5 += err5[i] * err5[i]
                e3 += err3[i] * err3[i]
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = hs * e5 / np.sqrt((e5 + 0.01 * e3) * n)
            if err < 1.0:
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** (-1.0 / 8.0))
                if rejected:
                    factor = min(1.0, factor)
                h = hs * factor if t_new < t_end else max(h, hs)
                if h_max > 0.0:
                    h = min(h, h_max)
                break
            h = hs * max(MIN_FACTOR, SAFETY * err ** (-1.0 / 8.0))
            rejected = True
            if h < min_step:
                break
        if h < min_step and err >= 1.0:
            status = STATUS_STEP_TOO_SMALL
            break
        nsteps += 1

        # Events at the step's end; dense output only when a crossing or an output time falls inside
        n_cross = 0
        if n_events > 0:
            event(t_new, y_new, m, g_new)
            for k in range(n_events):
                if event_crossed(g_old[k], g_new[k], ev_direction[k]):
                    n_cross += 1
        need_dense = n_cross > 0 or (out_i < n_out_total and t_out[out_i] <= t_new)
        if need_dense:
            for s in range(N_STAGES + 1, 16):
                _stage(rhs, m, s, t, hs, y, K, ytmp)
            nfev += 3
            for i in range(n):
                dy = y_new[i] - y[i]
                F[0, i] = dy
                F[1, i] = hs * K[0, i] - dy
                F[2, i] = 2.0 * dy - hs * (K[N_STAGES, i] + K[0, i])
                for r in range(4):
                    acc = 0.0
                    for j in range(16):
                        acc += D[r, j] * K[j, i]
                    F[3 + r, i] = hs * acc
        t_stop = t_new
        if n_cross > 0:
            n_ev, ev_status, ev_stop = record_step_events(DENSE_DOP853, F, y, event, m, t, hs, g_old, g_new, n_events,
                                                          ev_terminal, ev_direction, root_t, ev_t, ev_k, ev_y, n_ev,
                                                          ytmp, g_tmp)
            if ev_status != EVENTS_NONE:
                status, t_stop = ev_status, ev_stop
        # Outputs inside (t, t_stop]
        while out_i < n_out_total and t_out[out_i] <= t_stop:
            if t_out[out_i] == t_new:
                y_out[out_i] = y_new
            else:
                _dense_eval(F, y, (t_out[out_i] - t) / hs, y_out[out_i])
            out_i += 1
        if status != STATUS_DONE:
            _dense_eval(F, y, (t_stop - t) / hs, ytmp)
            y[:] = ytmp
            t = t_stop
            break
        t = t_new
        y[:] = y_new
        for i in range(n):
            f[i] = K[N_STAGES, i]
        if n_events > 0:
            g_old[: n_events] = g_new[: n_events]
    return (y_out, out_i, ev_t[:n_ev].copy(), ev_k[:n_ev].copy(), ev_y[:n_ev].copy(), n_ev, status, nsteps, nfev,
            t, y, h)


def dop853(rhs, event, m, t0, y0, t_end, t_out, rtol, atol, h_max, n_events, ev_terminal, ev_direction, max_steps):
    """Integrate y' = rhs(t, y) from t0 to t_end (forward).

    Returns (y_out[len(t_out), n], n_out, ev_t, ev_k, ev_y, n_ev, status, nsteps, nfev, t_final, y_final):
    the dense-output states at ``t_out`` (sorted; the first n_out rows are filled), the located
    events (time, index k of the event function's component, state), and a status:
    0 reached t_end, 1 terminal event, 2 max steps, 3 step too small, 4 event buffer full.
    ``h_max`` <= 0 means no step limit; ``ev_direction[k]`` is +1 (rising), −1 (falling) or 0.
    (A Python wrapper of :func:`dop853_h`: a compiled one would load a second copy of its code.)
    """
    return dop853_h(rhs, event, m, t0, y0, t_end, t_out, rtol, atol, h_max, n_events, ev_terminal, ev_direction,
                    max_steps, 0.0)[:11]
