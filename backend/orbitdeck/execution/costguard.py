"""The cost guard: refuse specs whose work is absurd before they take a worker for hours.

Every kind is priced in one unit, the cost of propagating one day in a degree-1 field
[day*degree^2] (about 0.3 ms of a worker on the reference machine):

- ``propagate``: ``duration_days x max(degree, 1)^2``; the gravity field's evaluation is
  O(degree^2) per step.
- ``control``: the same times ``CONTROL_FACTOR`` = 10: each arc is solved by shooting on the
  state and costates (several propagations of a 12-component system with the gravity gradient
  per arc), measured at roughly ten propagations' worth.
- ``formation``: ``FORMATION_PRICE_PER_ORBIT`` = 30 per target orbit simulated (60 with the
  nonlinear two-body check): a year of sun-tracking (366 orbits, 8,767 samples, cw check) takes
  ~3 s, i.e. ~10 ms or ~30 units per orbit.
- anything else with a ``duration_days``: that, in days (degree taken as 1).

With the default budget of 10^6: 1,600 days of a 25x25 propagation, 160 days of control at
25x25, ~33,000 formation orbits (every preset fits).
"""

from __future__ import annotations

import math

from orbitdeck.jobs.specs import SpecError

CONTROL_FACTOR = 10.0
FORMATION_PRICE_PER_ORBIT = 30.0
NONLINEAR_CHECK_FACTOR = 2.0


def _formation_orbits(spec) -> float | None:
    try:
        span = float(spec.span_s())
        period = 2.0 * math.pi / float(spec.target.mean_motion())
    except Exception:  # a formation spec without those helpers: not priced by orbits
        return None
    return span / period


def spec_cost(spec) -> float | None:
    """The spec's price [day*degree^2], or None for a spec without a duration."""
    kind = getattr(spec, "kind", None)
    if kind == "formation":
        orbits = _formation_orbits(spec)
        if orbits is None:
            return None
        factor = NONLINEAR_CHECK_FACTOR if getattr(spec, "verify", "cw") == "nonlinear" else 1.0
        return orbits * FORMATION_PRICE_PER_ORBIT * factor
    days = getattr(spec, "duration_days", None)
    if days is None:
        return None
    gravity = getattr(spec, "gravity", None)
    degree = getattr(gravity, "degree", 1) if gravity is not None else 1
    cost = float(days) * max(int(degree), 1) ** 2
    return cost * CONTROL_FACTOR if kind == "control" else cost


def check_cost(spec, budget: float) -> None:
    """Raise :class:`SpecError` naming the duration field when the spec costs more than ``budget``."""
    cost = spec_cost(spec)
    if cost is None or cost <= budget:
        return
    kind = getattr(spec, "kind", None)
    if kind == "formation":
        orbits = _formation_orbits(spec)
        loc = "duration_s" if getattr(spec, "duration_s", None) is not None else "duration_orbits"
        value = getattr(spec, loc, None)
        factor = NONLINEAR_CHECK_FACTOR if getattr(spec, "verify", "cw") == "nonlinear" else 1.0
        max_orbits = budget / (FORMATION_PRICE_PER_ORBIT * factor)
        raise SpecError.single(
            loc,
            value,
            f"cost guard: {orbits:,.0f} target orbits x {FORMATION_PRICE_PER_ORBIT * factor:g} per orbit "
            f"(verify = {getattr(spec, 'verify', 'cw')!r}) = {cost:.4g} exceeds the service budget of {budget:.4g}; "
            f"allowed at most {max_orbits:,.0f} orbits (shorten the span, or verify = 'cw')",
        )
    gravity = getattr(spec, "gravity", None)
    degree = getattr(gravity, "degree", None)
    if degree:
        what = f"duration_days x gravity.degree^2 = {spec.duration_days:g} x {degree}^2"
    else:
        what = f"duration_days = {spec.duration_days:g}"
    if kind == "control":
        what = f"{what} x {CONTROL_FACTOR:g} (control: shooting on state and costates)"
        allowed = f"allowed duration_days x degree^2 x {CONTROL_FACTOR:g} <= {budget:.4g}"
    else:
        allowed = f"allowed duration_days x degree^2 <= {budget:.4g}"
    raise SpecError.single(
        "duration_days",
        spec.duration_days,
        f"cost guard: {what} = {cost:.4g} day*degree^2 exceeds the service budget; "
        f"{allowed} (shorten duration_days or lower gravity.degree)",
    )
