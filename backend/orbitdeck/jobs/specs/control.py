"""The low-thrust control job spec (``"kind": "control"``): a lunar scenario plus a controller.

Thesis §4-5: Controller A (λ(tf) = 0), Controller B (terminal state), the switching scheduler
(§4.6, §5.4) and the conventions the thesis leaves implicit (unit of u in the cost, frame of h,
form of the node error) made explicit. Units are in the field names.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from orbitdeck.jobs.specs.common import StrictModel
from orbitdeck.jobs.specs.propagate import LunarScenario
from orbitdeck.jobs.specs.propulsion import Propulsion

WEIGHT_MAX = 1e12
DEFAULT_MASS_KG = 1000.0   # the thesis' spacecraft (§5)
DEFAULT_ISP_S = 3000.0


def _field_error(model: str, loc: tuple, value, msg: str) -> ValidationError:
    """A validation error that points at one nested field (so the user sees which one)."""
    return ValidationError.from_exception_data(
        model, [InitErrorDetails(type=PydanticCustomError("value_error", msg), loc=loc, input=value)]
    )


class Weights(StrictModel):
    """Weights of the running cost L (thesis eq 4.30) and of the optional in-plane terms."""

    w1: float = Field(0.0, ge=0.0, le=WEIGHT_MAX, description="inclination weight on (cos i − cos i_target)² [-]")
    w2: float = Field(1.0, ge=0.0, le=WEIGHT_MAX, description="node weight on the node error (see node_error) [-]")
    w3: float = Field(
        1.0, gt=0.0, le=WEIGHT_MAX, description="control weight on |u|², u in the unit u_unit [1/(u_unit)²]"
    )
    w_a: float = Field(
        0.0, ge=0.0, le=WEIGHT_MAX, description="beyond the thesis: weight on ((a − a0)/a0)², semimajor axis [-]"
    )
    w_e: float = Field(
        0.0, ge=0.0, le=WEIGHT_MAX,
        description="beyond the thesis: weight on |e − e0|², eccentricity vector (holds e and ω) [-]",
    )


class Terminal(StrictModel):
    """Controller B's terminal conditions (thesis §4.5)."""

    target: Literal["full-state", "plane", "controllable", "coast"] = Field(
        "full-state",
        description=(
            "full-state = the thesis' x(tf) given: the uncontrolled state at tf with i and Ω replaced by the "
            "polar Sun-synchronous values; plane = only the orbit plane (i, Ω) is prescribed; controllable = only "
            "the element out-of-plane thrust can move in that window (inclination at equator crossings, node at "
            "pole crossings); coast = beyond the thesis: no thrust in the windows (u = 0), where out-of-plane thrust "
            "moves the weighted element least: the well-posed choice under a real thruster's cap (the Δv floor burns "
            "at the extreme latitudes)"
        ),
    )
    position_tol_km: float = Field(1e-5, gt=0.0, le=10.0, description="full-state: allowed |Δr(tf)| [km]")
    velocity_tol_kms: float = Field(1e-8, gt=0.0, le=1e-2, description="full-state: allowed |Δv(tf)| [km/s]")
    plane_tol_deg: float = Field(1e-7, gt=0.0, le=1.0, description="plane: allowed orbit-normal error [deg]")


class Controller(StrictModel):
    mode: Literal["node-only", "inclination-only", "combined", "scheduled", "terminal"] = Field(
        "node-only",
        description=(
            "node-only (w1 = 0, §5.1), inclination-only (w2 = 0, §5.2), combined (§5.3), scheduled (§5.4: node-only "
            "with Controller B around equator crossings and inclination-only near rotating node 0°/180°), "
            "terminal (Controller B only, arcs of arc_s)"
        ),
    )
    weights: Weights = Field(default_factory=Weights)
    u_unit: Literal["km/s^2", "m/s^2"] = Field(
        "km/s^2", description="unit of u inside the cost term w3|u|² (thesis: km/s², its state unit)"
    )
    h_frame: Literal["rotating", "inertial"] = Field(
        "rotating",
        description="h = r × v with the rotating-frame velocity (thesis eqs 4.21-4.29) or the inertial velocity",
    )
    node_error: Literal["cos", "unit-vector"] = Field(
        "cos",
        description=(
            "cos = thesis [cos Ω_R − cos β]² (no gradient at Ω_R = 0°/180°); unit-vector = |n̂ − n̂_ref|², "
            "regular at every node"
        ),
    )
    partials: Literal["full", "point-mass"] = Field(
        "full",
        description="∂f/∂x in the costate equations: full gravity gradient, or the thesis' point-mass 4.37-4.39",
    )
    solver: Literal["stm", "transition-matrix", "receding-lqr"] = Field(
        "stm",
        description=(
            "stm = Newton with the variational equations; transition-matrix = the thesis' finite-difference "
            "columns (§4.2, slow reference); receding-lqr = beyond the thesis: Riccati feedback about the "
            "uncontrolled orbit, no costate guess (Controller A modes node-only, inclination-only, combined)"
        ),
    )
    lqr_replan_s: float = Field(
        600.0, ge=10.0, le=86400.0, description="receding-lqr: re-linearize about the uncontrolled orbit this often [s]"
    )
    arc_s: float | None = Field(
        None, ge=60.0, le=864000.0,
        description="longest Controller A arc [s]; none = one arc per segment between switches (thesis)",
    )
    switch_latitude_deg: float = Field(
        10.0, gt=0.0, le=40.0, description="Controller B from this latitude before to after each crossing [deg]"
    )
    node_window_deg: float = Field(
        4.0, ge=0.0, le=40.0,
        description="scheduled: inclination-only within this angle of rotating node 0°/180° (0 = never) [deg]",
    )
    initial_correction_s: float | None = Field(
        None, gt=0.0, le=864000.0,
        description="Controller B first for this long, then the chosen mode (thesis Fig 4.1, 5.12) [s]",
    )
    terminal: Terminal = Field(default_factory=Terminal)
    target_inclination_deg: float = Field(90.0, gt=0.0, lt=180.0, description="inclination to hold [deg]")
    sun_synchronous_rate_deg_per_day: float = Field(
        0.9856, ge=-10.0, le=10.0, description="reference node rate, inertial [deg/day]"
    )
    spacecraft_mass_kg: float | None = Field(
        None, gt=0.0, le=1e6,
        description="initial mass [kg] when no propulsion block is given (it burns; the tank never runs dry); "
                    f"none = {DEFAULT_MASS_KG:g} kg",
    )
    isp_s: float | None = Field(
        None, gt=0.0, le=1e5,
        description=f"specific impulse [s] when no propulsion block is given; none = {DEFAULT_ISP_S:g} s")
    thrust_max_N: float | None = Field(
        None, gt=0.0, le=1e5,
        description="beyond the thesis: thrust cap [N] when no propulsion block is given; every arc saturates at it",
    )
    thrust_profile: Literal["continuous", "bang-bang"] = Field(
        "continuous",
        description=(
            "continuous = the thesis' quadratic cost w3|u|² (u saturates at thrust_max_N if set); bang-bang = beyond "
            "the thesis: minimum-fuel cost w3|u| with the thrust either off or at thrust_max_N, switched by "
            "|λ_v| vs w3 (smoothed by bang_bang_epsilon, continued from ε = 1); in scheduled mode only the Controller A "
            "arcs, Controller B arcs keep the quadratic law (saturated at thrust_max_N)"
        ),
    )
    bang_bang_epsilon: float = Field(
        1e-2, ge=1e-4, le=1.0, description="bang-bang: width of the on/off ramp in the switching function [-]"
    )
    warm_start: bool = Field(
        False,
        description="beyond the thesis: Controller A starts Newton from the previous A arc's λ(t0) of the same mode "
                    "(consecutive one-orbit arcs are alike) instead of the thesis' λ(t0) = 0",
    )
    max_iterations: int = Field(12, ge=1, le=100, description="Newton iterations per arc")
    residual_rel: float = Field(
        1e-6, gt=0.0, le=1e-1, description="Controller A: |λ(tf)| as control, relative to max |u| on the arc"
    )
    residual_abs_kms2: float = Field(
        1e-12, gt=0.0, le=1e-6, description="Controller A: absolute floor of that residual [km/s²]"
    )

    @model_validator(mode="after")
    def _weights_fit_mode(self):
        w = self.weights
        need = {
            "node-only": ("w2",),
            "inclination-only": ("w1",),
            "combined": ("w1", "w2"),
            "scheduled": ("w2", "w1") if self.node_window_deg > 0 else ("w2",),
            "terminal": (),
        }[self.mode]
        for name in need:
            value = getattr(w, name)
            if value <= 0.0:
                why = " (inclination-only windows are on: node_window_deg > 0)" if self.mode == "scheduled" and name == "w1" else ""
                raise _field_error(
                    "Controller", ("weights", name), value,
                    f"must be > 0 for mode {self.mode!r}{why}; allowed 0 < {name} <= {WEIGHT_MAX:g}",
                )
        if self.solver == "receding-lqr" and (self.mode in ("scheduled", "terminal")
                                              or self.initial_correction_s is not None):
            raise _field_error(
                "Controller", ("solver",), self.solver,
                f"receding-lqr solves Controller A only; with mode {self.mode!r}"
                f"{' and initial_correction_s' if self.initial_correction_s is not None else ''} use 'stm' or "
                "'transition-matrix' (allowed modes for receding-lqr: node-only, inclination-only, combined, "
                "without initial_correction_s)",
            )
        if self.thrust_profile == "bang-bang":
            if self.mode == "terminal" or self.initial_correction_s is not None or self.solver == "receding-lqr":
                raise _field_error(
                    "Controller", ("thrust_profile",), self.thrust_profile,
                    "bang-bang is solved for Controller A by shooting only (scheduled: B arcs keep the quadratic "
                    "law); allowed with mode node-only, inclination-only, combined or scheduled, solver stm or "
                    "transition-matrix, no initial_correction_s",
                )
        if self.switch_latitude_deg + self.node_window_deg > 80.0:
            raise _field_error(
                "Controller", ("switch_latitude_deg",), self.switch_latitude_deg,
                "switch_latitude_deg + node_window_deg must be <= 80 deg so Controller A arcs remain",
            )
        return self


class Requirements(StrictModel):
    """What the mission must hold, for the feasibility verdict."""

    node_error_max_deg: float = Field(
        1.0, gt=0.0, le=180.0, description="largest allowed |node − Sun-synchronous reference| [deg]")
    inclination_error_max_deg: float = Field(
        1.0, gt=0.0, le=180.0, description="largest allowed |i − target inclination| [deg]")
    duty_cycle_max: float = Field(
        1.0, gt=0.0, le=1.0, description="largest allowed fraction of time the thruster fires [-]")


class ControlSpec(LunarScenario):
    kind: Literal["control"] = "control"
    controller: Controller = Field(default_factory=Controller)
    propulsion: Propulsion | None = Field(
        None,
        description="the thruster and the masses: caps every arc at count × throttle × thrust_max_N, burns the "
                    "propellant, ends the run when the tank is empty (none: controller.spacecraft_mass_kg, isp_s, "
                    "thrust_max_N)",
    )
    requirements: Requirements = Field(default_factory=Requirements)

    def vehicle_propulsion(self):
        """The resolved propulsion: the block's, or the controller's legacy mass/Isp/cap (no tank limit)."""
        from orbitdeck.jobs.specs.propulsion import ResolvedPropulsion

        if self.propulsion is not None:
            return self.propulsion.resolved()
        c = self.controller
        return ResolvedPropulsion(
            thruster="(none)", thrust_max_N=c.thrust_max_N if c.thrust_max_N is not None else float("inf"),
            thrust_min_N=None, isp_s=c.isp_s or DEFAULT_ISP_S, wet_mass_kg=c.spacecraft_mass_kg or DEFAULT_MASS_KG,
            dry_mass_kg=0.0, propellant_kg=c.spacecraft_mass_kg or DEFAULT_MASS_KG, limit_thrust=c.thrust_max_N is not None, count=1, throttle=1.0,
        )

    @model_validator(mode="after")
    def _adaptive_integrator_only(self):
        if self.integrator.method == "gauss_jackson":
            raise _field_error(
                "ControlSpec", ("integrator", "method"), "gauss_jackson",
                "control arcs (state, costates, transition matrices) are integrated by the adaptive DOP853; "
                "gauss_jackson is for propagate jobs; allowed 'dop853' (or 'adams')",
            )
        return self

    @model_validator(mode="after")
    def _mean_rotation_only(self):
        if self.perturbations.rotation != "mean":
            raise _field_error(
                "ControlSpec", ("perturbations", "rotation"), self.perturbations.rotation,
                "control needs the uniformly rotating mean selenographic frame (the cost's ω_m(t − t0), eq 4.46); "
                "allowed 'mean'",
            )
        c = self.controller
        if c.thrust_profile == "bang-bang" and self.propulsion is None and c.thrust_max_N is None:
            raise _field_error("ControlSpec", ("controller", "thrust_max_N"), None,
                               "bang-bang needs the thrust level: a propulsion block, or 0 < controller.thrust_max_N "
                               "<= 1e5 N")
        if self.propulsion is not None:
            for name in ("spacecraft_mass_kg", "isp_s", "thrust_max_N"):
                if getattr(c, name) is not None:   # null (as a stored, defaults-filled spec has it) is fine
                    raise _field_error(
                        "ControlSpec", ("controller", name), getattr(c, name),
                        "the propulsion block sets the masses, Isp and thrust cap; leave controller."
                        f"{name} out or null (allowed: absent or null when propulsion is given)",
                    )
            if c.thrust_profile == "bang-bang" and not self.propulsion.limit_thrust:
                raise _field_error("ControlSpec", ("propulsion", "limit_thrust"), False,
                                   "bang-bang fires at the thruster's maximum; allowed limit_thrust = true")
        if c.initial_correction_s is not None and c.initial_correction_s > self.duration_days * 86400.0:
            raise _field_error(
                "ControlSpec", ("controller", "initial_correction_s"), c.initial_correction_s,
                f"longer than the run ({self.duration_days * 86400.0:g} s); allowed 0 < initial_correction_s <= "
                "duration_days * 86400",
            )
        return self
