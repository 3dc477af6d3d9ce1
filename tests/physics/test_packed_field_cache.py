"""The packed gravity field kept on disk between processes (physics/force_model.py) is the array packing computes,
and a damaged file is packed anew rather than read."""

import numpy as np

from orbitdeck.physics import force_model
from orbitdeck.physics.gravity.models import model_path
from orbitdeck.physics.gravity.packing import GravityKernel
from orbitdeck.physics.gravity.readers import load_field

LP = str(model_path("LP165P"))


def test_kept_array_is_the_packed_one(tmp_path, monkeypatch):
    monkeypatch.setenv("ORBITDECK_NUMBA_CACHE_ROOT", str(tmp_path))
    force_model.packed_gravity_kernel.cache_clear()
    first = force_model.packed_gravity_kernel(LP, 12, 9)
    kept = force_model._packed_cache_file(LP, 12, 9)
    assert kept.is_file() and kept.is_relative_to(tmp_path)
    force_model.packed_gravity_kernel.cache_clear()
    again = force_model.packed_gravity_kernel(LP, 12, 9)
    fresh = GravityKernel(load_field(LP, 12), 12, 9)
    assert np.array_equal(again.grav, fresh.grav) and np.array_equal(first.grav, fresh.grav)
    r = np.array([1200.0, -900.0, 1100.0])
    assert np.array_equal(again.acceleration(r), fresh.acceleration(r))
    kept.write_bytes(b"not an array")  # damaged (or half-written by a foreign tool)
    force_model.packed_gravity_kernel.cache_clear()
    assert np.array_equal(force_model.packed_gravity_kernel(LP, 12, 9).grav, fresh.grav)
    force_model.packed_gravity_kernel.cache_clear()
