"""The spacecraft's propulsion and masses (``"propulsion"``), shared by control and formation jobs.

A catalog thruster (``data/thrusters/``, served at ``GET /api/thrusters``) or a custom one, how
many fire together, the throttle, the dry and propellant masses. The controllers hold the thrust
under ``count × throttle × thrust_max_N`` (``limit_thrust``), the mass burns by the rocket
equation, and the run ends when the tank is empty.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from pydantic import Field, field_validator, model_validator

from orbitdeck.jobs.specs.common import StrictModel
from orbitdeck.propulsion import catalog
from orbitdeck.propulsion.catalog import power_table


class CustomThruster(StrictModel):
    """A thruster that is not in the catalog (one unit)."""

    thrust_max_N: float = Field(gt=0.0, le=1e4, description="highest thrust of one thruster [N]")
    thrust_min_N: float | None = Field(
        None, gt=0.0, le=1e4, description="lowest non-zero (throttle floor) thrust of one thruster [N]; none = no floor"
    )
    isp_s: float = Field(gt=0.0, le=1e5, description="specific impulse [s]")
    power_min_kW: float | None = Field(None, gt=0.0, le=1e4, description="lowest operating power of one thruster [kW]")
    power_max_kW: float | None = Field(None, gt=0.0, le=1e4, description="power at thrust_max_N of one thruster [kW]")
    isp_min_s: float | None = Field(None, gt=0.0, le=1e5, description="specific impulse at power_min_kW [s]; none = "
                                    "isp_s over the whole range")
    operating_points: list[list[float]] | None = Field(
        None, min_length=2, max_length=8,
        description="throttle table of one thruster: rows [power_kW, thrust_N, isp_s] rising in power (replaces the "
                    "linear law between the endpoints)")

    @model_validator(mode="after")
    def _floor_below_max(self):
        if self.thrust_min_N is not None and self.thrust_min_N > self.thrust_max_N:
            raise ValueError(f"thrust_min_N = {self.thrust_min_N:g} N is above thrust_max_N = "
                             f"{self.thrust_max_N:g} N; allowed 0 < thrust_min_N <= thrust_max_N")
        return self


class Battery(StrictModel):
    """A battery on the power bus: it runs the bus where the arrays cannot and, if allowed, the thrusters."""

    capacity_Wh: float = Field(gt=0.0, le=1e7, description="energy stored when full [Wh]")
    charge_efficiency: float = Field(0.95, gt=0.0, le=1.0, description="stored / drawn from the arrays when charging [-]")
    discharge_efficiency: float = Field(0.95, gt=0.0, le=1.0, description="delivered / taken from storage [-]")
    soc_min: float = Field(0.3, ge=0.0, lt=1.0, description="state of charge reserved for the bus: the thrusters "
                                                           "never draw the battery below it [-]")
    soc_initial: float = Field(1.0, ge=0.0, le=1.0, description="state of charge at the start [-]")
    charge_power_max_W: float | None = Field(None, gt=0.0, le=1e7, description="highest charging power drawn from "
                                             "the arrays [W]; none = any surplus")
    thruster_power_kW: float = Field(0.0, ge=0.0, le=1e4, description="power the battery gives the thrusters where "
                                     "the arrays cannot run them (in shadow) [kW]; 0 = the battery never runs them")


class Power(StrictModel):
    """Solar-electric: the thrusters run on what the arrays give (control/power.py)."""

    array_power_1au_kW: float = Field(gt=0.0, le=1e4, description="array power at 1 AU, fully lit [kW]")
    pointing: Literal["sun-tracking", "body-fixed"] = Field(
        "sun-tracking", description="sun-tracking: the arrays face the Sun (no cosine loss); body-fixed: their normal is "
                                    "held at normal_rtn in the orbit frame, power × max(0, cos(normal, Sun))")
    normal_rtn: list[float] = Field(
        [0.0, 0.0, 1.0], min_length=3, max_length=3,
        description="body-fixed array normal in (radial, transverse, orbit normal) of the inertial orbit [-]")
    bus_load_W: float = Field(0.0, ge=0.0, le=1e7, description="the spacecraft bus' load, served first [W]")
    battery: Battery | None = Field(None, description="none = no battery: the thrusters run on what the arrays give")

    @field_validator("normal_rtn")
    @classmethod
    def _unit_normal(cls, n):
        if sum(x * x for x in n) < 1e-12:
            raise ValueError("normal_rtn is the zero vector; give a direction in (radial, transverse, normal)")
        return n


@dataclass(frozen=True)
class ResolvedPropulsion:
    """What the runners need, whatever the spec said: totals over the firing thrusters."""

    thruster: str
    thrust_max_N: float          # available: count × throttle × one thruster's maximum
    thrust_min_N: float | None   # one thruster at its throttle floor
    isp_s: float
    wet_mass_kg: float
    dry_mass_kg: float
    propellant_kg: float
    limit_thrust: bool
    count: int
    throttle: float
    power: dict | None = None    # {array_power_1au_kW, pointing, bus_load_kW, battery, operating_points, count, …}

    def as_dict(self) -> dict:
        return dict(self.__dict__)


class Propulsion(StrictModel):
    thruster: str = Field(
        description="a catalog thruster (GET /api/thrusters: e.g. BPT-4000, NEXT, NSTAR-Dawn, NASA-457M) or 'custom'",
        max_length=64,
    )
    custom: CustomThruster | None = Field(None, description="the thruster's limits when thruster = 'custom'")
    count: int = Field(1, ge=1, le=64, description="thrusters firing together along the commanded direction [-]")
    throttle: float = Field(1.0, gt=0.0, le=1.0, description="fraction of the maximum thrust made available [-]")
    isp_s: float | None = Field(None, gt=0.0, le=1e5, description="override the thruster's specific impulse [s]")
    dry_mass_kg: float = Field(gt=0.0, le=1e6, description="spacecraft mass without propellant [kg]")
    propellant_kg: float = Field(ge=0.0, le=1e6, description="propellant loaded at the start [kg]")
    power: Power | None = Field(
        None,
        description="solar arrays: the thrust follows the power (zero in full shadow, linear in the thruster's power "
                    "range); none = the thruster always has its power",
    )
    limit_thrust: bool = Field(
        True,
        description="true: every controller holds the thrust under count × throttle × thrust_max_N; false: the "
                    "controller is uncapped and only judged against the thruster (feasibility verdict)",
    )

    @field_validator("thruster")
    @classmethod
    def _in_catalog(cls, name):
        names = list(catalog())
        if name != "custom" and name not in names:
            raise ValueError(f"unknown thruster; allowed {names + ['custom']}")
        return name

    @model_validator(mode="after")
    def _custom_given(self):
        if self.thruster == "custom":
            if self.custom is None:
                raise ValueError("thruster = 'custom' needs propulsion.custom {thrust_max_N, isp_s}")
        elif self.custom is not None:
            raise ValueError(f"propulsion.custom is only read with thruster = 'custom' (got thruster {self.thruster!r})")
        return self

    @model_validator(mode="after")
    def _power_range_known(self):
        if self.power is None:
            return self
        try:
            table = self._power_table()
        except ValueError as exc:
            raise ValueError(f"propulsion operating points: {exc}") from None
        if table is None:
            where = "propulsion.custom.power_min_kW/power_max_kW/thrust_min_N" if self.thruster == "custom" else \
                f"the catalog entry {self.thruster!r} (it gives no power range or minimum thrust)"
            raise ValueError(f"propulsion.power needs the thruster's power range and minimum thrust: set {where}, "
                             "or drop propulsion.power")
        if not self.limit_thrust:
            raise ValueError("propulsion.power limits the thrust by the light; allowed with limit_thrust = true")
        bat = self.power.battery
        if bat is not None and 0.0 < bat.thruster_power_kW < self.count * table[0][0]:
            raise ValueError(f"propulsion.power.battery.thruster_power_kW = {bat.thruster_power_kW:g} kW cannot run "
                             f"{self.count} thruster(s) (lowest operating power {table[0][0]:g} kW each); allowed 0 "
                             f"or >= {self.count * table[0][0]:g} kW")
        return self

    def _power_table(self):
        if self.thruster == "custom":
            c = self.custom
            return power_table(c.power_min_kW, c.power_max_kW, c.thrust_min_N, c.thrust_max_N, c.isp_s, c.isp_min_s,
                               c.operating_points)
        return catalog()[self.thruster].power_table()

    def resolved(self) -> ResolvedPropulsion:
        if self.thruster == "custom":
            one_max, one_min, isp = self.custom.thrust_max_N, self.custom.thrust_min_N, self.custom.isp_s
        else:
            t = catalog()[self.thruster]
            one_max, one_min, isp = t.thrust_max_N, t.thrust_min_N, t.isp_s
        power = None
        if self.power is not None:
            table = self._power_table()
            (pmin, fmin, _i0), (pmax, fmax, isp_ref) = table[0], table[-1]
            pw = self.power
            power = {"array_power_1au_kW": pw.array_power_1au_kW, "pointing": pw.pointing,
                     "normal_rtn": list(pw.normal_rtn) if pw.pointing == "body-fixed" else None,
                     "bus_load_kW": pw.bus_load_W / 1000.0,
                     "battery": None if pw.battery is None else pw.battery.model_dump(),
                     "power_min_kW": pmin, "power_max_kW": pmax, "thrust_min_fraction": fmin / fmax,
                     "operating_points": [(p, f / fmax, i / isp_ref) for p, f, i in table],
                     "isp_follows_power": len({i for _p, _f, i in table}) > 1,
                     "count": self.count, "throttle": self.throttle}
        return ResolvedPropulsion(
            thruster=self.thruster, thrust_max_N=self.count * self.throttle * one_max, thrust_min_N=one_min,
            isp_s=self.isp_s or isp, wet_mass_kg=self.dry_mass_kg + self.propellant_kg, dry_mass_kg=self.dry_mass_kg,
            propellant_kg=self.propellant_kg, limit_thrust=self.limit_thrust, count=self.count, throttle=self.throttle,
            power=power,
        )
