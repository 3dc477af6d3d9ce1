"""The lunar propagation job spec (``"kind": "propagate"``), and the scenario block the
control spec extends. Units are in the field names: km, km/s, deg, s, days."""

from __future__ import annotations

import math
from datetime import datetime, timezone
from typing import Literal

from pydantic import Field, field_validator, model_validator

from orbitdeck.jobs.specs.common import MAX_SAMPLES, StrictModel, raise_at
from orbitdeck.physics.constants import MOON_RADIUS_KM
from orbitdeck.physics.gravity.models import available_models, model_path
from orbitdeck.physics.gravity.readers import file_max_degree
from orbitdeck.propagation.gauss_jackson import DEFAULT_CORRECTOR as GJ_DEFAULT_CORRECTOR
from orbitdeck.propagation.gauss_jackson import DEFAULT_STEP_S as GJ_DEFAULT_STEP_S  # why these: that module

MU_FOR_VALIDATION = 4902.801056  # LP165P GM; the runner uses the chosen field's own GM
# A Cartesian initial state is bounded like the elements (a_km <= 100,000 km, so no bound orbit
# of the elements form reaches beyond 200,000 km) and to speeds far above lunar escape (2.4 km/s).
MAX_RADIUS_KM = 200_000.0
MAX_SPEED_KMS = 50.0
# Integrator step budget: duration / max_step_s forced steps at most (each DOP853 step is 12
# right-hand sides; 10 million steps of a 25x25 field take ~10 minutes), and a step floor.
MAX_FORCED_STEPS = 10_000_000
MIN_MAX_STEP_S = 0.1
GRAVITY_NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}$"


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
        norm = math.hypot(*r)  # no overflow for huge components
        if norm <= MOON_RADIUS_KM:
            raise ValueError(f"|r| = {norm:.3f} km is inside the Moon; allowed |r| > {MOON_RADIUS_KM} km")
        if norm > MAX_RADIUS_KM:
            raise ValueError(f"|r| = {norm:.6g} km is too far from the Moon; allowed "
                             f"{MOON_RADIUS_KM} km < |r| <= {MAX_RADIUS_KM:.0f} km")
        return r

    @field_validator("v_kms")
    @classmethod
    def _speed(cls, v):
        norm = math.hypot(*v)
        if norm > MAX_SPEED_KMS:
            raise ValueError(f"|v| = {norm:.6g} km/s; allowed |v| <= {MAX_SPEED_KMS:g} km/s")
        return v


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
    model: str = Field(
        "LP165P",
        max_length=64,
        pattern=GRAVITY_NAME_PATTERN,
        description="LP165P or a .sha/.gfc/.cof file name under data/gravity (a plain file name: letters, "
        "digits, '_', '.', '+', '-'; at most 64 characters)",
    )
    degree: int = Field(25, ge=0, le=400, description="maximum degree l_max (at most the model file's degree: LP165P 165)")
    order: int = Field(25, ge=0, le=400, description="maximum order m_max (at most the degree)")

    @model_validator(mode="after")
    def _fits_file(self):
        allowed = available_models()
        if self.model not in allowed:  # only the listed models: never an arbitrary file of the folder
            raise ValueError(f"unknown gravity model {self.model!r}; allowed {allowed}")
        try:
            path = model_path(self.model)
            nmax = file_max_degree(path)
        except Exception as exc:  # an unreadable file: say so without the server's paths
            reason = type(exc).__name__
            raise ValueError(f"gravity model {self.model!r} cannot be read ({reason}); allowed {allowed}") from None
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


# Gauss-Jackson's fixed step: bounds, and the steps per revolution of the initial orbit it needs to
# stay accurate (8th order; 20 days of LP165P 25x25: 30 s = 236 steps per revolution -> 5 mm).
GJ_MIN_STEP_S = 0.5
GJ_MAX_STEP_S = 600.0
GJ_MIN_STEPS_PER_REV = 60


class Integrator(StrictModel):
    """DOP853 is the default: it controls its error (rtol, atol_km) on any orbit, eccentric or
    impacting, and it is what the control arcs use. ``gauss_jackson`` is the fast choice for long
    near-circular propagations (1 or 2 evaluations per step against DOP853's 12): its accuracy is set
    by ``step_s`` and ``corrector``, not by rtol/atol_km."""

    method: Literal["dop853", "adams", "gauss_jackson"] = Field(
        "dop853",
        description="dop853 = compiled Dormand-Prince 8(5,3), adaptive, error-controlled by rtol/atol_km (default); "
        "gauss_jackson = compiled fixed-step 8th-order Gauss-Jackson (step_s sets its accuracy; fastest for long "
        "near-circular runs); adams = variable-order Adams (LSODA, like the thesis' ode113), slower, for cross-checks",
    )
    rtol: float = Field(1e-12, ge=1e-15, le=1e-3, description="relative tolerance (dop853, adams)")
    atol_km: float = Field(1e-9, ge=1e-15, le=1.0, description="absolute position tolerance [km] (dop853, adams)")
    max_step_s: float | None = Field(
        None, ge=MIN_MAX_STEP_S, le=86400.0,
        description=f"largest step [s]; at least {MIN_MAX_STEP_S} s and duration / {MAX_FORCED_STEPS:,} steps",
    )
    step_s: float | None = Field(
        None, description=f"gauss_jackson's fixed step [s] (null: {GJ_DEFAULT_STEP_S['pec']:g} s with corrector pec, "
        f"{GJ_DEFAULT_STEP_S['pece']:g} s with pece); allowed {GJ_MIN_STEP_S:g}..{GJ_MAX_STEP_S:g} s and at least "
        f"{GJ_MIN_STEPS_PER_REV} steps per revolution of the initial orbit; only with method gauss_jackson",
    )
    corrector: Literal["pec", "pece"] | None = Field(
        None, description="gauss_jackson's corrector: pec = one force evaluation a step (null: pec, default step 20 s), "
        "pece = two (default step 30 s); pec at 20 s measured more accurate and cheaper than pece at 30 s; only "
        "with method gauss_jackson",
        json_schema_extra={"x-null-label": "auto (pec)"},
    )

    @model_validator(mode="after")
    def _step_for_gauss_jackson(self):
        if self.corrector is not None and self.method != "gauss_jackson":
            raise_at("Integrator", ("corrector",), self.corrector,
                     f"integrator.corrector is the corrector of method gauss_jackson (got method {self.method!r}); "
                     "allowed: null, or set method to 'gauss_jackson'")
        if self.step_s is None:
            return self
        if self.method != "gauss_jackson":
            raise_at("Integrator", ("step_s",), self.step_s,
                     f"integrator.step_s is the fixed step of method gauss_jackson (got method {self.method!r}); "
                     "allowed: null, or set method to 'gauss_jackson'")
        if not GJ_MIN_STEP_S <= self.step_s <= GJ_MAX_STEP_S:
            raise_at("Integrator", ("step_s",), self.step_s,
                     f"integrator.step_s = {self.step_s:g} s; allowed {GJ_MIN_STEP_S:g} <= step_s <= "
                     f"{GJ_MAX_STEP_S:g} s")
        return self

    def gauss_jackson_corrector(self) -> str:
        return GJ_DEFAULT_CORRECTOR if self.corrector is None else self.corrector

    def gauss_jackson_step_s(self) -> float:
        return GJ_DEFAULT_STEP_S[self.gauss_jackson_corrector()] if self.step_s is None else self.step_s


def _initial_period_s(initial: "InitialState") -> float | None:
    """Kepler period of the initial orbit about the Moon (None when unbound), for the step check."""
    if initial.elements is not None:
        a = initial.elements.a_km
    else:
        r = math.hypot(*initial.cartesian.r_km)
        v = math.hypot(*initial.cartesian.v_kms)
        inv_a = 2.0 / r - v * v / MU_FOR_VALIDATION
        if inv_a <= 0.0:
            return None
        a = 1.0 / inv_a
    return 2.0 * math.pi * math.sqrt(a**3 / MU_FOR_VALIDATION)


class Events(StrictModel):
    latitudes_deg: list[float] = Field(
        default_factory=lambda: [0.0], max_length=32, description="latitudes whose crossings are recorded [deg]"
    )
    poles: bool = Field(True, description="record pole passages (latitude extrema)")
    rotating_nodes_deg: list[float] = Field(
        default_factory=list, max_length=32, description="rotating-frame node Ω_R crossings to record [deg]"
    )

    @field_validator("latitudes_deg")
    @classmethod
    def _lat_range(cls, v):
        for x in v:
            if not -90.0 < x < 90.0:
                raise ValueError(f"latitude {x} deg outside the allowed -90 < latitude < 90 deg")
        return v

    @field_validator("rotating_nodes_deg")
    @classmethod
    def _node_range(cls, v):
        for x in v:
            if not -360.0 <= x <= 360.0:
                raise ValueError(f"node {x} deg outside the allowed -360 <= node <= 360 deg")
        return v


class LunarScenario(StrictModel):
    """Everything a lunar orbit job needs besides its kind and controller."""

    name: str | None = Field(None, max_length=200)
    epoch: str = Field("2007-03-01T00:00:00Z", max_length=40, description="start epoch, ISO 8601 UTC")
    duration_days: float = Field(gt=0.0, le=3650.0, description="propagation span [days]")
    initial: InitialState
    gravity: Gravity = Field(default_factory=Gravity)
    perturbations: Perturbations = Field(default_factory=Perturbations)
    integrator: Integrator = Field(default_factory=Integrator)
    output_step_s: float = Field(600.0, gt=0.0, le=864000.0, description="output sampling step [s]")
    events: Events = Field(default_factory=Events)
    shadow_model: Literal["conical", "cylindrical"] = Field(
        "conical",
        description="shadows of the Moon and the Earth in result.lighting: conical with penumbra (shadow fraction "
                    "0…1) or cylindrical (umbra only)",
    )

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
    def _budgets(self):
        span_s = self.duration_days * 86400.0
        n = span_s / self.output_step_s + 1
        if n > MAX_SAMPLES:
            raise_at(type(self).__name__, ("output_step_s",), self.output_step_s,
                f"output_step_s = {self.output_step_s:g} s over duration_days = {self.duration_days:g} gives "
                f"{n:,.0f} samples; allowed at most {MAX_SAMPLES:,} samples per job: output_step_s >= "
                f"{math.ceil(span_s / (MAX_SAMPLES - 1)):g} s fits (or shorten duration_days)"
            )
        ig = self.integrator
        if ig.method == "gauss_jackson":
            step = ig.gauss_jackson_step_s()
            period = _initial_period_s(self.initial)
            if period is not None and period / step < GJ_MIN_STEPS_PER_REV:
                raise_at(type(self).__name__, ("integrator", "step_s"), step,
                    f"integrator.step_s = {step:g} s gives {period / step:.1f} steps per revolution of the initial "
                    f"orbit (period {period:.0f} s); gauss_jackson needs at least {GJ_MIN_STEPS_PER_REV}: allowed "
                    f"{GJ_MIN_STEP_S:g} <= step_s <= {max(GJ_MIN_STEP_S, period / GJ_MIN_STEPS_PER_REV):.3g} s "
                    "(or method dop853)")
            if span_s / step > MAX_FORCED_STEPS:
                raise_at(type(self).__name__, ("integrator", "step_s"), step,
                    f"integrator.step_s = {step:g} s over duration_days = {self.duration_days:g} gives "
                    f"{span_s / step:,.0f} steps; allowed at most {MAX_FORCED_STEPS:,} steps: integrator.step_s >= "
                    f"{span_s / MAX_FORCED_STEPS:.3g} s fits")
        h = self.integrator.max_step_s
        if h is not None and span_s / h > MAX_FORCED_STEPS:
            raise_at(type(self).__name__, ("integrator", "max_step_s"), h,
                f"integrator.max_step_s = {h:g} s over duration_days = {self.duration_days:g} forces "
                f"{span_s / h:,.0f} steps; allowed at most {MAX_FORCED_STEPS:,} steps: integrator.max_step_s >= "
                f"{span_s / MAX_FORCED_STEPS:.3g} s fits (or leave it unset)"
            )
        return self


class PropagateSpec(LunarScenario):
    kind: Literal["propagate"] = "propagate"
