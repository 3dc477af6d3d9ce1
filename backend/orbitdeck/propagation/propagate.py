"""Propagate a state with the compiled DOP853 in chunks, so that progress can be reported
(and a run cancelled) between chunks without slowing the compiled loop. The kernels are the
ahead-of-time compiled ones for the lunar state rhs when built (``kernel_set.py``)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from orbitdeck.propagation import status as st
from orbitdeck.propagation.event_config import EventConfig
from orbitdeck.propagation.kernel_set import lunar_kernels


@dataclass
class Trajectory:
    t: np.ndarray  # s since epoch, output times actually reached
    y: np.ndarray  # (N, n)
    events: list[dict] = field(default_factory=list)
    status: str = "succeeded"
    t_final: float = 0.0
    y_final: np.ndarray | None = None
    steps: int = 0
    rhs_evaluations: int = 0
    wall_s: float = 0.0


def atol_vector(n: int, atol_km: float) -> np.ndarray:
    """Positions get atol_km, velocities atol_km / (1000 s) (a km/s error over ~1000 s)."""
    atol = np.full(n, atol_km)
    if n >= 6:
        atol[3:6] = atol_km * 1e-3
    return atol


def event_model(force_model, events: EventConfig | None):
    """The compiled model tuple carrying the events' configuration, with their labels, terminal flags
    and directions (the default events when ``events`` is None)."""
    events = EventConfig() if events is None else events
    pf, pi, grav, eph, rot, _ = force_model.model
    return (pf, pi, grav, eph, rot, events.extra()), events.labels(), events.terminal(), events.direction()


def propagate(
    force_model,
    t0: float,
    y0: np.ndarray,
    t_end: float,
    t_out: np.ndarray,
    rtol: float = 1e-12,
    atol_km: float = 1e-9,
    progress: Callable[[float, str], None] | None = None,
    events: EventConfig | None = None,
    rhs=None,
    h_max: float = 0.0,
    chunks: int = 50,
    max_steps: int = 50_000_000,
    atol: np.ndarray | None = None,
) -> Trajectory:
    """Integrate ``rhs`` (default: the lunar state rhs) from t0 to t_end with outputs at ``t_out``."""
    dop853 = lunar_kernels(rhs).dop853
    m, labels, term, direc = event_model(force_model, events)
    n_ev = len(labels)
    y = np.ascontiguousarray(y0, dtype=np.float64)
    t_out = np.ascontiguousarray(t_out, dtype=np.float64)
    atol = atol_vector(y.size, atol_km) if atol is None else atol
    bounds = np.linspace(t0, t_end, max(1, chunks) + 1)
    ys, ts, evs = [], [], []
    steps = nfev = 0
    status = "succeeded"
    h = 0.0
    t = t0
    wall = time.perf_counter()
    out_start = 0
    for c in range(len(bounds) - 1):
        t1 = bounds[c + 1]
        sel_end = np.searchsorted(t_out, t1, side="right")
        chunk_out = t_out[out_start:sel_end]
        first_piece = len(ts)
        while True:
            r = dop853(m, t, y, t1, chunk_out, rtol, atol, h_max, n_ev, term, direc, max_steps, h)
            y_out, n_out, ev_t, ev_k, ev_y, n_found, code, ns, nf, t_fin, y_fin, h = r
            ys.append(y_out[:n_out])
            ts.append(chunk_out[:n_out])
            for j in range(n_found):
                kind, value = labels[int(ev_k[j])]
                evs.append({"type": kind, "value_deg": value, "t_s": float(ev_t[j]), "state": ev_y[j].tolist()})
            steps += ns
            nfev += nf
            t, y = t_fin, y_fin.copy()
            if code == st.STATUS_EVENT_BUFFER_FULL:
                chunk_out = chunk_out[n_out:]
                continue
            break
        out_start += n_out
        if code == st.STATUS_TERMINAL_EVENT:
            status = f"impact at t = {t:.1f} s ({t / 86400.0:.4f} days)"
            break
        if code != st.STATUS_DONE:
            status = st.STATUS_TEXT.get(code, f"stopped (status {code})")
            break
        emit = getattr(progress, "partial", None)  # live histories (jobs/partials.py), when recorded
        if emit is not None and len(ts) > first_piece:
            emit(np.concatenate(ts[first_piece:]), np.concatenate(ys[first_piece:]))
        if progress is not None:
            progress((t - t0) / (t_end - t0) if t_end > t0 else 1.0, f"t = {t / 86400.0:.3f} d")
    n = y.size
    traj = Trajectory(
        t=np.concatenate(ts) if ts else np.empty(0),
        y=np.concatenate(ys) if ys else np.empty((0, n)),
        events=evs,
        status=status,
        t_final=t,
        y_final=y,
        steps=steps,
        rhs_evaluations=nfev,
        wall_s=time.perf_counter() - wall,
    )
    return traj
