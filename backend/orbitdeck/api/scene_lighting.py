"""The lighting view of a lunar scene (issue 16): the Moon's shadow and the Sun's direction in 3-D.

Drawn from the result (``sun_dir_rotating``, ``lighting.model``): the Moon's umbra (cone converging behind the
Moon, half-angle asin((R_sun − R_moon)/d_sun)) and penumbra (cone diverging, asin((R_sun + R_moon)/d_sun)) of the
conical model, or the cylinder of radius R_moon of the cylindrical model, along −ŝ and cut at ``length``; they
turn with the Sun through the animation. Drawn as outlines (rings and generators). The Earth's shadow (which reaches the Moon
only in a lunar eclipse) is not drawn. Numbers from ``physics.shadow`` (radii) and ``physics.constants`` (AU).
"""

from __future__ import annotations

import math

import numpy as np

from orbitdeck.physics.constants import AU_KM, MOON_RADIUS_KM
from orbitdeck.physics.shadow import SUN_RADIUS_KM

SEGMENTS = 48          # around each ring
RINGS = 4              # rings along the shadow, from the Moon's limb to the cut
GENERATORS = 12        # lines along the shadow
STEP_DEG = 0.5         # the shadow is turned when the Sun has moved this much


def shadow_cone(r0: float, r1: float, length: float) -> np.ndarray:
    """Line segments (k, 2, 3) outlining a frustum along +x, radius r0 at x = 0 to r1 at x = length: rings and
    generators. Lines, not a translucent surface (translucent volumes stall software WebGL)."""
    a = np.linspace(0.0, 2.0 * math.pi, SEGMENTS + 1)
    segs = []
    for x in np.linspace(0.0, length, RINGS):
        rr = r0 + (r1 - r0) * x / length
        ring = np.stack([np.full_like(a, x), rr * np.cos(a), rr * np.sin(a)], 1)
        segs.append(np.stack([ring[:-1], ring[1:]], 1))
    g = np.linspace(0.0, 2.0 * math.pi, GENERATORS, endpoint=False)
    start = np.stack([np.zeros_like(g), r0 * np.cos(g), r0 * np.sin(g)], 1)
    end = np.stack([np.full_like(g, length), r1 * np.cos(g), r1 * np.sin(g)], 1)
    segs.append(np.stack([start, end], 1))
    return np.concatenate(segs).astype(np.float32)


def x_to(direction: np.ndarray) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) turning +x onto the unit vector ``direction``."""
    d = direction / np.linalg.norm(direction)
    c = float(d[0])
    axis = np.array([0.0, -d[2], d[1]])         # x̂ × d
    s = float(np.linalg.norm(axis))
    if s < 1e-12:
        return (1.0, 0.0, 0.0, 0.0) if c > 0 else (0.0, 0.0, 0.0, 1.0)
    half = 0.5 * math.atan2(s, c)
    axis /= s
    return (math.cos(half), *(math.sin(half) * axis))


def add_lighting(scene, result: dict, n: int, km_per_unit: float, length: float):
    """Add the shadow volumes; return ``update(k)`` turning them to the Sun of sample k (None without a Sun)."""
    sun = result.get("sun_dir_rotating")
    if not sun or len(sun) != n:
        return None
    sun = np.asarray(sun, dtype=float)
    R = MOON_RADIUS_KM / km_per_unit
    model = (result.get("lighting") or {}).get("model", "conical")
    handles = []
    if model == "cylindrical":
        volumes = [("shadow_cylinder", R, (60, 60, 80))]
    else:
        umbra = math.asin((SUN_RADIUS_KM - MOON_RADIUS_KM) / AU_KM)
        penumbra = math.asin((SUN_RADIUS_KM + MOON_RADIUS_KM) / AU_KM)
        volumes = [("umbra", max(R - length * math.tan(umbra), 0.0), (40, 40, 60)),
                   ("penumbra", R + length * math.tan(penumbra), (150, 150, 175))]
    for name, r1, color in volumes:
        handles.append(scene.add_line_segments(f"/lighting/{name}", shadow_cone(R, r1, length), colors=color,
                                               thickness=1.2, thickness_units="screen"))
    scene.add_label("/lighting/label", f"Moon's shadow ({model})", position=tuple(-sun[0] * length * 0.9))

    shown = [None]

    def update(k: int) -> None:
        """Turn the shadow to the Sun of sample k when it has moved by more than STEP_DEG since last drawn."""
        if shown[0] is not None and float(sun[k] @ sun[shown[0]]) > math.cos(math.radians(STEP_DEG)):
            return
        shown[0] = k
        q = x_to(-sun[k])
        for h in handles:
            h.wxyz = q

    update(0)
    return update
