"""The ahead-of-time compiled kernels (orbitdeck/aot.py) against the numba ones they are built from: the same
Python source compiled twice must give the same numbers bit for bit (DOP853 with events, Gauss-Jackson,
shadow fractions), a propagation job must not import numba when they are built, and a cache folder
without them must fall back to numba."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from orbitdeck import aot
from orbitdeck.aot_build import build
from orbitdeck.physics import shadow
from orbitdeck.physics.elements import elements_to_cartesian
from orbitdeck.physics.force_model import build_force_model
from orbitdeck.physics.gravity.models import model_path
from orbitdeck.propagation.event_config import EventConfig
from orbitdeck.propagation.gauss_jackson import propagate_gauss_jackson
from orbitdeck.propagation.kernel_set import lunar_kernels
from orbitdeck.propagation.propagate import propagate

JD = 2454160.50075446
DAY = 86400.0


@pytest.fixture(scope="module")
def built():
    """The module for these sources (``make setup`` builds it; built here when the sources changed since)."""
    build()
    aot.kernels.cache_clear()
    assert aot.kernels() is not None
    return aot.kernels()


@pytest.fixture
def numba_only(monkeypatch):
    monkeypatch.setenv("ORBITDECK_AOT", "0")
    aot.kernels.cache_clear()
    yield
    monkeypatch.delenv("ORBITDECK_AOT")
    aot.kernels.cache_clear()


def _case(days=0.3):
    fm = build_force_model(str(model_path("LP165P")), 8, 8, JD, days * DAY, earth=True, sun=True)
    r, v = elements_to_cartesian(1837.4, 0.0013, np.radians(89.0), np.radians(45), np.radians(45), 0.0, fm.mu)
    r, v = fm.inertial_to_rotating(0.0, r, v)
    y0 = np.concatenate([r[0], v[0]])
    events = EventConfig(latitudes_deg=[0.0, 60.0], rotating_nodes_deg=[30.0])
    return fm, y0, np.linspace(0.0, days * DAY, 97), events


def _run_both(run, numba_only_fixture_setter):
    """``run()`` with the ahead-of-time kernels, then with numba's."""
    assert lunar_kernels().ahead_of_time
    a = run()
    numba_only_fixture_setter()
    assert not lunar_kernels().ahead_of_time
    return a, run()


def _same(a, b):
    assert a.status == b.status and a.steps == b.steps and a.rhs_evaluations == b.rhs_evaluations
    assert np.array_equal(a.t, b.t) and np.array_equal(a.y, b.y)
    assert [(e["type"], e["t_s"], e["state"]) for e in a.events] == [(e["type"], e["t_s"], e["state"]) for e in b.events]
    assert len(a.events) > 10


def test_dop853_is_bit_identical_to_numba(built, monkeypatch):
    fm, y0, t_out, events = _case()

    def off():
        monkeypatch.setenv("ORBITDECK_AOT", "0")
        aot.kernels.cache_clear()

    a, b = _run_both(lambda: propagate(fm, 0.0, y0, t_out[-1], t_out, 1e-12, 1e-9, events=events), off)
    _same(a, b)
    aot.kernels.cache_clear()


def test_gauss_jackson_is_bit_identical_to_numba(built, monkeypatch):
    fm, y0, t_out, events = _case()

    def off():
        monkeypatch.setenv("ORBITDECK_AOT", "0")
        aot.kernels.cache_clear()

    a, b = _run_both(lambda: propagate_gauss_jackson(fm, 0.0, y0, t_out[-1], t_out, 30.0, events=events), off)
    _same(a, b)
    aot.kernels.cache_clear()


def test_shadow_fractions_are_identical_and_physical(built, monkeypatch):
    rng = np.random.default_rng(7)
    sun = np.tile([1.496e8, 0.0, 0.0], (400, 1))
    earth = np.tile([-3.84e5, 0.0, 0.0], (400, 1))
    r = np.column_stack([rng.uniform(-2500, 2500, 400), rng.uniform(-2500, 2500, 400), rng.uniform(-300, 300, 400)])
    a = shadow.shadow_fractions(r, earth, sun)
    monkeypatch.setenv("ORBITDECK_AOT", "0")
    aot.kernels.cache_clear()
    b = shadow.shadow_fractions(r, earth, sun)
    aot.kernels.cache_clear()
    assert np.array_equal(a, b)
    # outside the Moon: behind it (x < 0) within 1700 km of the Sun line umbra, on the day side sunlit
    outside = np.linalg.norm(r, axis=1) > 1737.4
    behind = outside & (r[:, 0] < 0) & (np.hypot(r[:, 1], r[:, 2]) < 1700.0)
    assert behind.sum() > 20 and np.all(a[behind] == 1.0)
    assert np.all(a[outside & (r[:, 0] > 0)] == 0.0)


def test_a_propagation_job_does_not_import_numba(built, tmp_path):
    code = (
        "import json, sys\n"
        "from orbitdeck.jobs.runner import run_job\n"
        "spec = {'kind': 'propagate', 'duration_days': 0.05, 'output_step_s': 600,\n"
        "        'initial': {'elements': {'a_km': 1837.4, 'e': 0.001, 'i_deg': 90, 'raan_deg': 0, 'argp_deg': 0,\n"
        "                                 'nu_deg': 0}}, 'gravity': {'model': 'LP165P', 'degree': 8, 'order': 8}}\n"
        "r = run_job(spec)\n"
        "print(json.dumps({'numba': 'numba' in sys.modules, 'status': r['status'], 'end': r['r_rotating_km'][-1]}))\n"
    )

    def run(extra_env):
        env = {**os.environ, **extra_env}
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
        return json.loads(out.stdout.strip().splitlines()[-1])

    ahead = run({})
    jit = run({"ORBITDECK_AOT": "0"})
    assert ahead == {"numba": False, "status": "succeeded", "end": jit["end"]}
    assert jit["numba"] is True
    # a cache folder without the module (sources edited since the build): numba's kernels, same numbers
    stale = run({"ORBITDECK_NUMBA_CACHE_ROOT": str(tmp_path), "NUMBA_CACHE_DIR": os.environ["NUMBA_CACHE_DIR"]})
    assert stale == jit
