"""Compile and cache every numba kernel once (``orbitdeck warmup``), and report how long it took.

numba writes the compiled machine code to the cache folder (``numba_cache``); later runs load
it in well under a second, so no job pays compilation again. Kernels declared with
``njit_deferred`` are compiled here for their declared signatures; a job loads them at first use.
"""

from __future__ import annotations

import importlib
import os
import time

from orbitdeck.numba_cache import compile_deferred

# Modules whose import triggers (or loads) explicit-signature compilation, lightest first
KERNEL_MODULES = [
    "orbitdeck.physics.gravity.kernels",
    "orbitdeck.propagation.integrator",
    "orbitdeck.physics.dynamics",
    "orbitdeck.propagation.events",
    "orbitdeck.propagation.gauss_jackson_kernels",
    "orbitdeck.physics.shadow_kernels",
]


def warmup() -> dict[str, float]:
    timings = {}
    for name in KERNEL_MODULES:
        t = time.perf_counter()
        importlib.import_module(name)
        timings[name] = time.perf_counter() - t
    t = time.perf_counter()
    compile_deferred()
    timings["deferred kernels"] = time.perf_counter() - t
    t = time.perf_counter()
    from orbitdeck import aot
    from orbitdeck.jobs.runner import run_job

    saved = os.environ.get("ORBITDECK_AOT")
    os.environ["ORBITDECK_AOT"] = "0"  # these runs load the numba kernels (control arcs and ORBITDECK_AOT=0 use them)
    aot.kernels.cache_clear()
    for method in ("dop853", "gauss_jackson"):
        run_job({
            "kind": "propagate", "duration_days": 0.01, "output_step_s": 300, "integrator": {"method": method},
            "initial": {"elements": {"a_km": 1837.4, "e": 0.001, "i_deg": 90, "raan_deg": 0, "argp_deg": 0,
                                     "nu_deg": 0}},
            "gravity": {"model": "LP165P", "degree": 4, "order": 4},
        })
    if saved is None:
        os.environ.pop("ORBITDECK_AOT")
    else:
        os.environ["ORBITDECK_AOT"] = saved
    aot.kernels.cache_clear()
    timings["first propagations, DOP853 and Gauss-Jackson (lazy kernels)"] = time.perf_counter() - t
    for optional in ("orbitdeck.control.costates", "orbitdeck.control.shooting"):
        t = time.perf_counter()
        try:
            importlib.import_module(optional)
        except ImportError:
            continue
        compile_deferred()
        timings[optional] = time.perf_counter() - t
    timings.update(build_ahead_of_time())
    return timings


def build_ahead_of_time() -> dict[str, float]:
    """The ahead-of-time kernels of a propagation (``aot.py``); without a C compiler the numba ones serve."""
    from orbitdeck import aot

    if not aot.enabled():
        return {}
    try:
        from orbitdeck.aot_build import build

        path, seconds = build()
    except Exception as exc:  # noqa: BLE001  (no compiler, …: the jobs run on the numba kernels)
        print(f"ahead-of-time kernels not built ({type(exc).__name__}: {exc}); propagations use numba's")
        return {}
    return {f"ahead-of-time kernels ({path.name})": seconds}
