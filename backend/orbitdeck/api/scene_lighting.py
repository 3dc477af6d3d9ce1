"""The lighting view of a lunar scene (issue 16): the Moon's shadow and the Sun's direction in 3-D.

Drawn from the result (``sun_dir_rotating``, ``lighting.model``): the Moon's umbra (cone converging behind the
Moon, half-angle asin((R_sun − R_moon)/d_sun)) and penumbra (cone diverging, asin((R_sun + R_moon)/d_sun)) of the
conical model, or the cylinder of radius R_moon of the cylindrical model, along −ŝ and cut at ``length``; they
turn with the Sun through the animation. The Earth's shadow (which reaches the Moon only in a lunar eclipse) is
not drawn. Numbers from ``physics.shadow`` (radii) and ``physics.constants`` (AU).
"""

from __future__ import annotations

import math

import numpy as np

from orbitdeck.physics.constants import AU_KM, MOON_RADIUS_KM
from orbitdeck.physics.shadow import SUN_RADIUS_KM

SEGMENTS = 48


def shadow_cone(r0: float, r1: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """An open frustum along +x from radius r0 at x = 0 to r1 at x = length: (vertices, faces)."""
    a = np.linspace(0.0, 2.0 * math.pi, SEGMENTS, endpoint=False)
    ring0 = np.stack([np.zeros_like(a), r0 * np.cos(a), r0 * np.sin(a)], 1)
    ring1 = np.stack([np.full_like(a, length), r1 * np.cos(a), r1 * np.sin(a)], 1)
    k = np.arange(SEGMENTS)
    j = (k + 1) % SEGMENTS
    faces = np.concatenate([np.stack([k, j, SEGMENTS + k], 1), np.stack([j, SEGMENTS + j, SEGMENTS + k], 1)])
    return np.vstack([ring0, ring1]).astype(np.float32), faces.astype(np.uint32)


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
        v, f = shadow_cone(R, R, length)
        handles.append(scene.add_mesh_simple("/lighting/shadow_cylinder", v, f, color=(30, 30, 40), opacity=0.35,
                                             side="double", cast_shadow=False, receive_shadow=False))
    else:
        umbra = math.asin((SUN_RADIUS_KM - MOON_RADIUS_KM) / AU_KM)
        penumbra = math.asin((SUN_RADIUS_KM + MOON_RADIUS_KM) / AU_KM)
        for name, r1, color, alpha in (("umbra", R - length * math.tan(umbra), (20, 20, 30), 0.45),
                                       ("penumbra", R + length * math.tan(penumbra), (90, 90, 110), 0.15)):
            v, f = shadow_cone(R, max(r1, 0.0), length)
            handles.append(scene.add_mesh_simple(f"/lighting/{name}", v, f, color=color, opacity=alpha, side="double",
                                                 cast_shadow=False, receive_shadow=False))
    scene.add_label("/lighting/label", f"Moon's shadow ({model})", position=tuple(-sun[0] * length * 0.9))

    def update(k: int) -> None:
        q = x_to(-sun[k])
        for h in handles:
            h.wxyz = q

    update(0)
    return update
