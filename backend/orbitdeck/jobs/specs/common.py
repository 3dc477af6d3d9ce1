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


_RANGE_ERRORS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")


def _field_info(model: type | None, loc: tuple):
    """The pydantic FieldInfo at ``loc`` below ``model`` (through nested models and Optional)."""
    import typing

    info = None
    for part in loc:
        if model is None or not isinstance(part, str) or not hasattr(model, "model_fields"):
            return None
        info = model.model_fields.get(part)
        if info is None:
            return None
        model = None
        for cand in (info.annotation, *typing.get_args(info.annotation)):
            if isinstance(cand, type) and hasattr(cand, "model_fields"):
                model = cand
                break
    return info


def allowed_range(model: type | None, loc: tuple) -> str | None:
    """'allowed 0 <= value < 1' from the field's ge/gt/le/lt constraints, if it has any."""
    info = _field_info(model, loc)
    if info is None:
        return None
    lo = hi = ""
    for c in info.metadata:
        for attr, sym, side in (("ge", "<=", "lo"), ("gt", "<", "lo"), ("le", "<=", "hi"), ("lt", "<", "hi")):
            v = getattr(c, attr, None)
            if v is not None:
                if side == "lo":
                    lo = f"{v:g} {sym} "
                else:
                    hi = f" {sym} {v:g}"
    if not lo and not hi:
        return None
    return f"allowed {lo}{loc[-1]}{hi}"


def spec_error_from_validation(exc: ValidationError, discriminators: tuple[str, ...] = (),
                               model: type | None = None) -> SpecError:
    """Turn pydantic's errors into ours: dotted field path, the offending value, a message with the allowed range."""
    out = []
    for err in exc.errors(include_url=False):
        loc = tuple(p for p in err["loc"] if p not in discriminators)
        msg = err["msg"]
        if err["type"] in _RANGE_ERRORS:
            rng = allowed_range(model, loc)
            if rng:
                msg = f"{msg}; {rng}"
        ctx = err.get("ctx") or {}
        if err["type"] == "extra_forbidden":
            msg = "unknown field (not part of the spec; check the spelling)"
        elif "expected" in ctx and err["type"] in ("literal_error", "enum"):
            msg = f"must be one of {ctx['expected']}"
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        out.append({"loc": _loc_string(loc) or "(spec)", "value": err.get("input"), "msg": msg})
    return SpecError(out)
