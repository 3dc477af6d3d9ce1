"""Compile and cache every numba kernel once (``orbitdeck warmup``), and report how long it took.

numba writes the compiled machine code next to the sources (``__pycache__``); later runs load
it in well under a second, so no job pays compilation again.
"""

from __future__ import annotations

import importlib
import time

# Modules whose import triggers (or loads) explicit-signature compilation, lightest first
KERNEL_MODULES = [
    "orbitdeck.physics.gravity.kernels",
    "orbitdeck.propagation.integrator",
    "orbitdeck.physics.dynamics",
    "orbitdeck.propagation.events",
]


def warmup() -> dict[str, float]:
    timings = {}
    for name in KERNEL_MODULES:
        t = time.perf_counter()
        importlib.import_module(name)
        timings[name] = time.perf_counter() - t
    t = time.perf_counter()
    from orbitdeck.jobs.runner import run_job

    run_job({
        "kind": "propagate", "duration_days": 0.01, "output_step_s": 300,
        "initial": {"elements": {"a_km": 1837.4, "e": 0.001, "i_deg": 90, "raan_deg": 0, "argp_deg": 0, "nu_deg": 0}},
        "gravity": {"model": "LP165P", "degree": 4, "order": 4},
    })
    timings["first propagation (lazy kernels)"] = time.perf_counter() - t
    for optional in ("orbitdeck.control.costates", "orbitdeck.control.shooting"):
        t = time.perf_counter()
        try:
            importlib.import_module(optional)
        except ImportError:
            continue
        timings[optional] = time.perf_counter() - t
    return timings
