"""Where numba keeps compiled kernels: one folder per version of the compiled sources.

numba invalidates a cached function when its own source file changes, but not when a jitted
function it calls changes (the callee's code is compiled into the caller). A cache folder keyed
by a hash of every package source that holds jitted code therefore guarantees that no run ever
loads machine code compiled from older sources. ``NUMBA_CACHE_DIR`` set by the user wins.

We also name the host CPU (``NUMBA_CPU_NAME``, the cache folder includes it) without numba's
default explicit feature list: measured on this machine's Rocket Lake, the 165x165 acceleration
takes 32 µs this way against 49 µs with numba's default cached target and 38 µs for a generic
x86-64 (benchmarks/gravity_bench.py).
"""

from __future__ import annotations

import hashlib
import os
import sys
from functools import lru_cache
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
_COMPILED_PACKAGES = ("physics", "propagation", "control", "formation")
_AOT_SOURCES = ("aot.py", "aot_build.py", "numba_cache.py")


@lru_cache(maxsize=1)
def compiled_sources_hash() -> str:
    digest = hashlib.sha256()
    paths = [p for sub in _COMPILED_PACKAGES for p in sorted((_PACKAGE / sub).rglob("*.py"))]
    for path in paths + [_PACKAGE / name for name in _AOT_SOURCES]:
        digest.update(str(path.relative_to(_PACKAGE)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    """The folder of every compiled-code cache (numba's and the ahead-of-time kernels of ``aot.py``)."""
    return Path(os.environ.get("ORBITDECK_NUMBA_CACHE_ROOT", _PACKAGE.parents[1] / ".numba-cache"))


def _cpu_identity() -> str | None:
    """A digest of this CPU's model name and feature flags (Linux), or None where /proc/cpuinfo is missing."""
    try:
        text = Path("/proc/cpuinfo").read_text(errors="replace")
    except OSError:
        return None
    first = text.split("\n\n", 1)[0]
    keep = [line for line in first.splitlines() if line.split(":")[0].strip() in ("vendor_id", "model name", "flags")]
    return hashlib.sha256("\n".join(keep).encode()).hexdigest()[:16] if keep else None


@lru_cache(maxsize=1)
def host_cpu() -> str:
    """LLVM's name of the host CPU. Asking llvmlite costs 55 ms of a process start (``-X importtime``), so the
    answer is kept in the cache folder under a digest of the CPU's model and flags (another CPU, another file)."""
    identity = _cpu_identity()
    memo = cache_root() / f"host-cpu-{identity}.txt" if identity else None
    if memo is not None and memo.is_file():
        name = memo.read_text().strip()
        if name:
            return name
    import llvmlite.binding as llvm

    name = llvm.get_host_cpu_name()
    if memo is not None:
        try:
            memo.parent.mkdir(parents=True, exist_ok=True)
            tmp = memo.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(name)
            os.replace(tmp, memo)
        except OSError:
            pass
    return name


def configure() -> str:
    """Set NUMBA_CACHE_DIR and NUMBA_CPU_NAME (before numba is imported) unless the environment does."""
    if "NUMBA_CPU_NAME" not in os.environ:
        os.environ["NUMBA_CPU_NAME"] = host_cpu()
    if "NUMBA_CACHE_DIR" not in os.environ:
        os.environ["NUMBA_CACHE_DIR"] = str(cache_root() / f"{compiled_sources_hash()}-{os.environ['NUMBA_CPU_NAME']}")
    if "numba" in sys.modules:  # imported before orbitdeck: make it re-read its environment
        from numba.core import config

        config.reload_config()
    return os.environ["NUMBA_CACHE_DIR"]


_DEFERRED: list = []


def njit_deferred(signature, **options):
    """``numba.njit(**options)`` for a kernel that is not passed as a first-class function: it is
    compiled, or loaded from the cache, at its first call instead of at import, so that a process
    loads only the kernels it uses (a propagation never loads the gravity gradient). ``signature``
    is what ``compile_deferred`` (``orbitdeck warmup``) compiles into the cache ahead of time; calls
    pass exactly these types (C-contiguous float64 arrays, int64), so they hit that cache entry."""
    import numba

    def wrap(fn):
        dispatcher = numba.njit(**options)(fn)
        _DEFERRED.append((dispatcher, signature))
        return dispatcher

    return wrap


def compile_deferred() -> int:
    """Compile (or load) every deferred kernel imported so far for its declared signature."""
    for dispatcher, signature in _DEFERRED:
        dispatcher.compile(signature)
    return len(_DEFERRED)
