"""Parameter sweeps: one base spec, many child specs, one side-by-side summary.

A sweep names dotted spec paths (``controller.weights.w3``) and their values as a list
(one path), a grid (cartesian product of several paths) or random samples (uniform in
``[low, high]`` per path, reproducible by ``seed``). Each child is an ordinary job; the
aggregate lists every child's summary numbers (scalars of the result, and the final,
minimum and maximum of each scalar time series) for tables and side-by-side plots.
"""

from __future__ import annotations

import copy
import itertools
import math
from typing import Any

import numpy as np
from pydantic import Field, model_validator

from orbitdeck.jobs.specs import SpecError, parse_spec
from orbitdeck.jobs.specs.common import StrictModel, validate_object
from orbitdeck.jobs.specs.common import set_path as common_set_path

_SKIP_SUMMARY = {"spec", "units", "stats", "code_version", "kind", "status", "plots"}


class RandomRange(StrictModel):
    low: float = Field(description="lower bound of the uniform distribution")
    high: float = Field(description="upper bound of the uniform distribution")

    @model_validator(mode="after")
    def _ordered(self):
        if not (math.isfinite(self.low) and math.isfinite(self.high)) or self.high < self.low:
            raise ValueError(f"need finite low <= high; got low={self.low}, high={self.high}")
        return self


class SweepRequest(StrictModel):
    """``POST /api/sweeps`` body: ``base`` plus exactly one of path+values, grid, random+samples."""

    base: dict[str, Any] = Field(description="the job spec every child starts from")
    path: str | None = Field(None, max_length=200, description="dotted spec path, e.g. controller.weights.w3")
    values: list[Any] | None = Field(None, min_length=1, max_length=10000, description="values for path")
    grid: dict[str, list[Any]] | None = Field(None, description="{path: [values]}; the cartesian product is run")
    random: dict[str, RandomRange] | None = Field(None, description="{path: {low, high}}; uniform samples")
    samples: int | None = Field(None, ge=1, le=10000, description="number of random samples")
    seed: int = Field(0, ge=0, le=2**63 - 1, description="random seed (reproducible samples)")

    @model_validator(mode="after")
    def _one_mode(self):
        modes = [self.values is not None, self.grid is not None, self.random is not None]
        if sum(modes) != 1:
            raise ValueError("give exactly one of 'values' (with 'path'), 'grid', or 'random' (with 'samples')")
        if self.values is not None and not self.path:
            raise ValueError("'values' needs 'path', the dotted spec field they set")
        if self.random is not None and self.samples is None:
            raise ValueError("'random' needs 'samples', the number of cases")
        if self.grid is not None and (not self.grid or any(len(v) == 0 for v in self.grid.values())):
            raise ValueError("every grid path needs at least one value")
        if self.random is not None and not self.random:
            raise ValueError("'random' needs at least one path")
        return self

    def cases(self) -> list[dict[str, Any]]:
        """Parameter assignments {path: value}, one per child, in order."""
        if self.values is not None:
            return [{self.path: v} for v in self.values]
        if self.grid is not None:
            paths = list(self.grid)
            return [dict(zip(paths, combo)) for combo in itertools.product(*(self.grid[p] for p in paths))]
        rng = np.random.default_rng(self.seed)
        paths = list(self.random)
        draws = {p: rng.uniform(self.random[p].low, self.random[p].high, self.samples) for p in paths}
        return [{p: float(draws[p][k]) for p in paths} for k in range(self.samples)]


def parse_sweep(data: Any) -> SweepRequest:
    return validate_object(data, "(sweep)", "a sweep", SweepRequest.model_validate)


def set_path(spec: dict, path: str, value: Any) -> None:
    """``specs.common.set_path`` with its refusals at the request's ``path`` field."""
    common_set_path(spec, path, value, loc="path")


def expand(request: SweepRequest) -> list[tuple[dict[str, Any], Any]]:
    """[(parameters, validated child spec model)]; SpecError names the case and the field."""
    try:
        parse_spec(request.base)
    except SpecError as exc:
        raise SpecError([{**e, "loc": f"base.{e['loc']}"} for e in exc.errors]) from None
    out = []
    for i, params in enumerate(request.cases()):
        child = copy.deepcopy(request.base)
        for path, value in params.items():
            set_path(child, path, value)
        try:
            model = parse_spec(child)
        except SpecError as exc:
            raise SpecError(
                [{**e, "msg": f"sweep case {i} ({_describe(params)}): {e['msg']}"} for e in exc.errors]
            ) from None
        out.append((params, model))
    return out


def _describe(params: dict) -> str:
    return ", ".join(f"{k}={v!r}" for k, v in params.items())


def _number(x: Any) -> float | None:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return None
    return float(x) if math.isfinite(x) else None


def summarize_result(result: dict) -> dict[str, float]:
    """Summary numbers of one result: its scalars (top level and one level down) and the
    final / min / max of each scalar time series. Keys keep the result's unit suffixes."""
    out: dict[str, float] = {}
    t = result.get("t_s")
    n = len(t) if isinstance(t, list) else -1

    def visit(name: str, value: Any) -> None:
        num = _number(value)
        if num is not None:
            out[name] = num
        elif isinstance(value, list) and len(value) == n and n > 0:
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
                return  # vectors and non-numbers have no single summary number
            arr = np.asarray(value, dtype=float)
            if arr.ndim != 1 or not np.isfinite(arr).any():
                return
            finite = arr[np.isfinite(arr)]
            if np.isfinite(arr[-1]):
                out[f"{name}.final"] = float(arr[-1])
            out[f"{name}.min"] = float(finite.min())
            out[f"{name}.max"] = float(finite.max())

    for key, value in result.items():
        if key in _SKIP_SUMMARY:
            continue
        if isinstance(value, dict):
            for k2, v2 in value.items():
                visit(f"{key}.{k2}", v2)
        else:
            visit(key, value)
    return out


def sweep_status(statuses: list[str]) -> str:
    if any(s in ("queued", "running") for s in statuses):
        return "queued" if all(s == "queued" for s in statuses) else "running"
    if all(s == "succeeded" for s in statuses):
        return "succeeded"
    if any(s == "failed" for s in statuses):
        return "failed"
    return "cancelled"


def aggregate(parameters: list[dict], children: list[dict]) -> dict:
    """Side-by-side table: one row per child, and one column (list over children) per number."""
    rows = []
    keys: list[str] = []
    for params, child in zip(parameters, children):
        summary = child.get("summary") or {}
        rows.append({"job_id": child["id"], "status": child["status"], "parameters": params, "summary": summary})
        keys.extend(k for k in summary if k not in keys)
    columns: dict[str, list] = {}
    for path in (parameters[0] if parameters else {}):
        columns[path] = [p.get(path) for p in parameters]
    for k in keys:
        columns.setdefault(k, [r["summary"].get(k) for r in rows])
    return {"children": rows, "columns": columns}
