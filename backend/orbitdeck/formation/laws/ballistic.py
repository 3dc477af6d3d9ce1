"""Ballistic formations (paper §2): the bounded 2:1 ellipse (no-drift ydot0 = -2 n x0) and the
projected circular orbit. Zero thrust; the closed form is eq 2a-c."""

from __future__ import annotations

import math

from orbitdeck.formation.cw import ballistic_segment, pco_initial_state
from orbitdeck.formation.motion import Trajectory


def design_ballistic(n: float, r0, v0, duration_s: float, label: str = "ballistic") -> Trajectory:
    return Trajectory([ballistic_segment(0.0, duration_s, r0, v0, n, label)], n)


def design_pco(n: float, radius_m: float, phase_deg: float, duration_s: float) -> Trajectory:
    r0, v0 = pco_initial_state(radius_m, math.radians(phase_deg), n)
    return design_ballistic(n, r0, v0, duration_s, label="pco")
