"""What both executors share: progress intervals, the time limit, failure reasons users read,
and importing plugin job kinds on a worker."""

from __future__ import annotations

import importlib
import logging
import signal
import traceback
from typing import Iterable

from orbitdeck.jobs.results import public_message

log = logging.getLogger("orbitdeck.executors")

PROGRESS_SEND_INTERVAL_S = 0.1  # worker -> supervisor
PROGRESS_STORE_INTERVAL_S = 0.25  # supervisor -> database
CANCEL_GRACE_S = 1.0  # time a job gets to stop by itself before its process is killed
LIVE_HISTORY_HOLD_S = 0.3  # a job's live histories start once it has run this long (jobs/partials.py)
DASK_CANCEL_CHECK_S = 0.5


class TimeLimitExceeded(Exception):
    pass


def span_seconds(spec: dict) -> float | None:
    """The simulated span of a spec [s] (lunar: duration_days; formation: duration_s), if it says."""
    try:
        if spec.get("duration_days") is not None:
            return float(spec["duration_days"]) * 86400.0
        if spec.get("duration_s") is not None:
            return float(spec["duration_s"])
    except (TypeError, ValueError, AttributeError):
        pass
    return None


def time_reached(spec: dict, fraction: float) -> str:
    """'t = 1234.5 s (0.0143 days, 12.0% of the span)' from the last progress fraction."""
    span = span_seconds(spec)
    pct = f"{100.0 * fraction:.1f}% of the span"
    if span is None:
        return pct
    t = fraction * span
    return f"t = {t:.1f} s ({t / 86400.0:.4f} days, {pct})"


def stall_failure(stall_s: float, spec: dict, fraction: float) -> tuple[str, str]:
    return (
        f"watchdog: no progress for {stall_s:g} s; the job had reached {time_reached(spec, fraction)}; "
        "the worker process was stopped",
        "a job must report progress at least every ORBITDECK_JOB_STALL_S seconds (integrator stuck on a tiny "
        "step, or a computation that never advances); check the integrator settings and the initial state",
    )


def integrator_failure(result: dict) -> tuple[str, str] | None:
    """A run the integrator gave up on (step below its floor, step budget exhausted) is a failure
    naming the cause and the time reached, not a short 'succeeded' result."""
    status = str(result.get("status", ""))
    if not status.startswith("stopped"):
        return None
    t_final = (result.get("stats") or {}).get("t_final_s")
    reached = f" at t = {float(t_final):.1f} s ({float(t_final) / 86400.0:.4f} days)" if t_final is not None else ""
    cause = status.removeprefix("stopped:").strip() or status
    return (
        f"integrator stopped{reached}: {cause}",
        "the integrator's step fell below its floor or the step budget was used up; the dynamics are "
        "singular or stiff there (e.g. a close approach): check the initial state, tolerances and max_step_s",
    )


def import_plugins(modules: Iterable[str]) -> None:
    for name in modules:
        importlib.import_module(name)


def describe_exit(exitcode: int | None) -> str:
    if exitcode is None:
        return "exit code unknown"
    if exitcode < 0:
        try:
            return f"killed by signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit code {exitcode}"


def job_error_reply(job_id: str, exc: BaseException) -> tuple[str, str, str]:
    """("error", message, diagnostic) for users; the traceback goes to the server log (stderr of
    the worker, which is the service's) with the job id, never to the job's status."""
    log.error("job %s failed:\n%s", job_id, "".join(traceback.format_exception(exc)))
    return (
        "error",
        public_message(f"{type(exc).__name__}: {exc}"),
        f"the job stopped with an error inside the computation; the traceback is in the server log under job {job_id}",
    )
