"""A test-only job kind, ``selftest``: sleeps in steps and reports progress.

It lets the service's queueing, cancelling, crash and restart behaviour be tested in
fractions of a second, whatever physics kinds exist yet. Its numbers are a closed-form
function of the spec (x_k = value * sin(0.1 k)), so results can be checked exactly.
Loaded into the API and every worker with ``ORBITDECK_PLUGINS=tests.api.selftest_kind``.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from typing import Annotated, Literal, Union

from pydantic import Field, TypeAdapter, field_validator

from orbitdeck.jobs import runner, specs
from orbitdeck.jobs.specs.common import StrictModel


class SelftestSpec(StrictModel):
    kind: Literal["selftest"] = "selftest"
    name: str | None = Field(None, max_length=200)
    steps: int = Field(10, ge=1, le=1_000_000, description="samples [-]")
    step_s: float = Field(0.01, ge=0.0, le=10.0, description="sleep per sample [s]")
    value: float = Field(1.0, ge=-1e6, le=1e6, description="amplitude [-]")
    fail: bool = Field(False, description="raise an error at the end")
    record: str | None = Field(
        None, max_length=400,
        description="append 'start|end <name> <pid>' lines to this file (counts executions): an absolute "
                    "path ending in .log inside the system's temporary folder",
    )

    @field_validator("record")
    @classmethod
    def _inside_the_temporary_folder(cls, path):
        # the fuzz tests post arbitrary strings here: never a file in the working directory
        root = os.path.realpath(tempfile.gettempdir())
        if path is not None and not (os.path.isabs(path) and path.endswith(".log")
                                     and os.path.realpath(path).startswith(root + os.sep)):
            raise ValueError(f"record = {path!r}; allowed: an absolute path ending in .log inside {root}")
        return path


def _record(spec: "SelftestSpec", event: str) -> None:
    if spec.record:
        with open(spec.record, "a") as f:  # one short O_APPEND write: lines of concurrent workers never mix
            f.write(f"{event} {spec.name} {os.getpid()}\n")


def expected_x(value: float, steps: int) -> list[float]:
    return [value * math.sin(0.1 * k) for k in range(steps)]


def run(spec: SelftestSpec, progress) -> dict:
    pid = os.getpid()
    _record(spec, "start")
    for k in range(spec.steps):
        if spec.step_s:
            time.sleep(spec.step_s)
        progress((k + 1) / spec.steps, f"step {k + 1}/{spec.steps} pid {pid}")
    if spec.fail:
        raise RuntimeError("selftest asked to fail")
    x = expected_x(spec.value, spec.steps)
    _record(spec, "end")
    return {
        "status": "succeeded",
        "t_s": [60.0 * k for k in range(spec.steps)],
        "x": x,
        "r_inertial_km": [[2000.0 + xi, 10.0 * k, -xi] for k, xi in enumerate(x)],
        "v_inertial_kms": [[0.0, 1.6, 0.001 * xi] for xi in x],
        "elements": {"a_km": [2000.0 + xi for xi in x], "e": [0.01] * spec.steps},
        "total": spec.value * spec.steps,
        "worker_pid": pid,
        "units": {"x": "-", "t_s": "s"},
    }


def register() -> None:
    if "selftest" in specs.SPEC_MODELS:
        return
    specs.SPEC_MODELS["selftest"] = SelftestSpec
    specs.JobSpec = Annotated[Union[tuple(specs.SPEC_MODELS.values())], Field(discriminator="kind")]
    specs._ADAPTER = TypeAdapter(specs.JobSpec)
    runner.RUNNERS["selftest"] = __name__


register()
