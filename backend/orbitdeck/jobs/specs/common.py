"""Shared pieces of every job spec: strict models and user-facing error messages.

The spec is the one contract of OrbitDeck: the CLI, the REST API, the presets and the
dashboard's form are all built from these pydantic models (field names, units, ranges).
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError


class StrictModel(BaseModel):
    """Unknown fields are refused, so a typo never silently falls back to a default."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class SpecError(ValueError):
    """A spec was refused. ``errors`` lists ``{"loc", "value", "msg"}`` dicts, one per field."""

    def __init__(self, errors: list[dict[str, Any]]):
        self.errors = errors
        super().__init__("; ".join(f"{e['loc']}: {e['msg']} (got {e['value']!r})" for e in errors))

    @classmethod
    def single(cls, loc: str, value: Any, msg: str) -> "SpecError":
        return cls([{"loc": loc, "value": value, "msg": msg}])


def _loc_string(loc: tuple) -> str:
    parts: list[str] = []
    for p in loc:
        if isinstance(p, int):
            parts.append(f"[{p}]")
        else:
            parts.append(("." if parts else "") + str(p))
    return "".join(parts)


def spec_error_from_validation(exc: ValidationError, discriminators: tuple[str, ...] = ()) -> SpecError:
    """Turn pydantic's errors into ours: dotted field path, the offending value, a message with the allowed range."""
    out = []
    for err in exc.errors(include_url=False):
        loc = tuple(p for p in err["loc"] if p not in discriminators)
        msg = err["msg"]
        ctx = err.get("ctx") or {}
        if err["type"] == "extra_forbidden":
            msg = "unknown field (not part of the spec; check the spelling)"
        elif "expected" in ctx and err["type"] in ("literal_error", "enum"):
            msg = f"must be one of {ctx['expected']}"
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        out.append({"loc": _loc_string(loc) or "(spec)", "value": err.get("input"), "msg": msg})
    return SpecError(out)
