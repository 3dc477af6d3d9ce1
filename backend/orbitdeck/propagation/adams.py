"""Second integrator choice: variable-order Adams (LSODA's non-stiff Adams-Moulton family, orders
1-12, as MATLAB's ode113 used by the thesis §3.4), through ``scipy.integrate.solve_ivp``.

The right-hand side is the same compiled ``state_rhs``; only the stepping differs, so comparing
``"method": "adams"`` with the default ``"dop853"`` checks the integrator independently of the
physics. It runs the step loop in Python and is several times slower than the compiled DOP853.
LSODA switches to BDF only if it detects stiffness, which a lunar orbit does not show.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from orbitdeck.physics.dynamics import state_rhs
from orbitdeck.propagation.events import EventConfig, lunar_events
from orbitdeck.propagation.propagate import Trajectory, atol_vector


def propagate_adams(force_model, t0, y0, t_end, t_out, rtol=1e-12, atol_km=1e-9,
                    progress: Callable[[float, str], None] | None = None, events: EventConfig | None = None,
                    chunks: int = 20) -> Trajectory:
    events = EventConfig() if events is None else events
    pf, pi, grav, eph, rot, _ = force_model.model
    m = (pf, pi, grav, eph, rot, events.extra())
    labels = events.labels()
    n_ev = len(labels)
    out = np.empty(6)
    g = np.empty(n_ev)

    def f(t, y):
        state_rhs(t, np.ascontiguousarray(y), m, out)
        return out.copy()

    def make_event(k):
        def ev(t, y):
            lunar_events(t, np.ascontiguousarray(y), m, g)
            return g[k]
        ev.terminal = bool(events.terminal()[k])
        ev.direction = float(events.direction()[k])
        return ev

    ev_funcs = [make_event(k) for k in range(n_ev)]
    atol = atol_vector(6, atol_km)
    t_out = np.asarray(t_out, dtype=float)
    wall = time.perf_counter()
    ts, ys, evs = [], [], []
    nfev = 0
    y = np.asarray(y0, dtype=float)
    t = t0
    status = "succeeded"
    bounds = np.linspace(t0, t_end, chunks + 1)
    for c in range(chunks):
        t1 = bounds[c + 1]
        wanted = t_out[(t_out > t) & (t_out <= t1)] if c > 0 else t_out[(t_out >= t) & (t_out <= t1)]
        t_eval = np.union1d(wanted, [t1])  # the chunk's end is always sampled, to restart from it
        sol = solve_ivp(f, (t, t1), y, method="LSODA", rtol=rtol, atol=atol, t_eval=t_eval, events=ev_funcs)
        nfev += sol.nfev
        keep = np.isin(sol.t, wanted)
        ts.append(sol.t[keep])
        ys.append(sol.y.T[keep])
        for k, (te, ye) in enumerate(zip(sol.t_events, sol.y_events)):
            for tk, yk in zip(te, ye):
                if tk > t0:
                    evs.append({"type": labels[k][0], "value_deg": labels[k][1], "t_s": float(tk),
                                "state": yk.tolist()})
        if sol.status == 1:
            t = float(sol.t_events[-1][-1])
            y = sol.y_events[-1][-1]
            status = f"impact at t = {t:.1f} s ({t / 86400.0:.4f} days)"
            break
        if sol.status < 0:
            status = f"stopped: {sol.message}"
            break
        t, y = t1, sol.y[:, -1]
        if progress is not None:
            progress((t - t0) / (t_end - t0), f"t = {t / 86400.0:.3f} d")
    evs.sort(key=lambda e: e["t_s"])
    return Trajectory(t=np.concatenate(ts) if ts else np.empty(0), y=np.concatenate(ys) if ys else np.empty((0, 6)),
                      events=evs, status=status, t_final=float(t), y_final=np.asarray(y), steps=0,
                      rhs_evaluations=nfev, wall_s=time.perf_counter() - wall)

