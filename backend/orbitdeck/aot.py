"""Ahead-of-time compiled kernels: the lunar propagation (DOP853 and Gauss-Jackson with the lunar state
rhs and events) and the shadow fractions, built by ``numba.pycc`` into one extension module at set-up
(``orbitdeck warmup``, ``aot_build.py``), so that a propagation job runs without importing numba: its
import costs 0.3 s and loading its cached kernels another 0.3-0.5 s of every process (issue 13).

The module sits in the compiled-code cache folder under the hash of the compiled sources and the CPU
name, as numba's own cache does: after a source edit it is stale and not loaded (the numba kernels run,
giving the same numbers) until ``orbitdeck warmup`` builds it again. ``ORBITDECK_AOT=0`` turns it off.
"""

from __future__ import annotations

import importlib.util
import os
from functools import lru_cache
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path

from orbitdeck.numba_cache import cache_root, compiled_sources_hash, host_cpu

MODULE_NAME = "orbitdeck_kernels"
EXPORTS = ("dop853_lunar", "gauss_jackson_start_lunar", "gauss_jackson_steps_lunar", "shadow_fractions_moon_earth")


def enabled() -> bool:
    return os.environ.get("ORBITDECK_AOT", "1").strip().lower() not in ("0", "false", "no", "off")


def module_path() -> Path:
    """Where the module for these sources and this CPU is (or would be) built."""
    cpu = os.environ.get("NUMBA_CPU_NAME") or host_cpu()
    return cache_root() / f"aot-{compiled_sources_hash()}-{cpu}" / f"{MODULE_NAME}{EXTENSION_SUFFIXES[0]}"


@lru_cache(maxsize=1)
def kernels():
    """The built module, or None (not built for these sources, or turned off)."""
    if not enabled():
        return None
    path = module_path()
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location(MODULE_NAME, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    if not all(hasattr(module, name) for name in EXPORTS):
        return None
    return module
