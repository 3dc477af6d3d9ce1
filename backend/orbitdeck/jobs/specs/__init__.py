"""The job spec: one pydantic model per job kind, joined by the ``kind`` discriminator.

``parse_spec`` is the single entry point used by the CLI, the REST API and presets. A kind's model
module is imported at its first use, so that a propagation run does not build the control and
formation models (≈60 ms of a process start, ``-X importtime``). A broken spec module still fails
loudly: the service imports every kind when it starts (``load_all``, from ``api.app.create_app``), and
a run of that kind raises its ImportError; the kind never vanishes from ``SPEC_MODELS``.
"""

from __future__ import annotations

import importlib
from typing import Annotated, Any, Union

from pydantic import Field, TypeAdapter, ValidationError

from orbitdeck.jobs.specs.common import SpecError, spec_error_from_validation


class _SpecModels(dict):
    """kind → its pydantic model; a value given as "module:Class" is imported when first asked for."""

    def __getitem__(self, kind):
        value = super().__getitem__(kind)
        if isinstance(value, str):
            module, name = value.split(":")
            value = getattr(importlib.import_module(module), name)
            super().__setitem__(kind, value)
        return value

    def get(self, kind, default=None):
        return self[kind] if kind in self else default

    def values(self):
        return [self[kind] for kind in self]

    def items(self):
        return [(kind, self[kind]) for kind in self]


SPEC_MODELS: dict[str, type] = _SpecModels({
    "propagate": "orbitdeck.jobs.specs.propagate:PropagateSpec",
    "control": "orbitdeck.jobs.specs.control:ControlSpec",
    "formation": "orbitdeck.jobs.specs.formation:FormationSpec",
})
_ADAPTER: TypeAdapter | None = None  # the union of every kind, for the JSON schema (built at first use)


def load_all() -> dict[str, type]:
    """Every kind's model, imported now (a broken spec module raises here)."""
    return dict(SPEC_MODELS.items())


def parse_spec(data: Any):
    """Validate a JSON-like spec; raise :class:`SpecError` naming field, value and allowed range."""
    if not isinstance(data, dict):
        raise SpecError.single("(spec)", type(data).__name__, "a job spec must be a JSON object")
    kind = data.get("kind")
    if not isinstance(kind, str) or kind not in SPEC_MODELS:
        raise SpecError.single("kind", kind, f"unknown job kind; allowed {sorted(SPEC_MODELS)}")
    model = SPEC_MODELS[kind]
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise spec_error_from_validation(exc, model=model) from None


def job_spec_type():
    """The discriminated union of every kind's model."""
    return Annotated[Union[tuple(SPEC_MODELS.values())], Field(discriminator="kind")]  # type: ignore[valid-type]


def spec_json_schema() -> dict:
    global _ADAPTER
    if _ADAPTER is None:
        _ADAPTER = TypeAdapter(job_spec_type())
    return _ADAPTER.json_schema()


def __getattr__(name):
    if name == "JobSpec":  # the union, as a name (former module constant)
        return job_spec_type()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["JobSpec", "SpecError", "load_all", "parse_spec", "spec_json_schema", "SPEC_MODELS"]
