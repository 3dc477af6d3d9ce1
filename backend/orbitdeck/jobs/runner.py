"""Run one job spec to a JSON-ready result dict. The CLI, the worker pool and Dask all call this.

Each job kind has a ``run(spec, progress) -> dict`` in ``orbitdeck.jobs.kinds.<kind>``.
``progress(fraction, message)`` is called with the fraction of simulated time done;
it may raise :class:`JobCancelled` to stop the run.
"""

from __future__ import annotations

import importlib
import time
from typing import Any, Callable

from orbitdeck import __version__
from orbitdeck.jobs.specs import parse_spec

ProgressFn = Callable[[float, str], None]

RUNNERS = {
    "propagate": "orbitdeck.jobs.kinds.propagate",
    "control": "orbitdeck.jobs.kinds.control",
    "formation": "orbitdeck.jobs.kinds.formation",
}


class JobCancelled(Exception):
    """Raised from a progress callback to stop a running job."""


def _no_progress(fraction: float, message: str = "") -> None:
    return None


def run_job(spec: Any, progress: ProgressFn | None = None) -> dict:
    """Validate ``spec`` (dict or parsed model), run it, and return the result dict.

    The result always carries ``status``, ``kind``, ``spec`` (as validated, defaults filled),
    ``code_version`` and ``stats.wall_s``.
    """
    model = parse_spec(spec) if isinstance(spec, dict) else spec
    module = importlib.import_module(RUNNERS[model.kind])
    t0 = time.perf_counter()
    result = module.run(model, progress or _no_progress)
    result.setdefault("stats", {})["wall_s"] = time.perf_counter() - t0
    result["kind"] = model.kind
    result["spec"] = model.model_dump(mode="json")
    result["code_version"] = __version__
    return result
