"""The lunar propagation job spec (``"kind": "propagate"``), and the scenario block the
control spec extends. Units are in the field names: km, km/s, deg, s, days."""

from __future__ import annotations

import math
from datetime import datetime, timezone
from typing import Literal

from pydantic import Field, field_validator, model_validator

from orbitdeck.jobs.specs.common import StrictModel
from orbitdeck.physics.constants import MOON_RADIUS_KM
from orbitdeck.physics.gravity.models import available_models, model_path
from orbitdeck.physics.gravity.readers import file_max_degree

MU_FOR_VALIDATION = 4902.801056  # LP165P GM; the runner uses the chosen field's own GM


class Elements(StrictModel):
    """Osculating Keplerian elements about the Moon (thesis Appendix A)."""

    a_km: float = Field(gt=MOON_RADIUS_KM, le=100000.0, description="semimajor axis [km]")
    e: float = Field(ge=0.0, lt=1.0, description="eccentricity [-]")
    i_deg: float = Field(ge=0.0, le=180.0, description="inclination [deg]")
    raan_deg: float = Field(ge=-360.0, le=360.0, description="right ascension of the ascending node [deg]")
    argp_deg: float = Field(ge=-360.0, le=360.0, description="argument of periapsis [deg]")
    nu_deg: float = Field(ge=-360.0, le=360.0, description="true anomaly [deg]")

    @model_validator(mode="after")
    def _periapsis_above_surface(self):
        rp = self.a_km * (1.0 - self.e)
        if rp <= MOON_RADIUS_KM:
            raise ValueError(
                f"periapsis radius a(1-e) = {rp:.3f} km is below the lunar surface; "
                f"allowed a(1-e) > {MOON_RADIUS_KM} km (periapsis altitude > 0 km)"
            )
        return self


class Cartesian(StrictModel):
    r_km: list[float] = Field(min_length=3, max_length=3, description="position [km]")
    v_kms: list[float] = Field(min_length=3, max_length=3, description="velocity [km/s]")

    @field_validator("r_km")
    @classmethod
    def _outside_moon(cls, r):
        norm = math.sqrt(sum(x * x for x in r))
        if norm <= MOON_RADIUS_KM:
            raise ValueError(f"|r| = {norm:.3f} km is inside the Moon; allowed |r| > {MOON_RADIUS_KM} km")
        return r


class InitialState(StrictModel):
    frame: Literal["inertial", "rotating"] = Field(
        "inertial",
        description="inertial = selenographic axes frozen at the epoch (thesis App. B); rotating = mean selenographic",
    )
    elements: Elements | None = None
    cartesian: Cartesian | None = None

    @model_validator(mode="after")
    def _exactly_one(self):
        if (self.elements is None) == (self.cartesian is None):
            raise ValueError("give exactly one of 'elements' or 'cartesian'")
        return self


class Gravity(StrictModel):
    model: str = Field("LP165P", description="LP165P or a .sha/.gfc/.cof file name under data/gravity")
    degree: int = Field(25, ge=0, le=400, description="maximum degree l_max")
    order: int = Field(25, ge=0, le=400, description="maximum order m_max")

    @model_validator(mode="after")
    def _fits_file(self):
        try:
            path = model_path(self.model)
        except FileNotFoundError:
            raise ValueError(f"unknown gravity model {self.model!r}; allowed {available_models()}") from None
        nmax = file_max_degree(path)
        if self.degree > nmax:
            raise ValueError(f"degree {self.degree} exceeds the {self.model} file's {nmax}; allowed 0..{nmax}")
        if self.order > self.degree:
            raise ValueError(f"order {self.order} exceeds degree {self.degree}; allowed 0..{self.degree}")
        return self


class Perturbations(StrictModel):
    earth: bool = Field(True, description="Earth third-body attraction")
    sun: bool = Field(True, description="Sun third-body attraction")
    ephemeris: Literal["de421", "analytic"] = Field(
        "de421", description="de421 = JPL DE421; analytic = low-precision series (thesis-style)"
    )
    rotation: Literal["mean", "true"] = Field(
        "mean",
        description="mean = uniform rotation ω_m (thesis); true = DE421 physical librations (principal axes)",
    )


class Integrator(StrictModel):
    method: Literal["dop853", "adams"] = Field(
        "dop853",
        description="dop853 = compiled Dormand-Prince 8(5,3) (default); adams = variable-order Adams (LSODA, "
        "like the thesis' ode113), slower, for cross-checks",
    )
    rtol: float = Field(1e-12, ge=1e-15, le=1e-3, description="relative tolerance")
    atol_km: float = Field(1e-9, ge=1e-15, le=1.0, description="absolute position tolerance [km]")
    max_step_s: float | None = Field(None, gt=0.0, le=86400.0, description="largest step [s]")


class Events(StrictModel):
    latitudes_deg: list[float] = Field(
        default_factory=lambda: [0.0], description="latitudes whose crossings are recorded [deg]"
    )
    poles: bool = Field(True, description="record pole passages (latitude extrema)")
    rotating_nodes_deg: list[float] = Field(
        default_factory=list, description="rotating-frame node Ω_R crossings to record [deg]"
    )

    @field_validator("latitudes_deg")
    @classmethod
    def _lat_range(cls, v):
        for x in v:
            if not -90.0 < x < 90.0:
                raise ValueError(f"latitude {x} deg outside the allowed -90 < latitude < 90 deg")
        return v


class LunarScenario(StrictModel):
    """Everything a lunar orbit job needs besides its kind and controller."""

    name: str | None = Field(None, max_length=200)
    epoch: str = Field("2007-03-01T00:00:00Z", description="start epoch, ISO 8601 UTC")
    duration_days: float = Field(gt=0.0, le=3650.0, description="propagation span [days]")
    initial: InitialState
    gravity: Gravity = Field(default_factory=Gravity)
    perturbations: Perturbations = Field(default_factory=Perturbations)
    integrator: Integrator = Field(default_factory=Integrator)
    output_step_s: float = Field(600.0, gt=0.0, le=864000.0, description="output sampling step [s]")
    events: Events = Field(default_factory=Events)

    @field_validator("epoch")
    @classmethod
    def _iso_epoch(cls, v):
        try:
            dt = datetime.fromisoformat(v.replace("Z", "+00:00"))
        except ValueError:
            raise ValueError("not an ISO 8601 date-time such as 2007-03-01T00:00:00Z") from None
        if dt.tzinfo is not None and dt.utcoffset() != timezone.utc.utcoffset(None):
            raise ValueError("give the epoch in UTC (suffix Z)")
        if not 1900 <= dt.year <= 2049:
            raise ValueError(f"year {dt.year} outside the DE421 span; allowed 1900..2049")
        return v

    @model_validator(mode="after")
    def _output_count(self):
        n = self.duration_days * 86400.0 / self.output_step_s
        if n > 2_000_000:
            raise ValueError(
                f"duration/output_step gives {n:.0f} samples; allowed at most 2,000,000 (raise output_step_s)"
            )
        return self


class PropagateSpec(LunarScenario):
    kind: Literal["propagate"] = "propagate"
