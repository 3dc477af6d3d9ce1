"""Shared pieces of every job spec: strict models and user-facing error messages.

The spec is the one contract of OrbitDeck: the CLI, the REST API, the presets and the
dashboard's form are all built from these pydantic models (field names, units, ranges).
"""

from __future__ import annotations

import types
import typing
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, ValidationError, model_validator
from pydantic_core import InitErrorDetails

# Samples per job (every time series of a result): 200,000 keeps a lunar result.json near 110 MB
# (~560 bytes per sample) and its worker under ~0.5 GB, while the largest preset needs 7,200; the
# same limit as the formation spec's.
MAX_SAMPLES = 200_000

_CONTAINERS = (list, tuple, set, frozenset, dict)


def _leaves(tp) -> set:
    """The leaf types of an annotation, through Annotated, Optional/Union and Literal (whose
    values' types count); containers stay as their origin (``list[float]`` -> ``list``)."""
    origin = typing.get_origin(tp)
    if origin is Annotated:
        return _leaves(typing.get_args(tp)[0])
    if origin is Union or origin is types.UnionType:
        out: set = set()
        for arg in typing.get_args(tp):
            out |= _leaves(arg)
        return out
    if origin is Literal:
        return {type(v) for v in typing.get_args(tp)}
    return {tp if origin is None else origin}


def _element_leaves(tp) -> set | None:
    """Leaf types of the elements of a list/tuple annotation (None if ``tp`` holds no such list)."""
    origin = typing.get_origin(tp)
    if origin is Annotated:
        return _element_leaves(typing.get_args(tp)[0])
    if origin is Union or origin is types.UnionType:
        found = [e for e in (_element_leaves(a) for a in typing.get_args(tp)) if e is not None]
        return set().union(*found) if found else None
    if origin in (list, tuple, set, frozenset):
        out: set = set()
        for arg in typing.get_args(tp):
            if arg is not Ellipsis:
                out |= _leaves(arg)
        return out or {Any}
    return None


def _is_open(leaves: set) -> bool:
    """True if a value of these types may be a JSON object or array (a model, a container, Any)."""
    return any(
        leaf is Any or leaf is object or leaf in _CONTAINERS or (isinstance(leaf, type) and issubclass(leaf, BaseModel))
        for leaf in leaves
    )


def _expects(leaves: set) -> str:
    names = sorted({getattr(t, "__name__", str(t)) for t in leaves if t is not type(None)})
    return {"float": "a number", "int": "an integer", "str": "a string", "bool": "true or false"}.get(
        names[0] if len(names) == 1 else "", " or ".join(names) or "null"
    )


def _strict_input_errors(model: type[BaseModel], data: dict) -> list[InitErrorDetails]:
    """Type errors pydantic's lax mode would let through, or that would reach a validator as a
    value it cannot handle: a boolean where a number is expected (``"degree": true`` is not 1), a
    JSON object or array where a single value is expected (e.g. ``"law": {}``)."""
    errors: list[InitErrorDetails] = []
    for name, info in model.model_fields.items():
        key = info.alias if info.alias and info.alias in data else name
        if key not in data:
            continue
        value = data[key]
        leaves = _leaves(info.annotation)
        if _is_open(leaves) and not isinstance(value, bool):
            elements = _element_leaves(info.annotation)
            if isinstance(value, (list, tuple)) and elements is not None and not _is_open(elements):
                for i, item in enumerate(value):
                    if isinstance(item, bool) and bool not in elements:
                        errors.append(_strict_error((key, i), item, f"must be {_expects(elements)}, not a boolean"))
                    elif isinstance(item, (dict, list)):
                        errors.append(_strict_error((key, i), item, f"must be {_expects(elements)}, not a JSON "
                                                    f"{'object' if isinstance(item, dict) else 'array'}"))
            continue
        if _is_open(leaves):
            continue
        if isinstance(value, bool) and bool not in leaves:
            errors.append(_strict_error((key,), value, f"must be {_expects(leaves)}, not a boolean"))
        elif isinstance(value, (dict, list, tuple)):
            kind = "object" if isinstance(value, dict) else "array"
            allowed = [v for v in typing.get_args(info.annotation) if not isinstance(v, type)] if typing.get_origin(
                info.annotation) is Literal else []
            hint = f"one of {allowed}" if allowed else _expects(leaves)
            errors.append(_strict_error((key,), value, f"must be {hint}, not a JSON {kind}"))
    return errors


def _strict_error(loc: tuple, value: Any, msg: str) -> InitErrorDetails:
    # a standard error type (not a custom one): code that rebuilds errors from ``errors()`` keeps it
    return InitErrorDetails(type="value_error", loc=loc, input=value, ctx={"error": msg})


def computation_error(exc: BaseException, data: Any) -> "SpecError":
    """A spec whose validators could not compute with its values (a zero or denormal that divides,
    an overflow, a value of an unexpected type): refused naming the cause, never a 500."""
    text = repr(data)
    shown = data if len(text) <= 300 else text[:300] + "..."
    return SpecError.single(
        "(spec)", shown,
        f"these values cannot be computed with ({type(exc).__name__}: {exc}); check for zero, tiny (e.g. "
        "5e-324) or huge values; allowed: values within the documented ranges",
    )


def raise_at(model: str, loc: tuple, value: Any, msg: str):
    """Raise a validation error located at ``loc`` (so SpecError names that field, not the model)."""
    raise ValidationError.from_exception_data(model, [_strict_error(loc, value, msg)])


class StrictModel(BaseModel):
    """Unknown fields are refused, so a typo never silently falls back to a default; every float
    must be finite (no NaN or Infinity, also not as the strings "NaN"/"Infinity"); a boolean is
    never taken for a number and an object or array never for a single value."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)

    @model_validator(mode="wrap")
    @classmethod
    def _strict_types(cls, data, handler):
        if isinstance(data, dict):
            errors = _strict_input_errors(cls, data)
            if errors:
                raise ValidationError.from_exception_data(cls.__name__, errors)
        return handler(data)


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


def validate_object(data: Any, loc: str, what: str, validate, discriminators: tuple[str, ...] = ()):
    """``validate(data)`` for a JSON object (``what``: "a sweep", "a trade map" ...), pydantic's errors
    as our SpecError; anything but an object is refused at ``loc`` naming its type."""
    if not isinstance(data, dict):
        raise SpecError.single(loc, type(data).__name__, f"{what} must be a JSON object")
    try:
        return validate(data)
    except ValidationError as exc:
        raise spec_error_from_validation(exc, discriminators=discriminators) from None


def set_path(spec: dict, path: str, value: Any, loc: str | None = None) -> None:
    """``spec[a][b]… = value`` for the dotted ``path`` (a number indexes a list: ``r_km.0``), creating missing
    objects. A path that cannot be set raises SpecError at ``loc`` (naming the path) or, without it, at the part
    of the path reached (naming the value): the CLI's ``--set`` and the sweep, trade and design paths."""
    keys = path.split(".")

    def refuse(depth: int, msg: str):
        where = ".".join(keys[: depth + 1])
        raise SpecError.single(loc, path, msg) if loc else SpecError.single(where, value, msg)

    if not all(keys):
        refuse(len(keys) - 1, "a dotted path of field names such as controller.weights.w3")
    node: Any = spec
    for depth, key in enumerate(keys):
        parent = ".".join(keys[:depth]) or "(spec)"
        if isinstance(node, list):
            if not key.isdigit() or int(key) >= len(node):
                refuse(depth, f"{parent} is a list of {len(node)}: give an index 0..{len(node) - 1}")
            key = int(key)
        elif not isinstance(node, dict):
            refuse(depth, f"{parent} is a {type(node).__name__}, not an object or list")
        if depth == len(keys) - 1:
            node[key] = value
        else:
            if isinstance(node, dict) and node.get(key) is None:
                node[key] = {}
            node = node[key]
