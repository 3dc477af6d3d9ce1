"""The lighting view (orbitdeck.api.scene_lighting): the Moon's shadow volumes point away from the Sun."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orbitdeck.api import scenes
from orbitdeck.api.scene_lighting import STEP_DEG, x_to
from orbitdeck.physics.constants import AU_KM, MOON_RADIUS_KM
from orbitdeck.physics.shadow import SUN_RADIUS_KM
from tests.dashboard.test_scenes import lunar_result
from tests.dashboard.viser_file import created, decode, updates


def _rotate(q, v):
    w, x, y, z = q
    u = np.array([x, y, z])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


@pytest.mark.parametrize("d", [[1, 0, 0], [-1, 0, 0], [0, 0.6, 0.8], [0.3, -0.5, 0.81]])
def test_quaternion_turns_x_onto_the_direction(d):
    d = np.asarray(d, float) / np.linalg.norm(d)
    assert np.allclose(_rotate(x_to(d), np.array([1.0, 0, 0])), d, atol=1e-12)


def test_umbra_and_penumbra_follow_the_sun():
    result = lunar_result(n=801, thrust=False)
    payload = decode(scenes.scene_recording(result))
    R = MOON_RADIUS_KM / scenes.KM_PER_UNIT
    umbra = created(payload, "/lighting/umbra")["props"]["points"].reshape(-1, 2, 3)
    pen = created(payload, "/lighting/penumbra")["props"]["points"].reshape(-1, 2, 3)
    gen_u, gen_p = umbra[-12:], pen[-12:]                 # the generators: limb → cut
    length = gen_u[0, 1, 0]
    assert np.allclose(np.hypot(gen_u[:, 0, 1], gen_u[:, 0, 2]), R, rtol=1e-6)     # both start at the Moon's limb
    assert np.allclose(np.hypot(gen_p[:, 0, 1], gen_p[:, 0, 2]), R, rtol=1e-6) and np.allclose(gen_p[:, 1, 0], length)
    # the umbra converges, the penumbra diverges, at the angular radii seen from 1 AU
    assert np.hypot(gen_u[0, 1, 1], gen_u[0, 1, 2]) == pytest.approx(R - length * math.tan(math.asin((SUN_RADIUS_KM - MOON_RADIUS_KM) / AU_KM)), rel=1e-5)
    assert np.hypot(gen_p[0, 1, 1], gen_p[0, 1, 2]) == pytest.approx(R + length * math.tan(math.asin((SUN_RADIUS_KM + MOON_RADIUS_KM) / AU_KM)), rel=1e-5)
    sun = np.asarray(result["sun_dir_rotating"])
    turns = [m for _, m in updates(payload, "/lighting/umbra", "SetOrientationMessage")]
    assert np.allclose(_rotate(turns[0]["wxyz"], np.array([1.0, 0, 0])), -sun[0], atol=1e-6)   # away from the Sun
    # turned as the Sun moves (≈ 9.9° over the 2 days here), each time it has moved STEP_DEG
    swept = math.degrees(math.acos(sun[0] @ sun[-1]))
    assert len(turns) == pytest.approx(swept / STEP_DEG, abs=2)
    last = _rotate(turns[-1]["wxyz"], np.array([1.0, 0, 0]))
    assert math.degrees(math.acos(min(1.0, -last @ sun[-1]))) <= STEP_DEG
