"""The cost guard: refuse specs whose work is absurd before they take a worker for hours.

The cost of a lunar run grows with the simulated span and with the gravity field's size,
whose evaluation is O(degree^2) per step, so the measure is ``duration_days x degree^2``
[day*degree^2]. Kinds without a gravity field are measured by ``duration_days`` alone
(degree taken as 1).
"""

from __future__ import annotations

from orbitdeck.jobs.specs import SpecError


def spec_cost(spec) -> float | None:
    """duration_days x max(degree, 1)^2, or None for a spec without a duration."""
    days = getattr(spec, "duration_days", None)
    if days is None:
        return None
    gravity = getattr(spec, "gravity", None)
    degree = getattr(gravity, "degree", 1) if gravity is not None else 1
    return float(days) * max(int(degree), 1) ** 2


def check_cost(spec, budget: float) -> None:
    """Raise :class:`SpecError` (loc ``duration_days``) when the spec costs more than ``budget``."""
    cost = spec_cost(spec)
    if cost is None or cost <= budget:
        return
    gravity = getattr(spec, "gravity", None)
    degree = getattr(gravity, "degree", None)
    what = f"duration_days x gravity.degree^2 = {spec.duration_days:g} x {degree}^2" if degree else f"duration_days = {spec.duration_days:g}"
    raise SpecError.single(
        "duration_days",
        spec.duration_days,
        f"cost guard: {what} = {cost:.4g} day*degree^2 exceeds the service budget; "
        f"allowed duration_days x degree^2 <= {budget:.4g} (shorten duration_days or lower gravity.degree)",
    )
