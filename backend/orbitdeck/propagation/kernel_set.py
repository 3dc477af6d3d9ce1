"""The compiled integrator kernels a lunar propagation calls, bound to its right-hand side and events.

For the lunar state rhs with the lunar events (a propagation job), the ahead-of-time compiled kernels
(``orbitdeck/aot.py``) when they are built for these sources: the process then never imports numba.
Otherwise, and for any other rhs (control arcs, tests), the numba kernels with the rhs and the event
function passed as function pointers. Both run the same Python source, so both give the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Callable

from orbitdeck import aot


@dataclass(frozen=True)
class LunarKernels:
    """``dop853(m, t0, y0, t_end, t_out, rtol, atol, h_max, n_events, ev_terminal, ev_direction, max_steps, h0)``
    (``integrator.dop853_h`` without its first two arguments), ``gauss_jackson_start(m, t0, h, nodes, acc, sums,
    coef)`` and ``gauss_jackson_steps(m, t0, h, …)`` (``gauss_jackson_kernels`` likewise)."""

    dop853: Callable
    gauss_jackson_start: Callable
    gauss_jackson_steps: Callable
    ahead_of_time: bool


def lunar_kernels(rhs=None) -> LunarKernels:
    """The kernels for ``rhs`` (None: the lunar state rhs of ``physics/dynamics.py``) with the lunar events."""
    if rhs is None:
        built = aot.kernels()
        if built is not None:
            return LunarKernels(built.dop853_lunar, built.gauss_jackson_start_lunar, built.gauss_jackson_steps_lunar,
                                True)
        from orbitdeck.physics.dynamics import state_rhs

        rhs = state_rhs
    from orbitdeck.propagation import gauss_jackson_kernels as gjk
    from orbitdeck.propagation import integrator as itg
    from orbitdeck.propagation.events import lunar_events

    f, event = itg.function_pointer(rhs), itg.function_pointer(lunar_events)
    return LunarKernels(partial(itg.dop853_h, f, event), partial(gjk.gauss_jackson_start, f),
                        partial(gjk.gauss_jackson_steps, f, event), False)
