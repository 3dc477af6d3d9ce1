"""Design-space requests: trade maps (``"kind": "trade"``) and inverse design (``"kind": "design"``).

Neither is one computation: a trade map is a grid of cells (analytic, or child jobs run on the
sweep path), an inverse design a sequence of child control jobs chosen by an optimizer. Both are
validated here, with units in the field names, like every job spec.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import Field, TypeAdapter, field_validator, model_validator

from orbitdeck.jobs.specs import SpecError, parse_spec
from orbitdeck.jobs.specs.common import StrictModel, validate_object
from orbitdeck.propulsion import catalog

MAX_NUMERIC_CELLS = 200
MAX_ANALYTIC_CELLS = 40_000   # ≈2 s of analytic floors in the API process
MAP_KINDS = ("mass-thruster", "inclination-thrust", "altitude-inclination")
NODE_RATE_MODELS = ("j2", "j2+earth+sun", "zonal", "zonal+earth", "zonal+earth+sun")


class Axis(StrictModel):
    """An evenly spaced axis: ``count`` values from ``min`` to ``max``."""

    min: float = Field(description="first value")
    max: float = Field(description="last value")
    count: int = Field(ge=2, le=2000, description="number of values [-]")

    @model_validator(mode="after")
    def _ordered(self):
        if not self.max > self.min:
            raise ValueError(f"need max > min; got min={self.min:g}, max={self.max:g}")
        return self

    def values(self) -> list[float]:
        step = (self.max - self.min) / (self.count - 1)
        return [self.min + k * step for k in range(self.count)]


class ThrusterChoice(StrictModel):
    thruster: str = Field(max_length=64, description="a catalog thruster (GET /api/thrusters)")
    count: int = Field(1, ge=1, le=64, description="thrusters firing together [-]")

    @model_validator(mode="after")
    def _known(self):
        if self.thruster not in catalog():
            raise ValueError(f"unknown thruster {self.thruster!r}; allowed {list(catalog())}")
        return self

    @property
    def label(self) -> str:
        return self.thruster if self.count == 1 else f"{self.count}× {self.thruster}"


def _base_control(base: dict, field: str = "base") -> dict:
    """The base as a validated control spec with its defaults filled in."""
    try:
        model = parse_spec(base)
    except SpecError as exc:
        raise ValueError("; ".join(f"{field}.{e['loc']}: {e['msg']}" for e in exc.errors)) from None
    if model.kind != "control":
        raise ValueError(f"{field} must be a control spec (kind 'control'); got kind {model.kind!r}")
    return model.model_dump(mode="json")


class _OnControlSpec(StrictModel):
    """A request built on a control spec ``base`` (validated, defaults filled in), with a name."""

    name: str | None = Field(None, max_length=200)
    base: dict[str, Any] = Field(description="control spec")

    @field_validator("base")
    @classmethod
    def _base_is_control(cls, base):
        return _base_control(base)


class MassThrusterMap(_OnControlSpec):
    """Spacecraft mass × thruster: one child control job per cell (verdict, peak-thrust ratio, propellant/year)."""

    map: Literal["mass-thruster"] = "mass-thruster"
    base: dict[str, Any] = Field(description="control spec of every cell (orbit, controller, duration)")
    masses_kg: list[Annotated[float, Field(gt=0.0, le=1e6)]] = Field(
        min_length=1, max_length=50, description="initial (wet) masses [kg]")
    thrusters: list[ThrusterChoice] = Field(min_length=1, max_length=50, description="catalog thrusters and counts")
    propellant_fraction: float = Field(0.3, gt=0.0, lt=1.0, description="propellant / wet mass of every cell [-]")

    @model_validator(mode="after")
    def _check(self):
        if len(self.masses_kg) * len(self.thrusters) > MAX_NUMERIC_CELLS:
            raise ValueError(f"{len(self.masses_kg)} × {len(self.thrusters)} cells; allowed at most "
                             f"{MAX_NUMERIC_CELLS}")
        return self


class InclinationThrustMap(_OnControlSpec):
    """Floors vs inclination: analytic curves (several node-rate models) beside short numerical runs."""

    map: Literal["inclination-thrust"] = "inclination-thrust"
    base: dict[str, Any] = Field(description="control spec giving the orbit, the force model and the Sun-synchronous "
                                             "rate; the numerical cells propagate it uncontrolled")
    inclinations_deg: Axis = Field(default_factory=lambda: Axis(min=80.0, max=150.0, count=141),
                                   description="analytic curve [deg]")
    numeric_inclinations_deg: list[Annotated[float, Field(gt=0.0, lt=180.0)]] = Field(
        default_factory=lambda: [80.0, 90.0, 100.0, 120.0, 150.0], max_length=60,
        description="inclinations of the numerical runs [deg] (the natural Sun-synchronous inclination is added)")
    numeric_duration_days: float = Field(1.0, gt=0.0, le=30.0, description="length of each numerical run [day]")
    mass_kg: float = Field(1000.0, gt=0.0, le=1e6, description="spacecraft mass of the thrust floor [kg]")

    @model_validator(mode="after")
    def _check(self):
        if not (0.0 < self.inclinations_deg.min and self.inclinations_deg.max < 180.0):
            raise ValueError("inclinations_deg must lie in (0, 180) deg")
        return self


class AltitudeInclinationMap(StrictModel):
    """Thrust and Δv floor over altitude × inclination (analytic, no job is run)."""

    map: Literal["altitude-inclination"] = "altitude-inclination"
    name: str | None = Field(None, max_length=200)
    altitudes_km: Axis = Field(default_factory=lambda: Axis(min=20.0, max=500.0, count=100),
                               description="altitude above the field's reference radius [km]")
    inclinations_deg: Axis = Field(default_factory=lambda: Axis(min=80.0, max=150.0, count=100),
                                   description="inclination [deg]")
    eccentricity: float = Field(0.0013, ge=0.0, lt=0.5, description="eccentricity of every cell [-]")
    mass_kg: float = Field(1000.0, gt=0.0, le=1e6, description="spacecraft mass of the thrust floor [kg]")
    model: Literal[NODE_RATE_MODELS] = Field("zonal+earth+sun", description="natural node-rate model")
    gravity_model: str = Field("LP165P", max_length=64, description="field giving μ, R and the zonals")
    gravity_degree: int = Field(10, ge=2, le=100, description="highest zonal included [-]")
    sun_synchronous_rate_deg_per_day: float = Field(0.9856, ge=-10.0, le=10.0, description="node rate to hold [deg/day]")

    @model_validator(mode="after")
    def _check(self):
        if self.altitudes_km.min <= 0.0:
            raise ValueError(f"altitudes_km.min = {self.altitudes_km.min:g} km; allowed > 0")
        if not (0.0 < self.inclinations_deg.min and self.inclinations_deg.max < 180.0):
            raise ValueError("inclinations_deg must lie in (0, 180) deg")
        if self.altitudes_km.count * self.inclinations_deg.count > MAX_ANALYTIC_CELLS:
            raise ValueError(f"at most {MAX_ANALYTIC_CELLS} cells")
        from orbitdeck.physics.gravity.models import available_models

        if self.gravity_model not in available_models():
            raise ValueError(f"unknown gravity_model {self.gravity_model!r}; allowed {available_models()}")
        return self


class TradeRequest(StrictModel):
    kind: Literal["trade"] = "trade"
    spec: Annotated[Union[MassThrusterMap, InclinationThrustMap, AltitudeInclinationMap],
                    Field(discriminator="map")] = Field(description="the map")


class Variable(StrictModel):
    """One controller setting the optimizer may change, within [low, high]."""

    low: float = Field(description="lower bound")
    high: float = Field(description="upper bound")
    log: bool = Field(False, description="search log10 of the value (weights spanning decades)")

    @model_validator(mode="after")
    def _ordered(self):
        if not self.high > self.low or (self.log and self.low <= 0.0):
            raise ValueError(f"need high > low (and low > 0 when log); got low={self.low:g}, high={self.high:g}")
        return self


VARIABLE_PATHS = {
    "w3": "controller.weights.w3",
    "w1": "controller.weights.w1",
    "w2": "controller.weights.w2",
    "switch_latitude_deg": "controller.switch_latitude_deg",
    "node_window_deg": "controller.node_window_deg",
    "w_a": "controller.weights.w_a",
    "w_e": "controller.weights.w_e",
}


class DesignRequirements(StrictModel):
    node_error_max_deg: float = Field(gt=0.0, le=180.0, description="largest allowed node error [deg]")
    inclination_error_max_deg: float = Field(gt=0.0, le=180.0, description="largest allowed inclination error [deg]")
    periapsis_alt_min_km: float | None = Field(None, ge=-1000.0, le=1e5, description="lowest allowed periapsis altitude [km]")
    periapsis_alt_max_km: float | None = Field(None, ge=-1000.0, le=1e5, description="highest allowed periapsis altitude [km]")
    duration_days: float = Field(gt=0.0, le=365.0, description="over how long the requirement must hold [day]")

    @model_validator(mode="after")
    def _band(self):
        lo, hi = self.periapsis_alt_min_km, self.periapsis_alt_max_km
        if lo is not None and hi is not None and not hi > lo:
            raise ValueError(f"periapsis band needs max > min; got {lo:g} .. {hi:g} km")
        return self


class DesignRequest(_OnControlSpec):
    """Inverse design: the controller settings meeting ``requirements`` at the least propellant."""

    kind: Literal["design"] = "design"
    base: dict[str, Any] = Field(description="control spec with a propulsion block (the thruster and masses)")
    requirements: DesignRequirements
    variables: dict[str, Variable] = Field(
        default_factory=lambda: {"w3": Variable(low=0.01, high=100.0, log=True)},
        description=f"settings to search, by name: {list(VARIABLE_PATHS)} (w3 required)")
    scan_points: int = Field(6, ge=2, le=40, description="first, parallel scan: values per variable [-]")
    max_trials: int = Field(30, ge=2, le=200, description="most child runs in all [-]")
    tolerance: float = Field(0.02, gt=0.0, le=1.0, description="optimizer tolerance on each normalized variable [-]")

    @model_validator(mode="after")
    def _check(self):
        unknown = sorted(set(self.variables) - set(VARIABLE_PATHS))
        if unknown:
            raise ValueError(f"unknown variables {unknown}; allowed {list(VARIABLE_PATHS)}")
        if "w3" not in self.variables:
            raise ValueError("variables must include w3")
        if self.variables["w3"].low <= 0.0:
            raise ValueError("w3 must stay > 0: variables.w3.low > 0")
        if self.base.get("propulsion") is None:
            raise ValueError("base needs a propulsion block (thruster and masses): the design is for one thruster")
        return self


_TRADE = TypeAdapter(TradeRequest)
_DESIGN = TypeAdapter(DesignRequest)


def parse_trade(data: Any) -> TradeRequest:
    """``{"kind": "trade", "map": ..., ...}`` → TradeRequest; SpecError names field, value, range."""
    return validate_object(data, "(trade)", "a trade map", lambda d: _TRADE.validate_python(
        {"kind": "trade", "spec": {k: v for k, v in d.items() if k != "kind"}}), discriminators=("spec", *MAP_KINDS))


def parse_design(data: Any) -> DesignRequest:
    return validate_object(data, "(design)", "an inverse design", _DESIGN.validate_python)

