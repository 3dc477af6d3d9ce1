"""A compiled fixed-step 8th-order Gauss-Jackson integrator (summed Störmer-Cowell, PEC or PECE) for
r̈ = a(t, r, ṙ), with a DOP853 start, dense output and the DOP853 integrator's events.

Why Gauss-Jackson (and not a variable-step Adams-Bashforth-Moulton): the lunar orbits of this
product are near-circular, where a fixed step loses nothing to a variable one, and for a
second-order system the double summation integrates the position directly, with a local error
O(h^10) and a far smaller error constant than an 8th-order Adams method applied to the
first-order system, at one or two acceleration evaluations per step. Velocity-dependent terms (Coriolis in the rotating frame) enter through the
predicted and corrected velocity, as in Berry & Healy (J. Astronaut. Sci. 52, 2004) §4.

- Start: nine nodes t_0 … t_0 + 8h from the compiled DOP853 at rtol ``START_RTOL`` (events and
  outputs inside the start come from DOP853's own dense output); the sums are initialised at the
  centred node 4 and carried to node 8 (Berry & Healy eqs 73-74).
- Step: ²s_{n+1} = ²s_n + ¹s_n + a_n/2; predictor r, v from the stencil n−8…n extrapolated to
  n+1; a_{n+1} evaluated; corrector with the stencil n−7…n+1; in PECE a_{n+1} evaluated again
  at the corrected state, in PEC the predicted state's kept; ¹s_{n+1} = ¹s_n + (a_n + a_{n+1})/2
  (coefficients: ``gauss_jackson_coefficients``).
- PEC or PECE (``corrector``): measured on the thesis orbit (LP165P 25x25, against DOP853 at rtol
  5e-15; ``benchmarks/multistep_bench.py``), PEC at 20 s is both more accurate and cheaper than PECE
  at 30 s: 20 days 0.9 mm with 4,325 evaluations a day against 4.8 mm with 5,767; 200 days 0.27 m
  against 0.61 m; an a = 4000 km, e = 0.5 orbit over 100 days 8 mm against 0.14 m, with Jacobi drifts
  of 1e-10 and 2e-12 (PECE 30 s: 3e-9 and 2e-10). PEC's error grows faster with the step (25 s: 4.8 m
  over 200 days), so its default step is 20 s against PECE's 30 s.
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

import numpy as np

from orbitdeck.propagation import status as st
from orbitdeck.propagation.event_config import EventConfig
from orbitdeck.propagation.kernel_set import lunar_kernels

NODES = 9  # stencil: 8th order
DENSE_TERMS = NODES + 2  # σ^0 … σ^10
START_RTOL = 1e-14  # DOP853 tolerance of the nine start nodes (their error enters the sums once)
START_ATOL_KM = 1e-12
MIN_STEPS = 2 * NODES
CORRECTORS = ("pec", "pece")
DEFAULT_CORRECTOR = "pec"
DEFAULT_STEP_S = {"pec": 20.0, "pece": 30.0}

# coef rows: 0 α predictor, 1 β predictor, 2 α corrector, 3 β corrector, 4 α start, 5 β start (first
# NODES columns); 6 … 6+NODES−1 dense velocity I_k(σ); 6+NODES … 6+2·NODES−1 dense position J_k(σ)
ROW_DENSE_V = 6
ROW_DENSE_R = 6 + NODES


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


def grid_step(span_s: float, step_s: float) -> tuple[int, float]:
    """The number of steps n and the step h = span / n ≤ ``step_s`` (node n is t_end)."""
    n = max(1, math.ceil(span_s / step_s - 1e-9))
    return n, span_s / n


def propagate_gauss_jackson(force_model, t0: float, y0: np.ndarray, t_end: float, t_out: np.ndarray,
                            step_s: float | None = None, progress: Callable[[float, str], None] | None = None,
                            events=None, rhs=None, chunks: int = 50, corrector: str = DEFAULT_CORRECTOR):
    """Gauss-Jackson from t0 to t_end with outputs at ``t_out``: the ``Trajectory`` of
    :func:`orbitdeck.propagation.propagate.propagate` (``steps`` counts the Gauss-Jackson steps).
    ``corrector``: "pec" or "pece"; ``step_s`` None: that corrector's default step."""
    from orbitdeck.propagation.propagate import Trajectory, atol_vector, event_model, propagate

    if corrector not in CORRECTORS:
        raise ValueError(f"corrector {corrector!r}; allowed {CORRECTORS}")
    step_s = DEFAULT_STEP_S[corrector] if step_s is None else step_s
    evaluate_corrected = int(corrector == "pece")
    kernels = lunar_kernels(rhs)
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
    r = kernels.dop853(m, t0, y, t_start_end, merged, START_RTOL, atol_vector(n, START_ATOL_KM),
                     0.0, n_ev, term, direc, 10**7, 0.0)
    y_rows, n_rows, ev_t, ev_k, ev_y, _, code, _, nfev, t_fin, y_fin, _ = r
    keep = np.isin(merged[:n_rows], user)
    collect(y_rows[:n_rows][keep], merged[:n_rows][keep], ev_t, ev_k, ev_y)
    status = "succeeded"
    t, steps = t_fin, 0
    if code == st.STATUS_TERMINAL_EVENT:
        status = f"impact at t = {t:.1f} s ({t / 86400.0:.4f} days)"
    elif code != st.STATUS_DONE:
        status = st.STATUS_TEXT.get(code, f"stopped (status {code})")
    else:
        coef = coefficient_matrix()
        q = n // 2
        acc = np.empty((NODES, q))
        sums = np.empty((2, q))
        kernels.gauss_jackson_start(m, t0, h, np.ascontiguousarray(y_rows[np.isin(merged[:n_rows], grid)]), acc,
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
                r = kernels.gauss_jackson_steps(m, t0, h, k, int(k_end), n_grid, t_end, y, acc, sums,
                                        chunk_out, n_ev, term, direc, coef, evaluate_corrected)
                y_rows, n_rows, ev_t, ev_k, ev_y, _, code, k_reached, nf, t_fin, y_fin = r
                collect(y_rows[:n_rows], chunk_out[:n_rows], ev_t, ev_k, ev_y)
                out_start += n_rows
                nfev += nf
                steps += k_reached - k
                k, t = k_reached, t_fin
                if code != st.STATUS_EVENT_BUFFER_FULL:
                    break
            if code == st.STATUS_TERMINAL_EVENT:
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
