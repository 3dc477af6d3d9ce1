"""Build the ahead-of-time kernels of ``aot.py`` with ``numba.pycc``: the same Python functions the numba
path compiles just in time (the DOP853 and Gauss-Jackson bodies, the lunar state rhs, the lunar events,
the shadow fractions), here with the rhs and the event function bound statically, into one extension
module that needs only NumPy at run time. Takes about a minute; ``orbitdeck warmup`` runs it."""

from __future__ import annotations

import os
import shutil
import tempfile
import time
import warnings
from pathlib import Path

import numba as nb
from numba import types

with warnings.catch_warnings():  # "pending deprecation" since numba 0.57; numba is pinned (backend/pyproject.toml)
    warnings.simplefilter("ignore")
    from numba.pycc import CC

from orbitdeck import aot
from orbitdeck.numba_cache import host_cpu
from orbitdeck.physics import shadow_kernels
from orbitdeck.physics.dynamics import MODEL_TYPE, state_rhs
from orbitdeck.propagation import gauss_jackson_kernels as gjk
from orbitdeck.propagation import integrator as itg
from orbitdeck.propagation.events import lunar_events

f8, i8, boolean = types.float64, types.int64, types.boolean
vec, mat, ivec = types.float64[::1], types.float64[:, ::1], types.int64[::1]


def _generic(dispatcher):
    """The dispatcher's Python function compiled without its explicit signature (first-class function
    arguments), so that the rhs and events passed to it are bound at compile time."""
    options = {k: v for k, v in dispatcher.targetoptions.items() if k in ("fastmath", "nogil", "error_model")}
    return nb.njit(**options)(dispatcher.py_func)


_dop853 = _generic(itg.dop853_h)
_gj_start = _generic(gjk.gauss_jackson_start)
_gj_steps = _generic(gjk.gauss_jackson_steps)
_rhs = _generic(state_rhs)
_events = _generic(lunar_events)
_fractions = shadow_kernels.fractions_moon_earth


def _module(output_dir: str, cpu: str) -> CC:
    cc = CC(aot.MODULE_NAME)
    cc.output_dir = output_dir
    cc.target_cpu = cpu
    cc.verbose = False

    @cc.export("dop853_lunar", itg.RESULT_TYPE(MODEL_TYPE, f8, vec, f8, vec, f8, vec, f8, i8, ivec, ivec, i8, f8))
    def dop853_lunar(m, t0, y0, t_end, t_out, rtol, atol, h_max, n_events, ev_terminal, ev_direction, max_steps, h0):
        return _dop853(_rhs, _events, m, t0, y0, t_end, t_out, rtol, atol, h_max, n_events, ev_terminal,
                       ev_direction, max_steps, h0)

    @cc.export("gauss_jackson_start_lunar", types.void(MODEL_TYPE, f8, f8, mat, mat, mat, mat))
    def gauss_jackson_start_lunar(m, t0, h, nodes, acc, sums, coef):
        _gj_start(_rhs, m, t0, h, nodes, acc, sums, coef)

    @cc.export("gauss_jackson_steps_lunar", gjk.GJ_RESULT_TYPE(MODEL_TYPE, f8, f8, i8, i8, i8, f8, vec, mat, mat, vec,
                                                                i8, ivec, ivec, mat, i8))
    def gauss_jackson_steps_lunar(m, t0, h, k_begin, k_end, k_last, t_last, y, acc, sums, t_out, n_events,
                                  ev_terminal, ev_direction, coef, evaluate_corrected):
        return _gj_steps(_rhs, _events, m, t0, h, k_begin, k_end, k_last, t_last, y, acc, sums, t_out, n_events,
                         ev_terminal, ev_direction, coef, evaluate_corrected)

    @cc.export("shadow_fractions_moon_earth", types.void(mat, mat, mat, boolean, vec, vec))
    def shadow_fractions_moon_earth(r, e, s, conical, out_m, out_e):
        _fractions(r, e, s, conical, out_m, out_e)

    return cc


def build(force: bool = False) -> tuple[Path, float]:
    """Build the module for the current sources and CPU unless it exists; returns its path and the seconds spent."""
    target = aot.module_path()
    if target.is_file() and not force:
        return target, 0.0
    started = time.perf_counter()
    target.parent.mkdir(parents=True, exist_ok=True)
    work = tempfile.mkdtemp(prefix="build-", dir=target.parent)
    try:
        _module(work, os.environ.get("NUMBA_CPU_NAME") or host_cpu()).compile()
        built = Path(work) / target.name
        os.replace(built, target)  # atomic: a process never loads a half-written module
    finally:
        shutil.rmtree(work, ignore_errors=True)
    aot.kernels.cache_clear()
    return target, time.perf_counter() - started
