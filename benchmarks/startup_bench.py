"""Whole-process time of ``orbitdeck run`` (warm numba cache), medians of repeats, beside the
interpreter's own floors, and where a run's import time goes (``-X importtime``).

Cases: a 1-minute propagation (thesis Table 3.1 orbit, 25x25, Earth and Sun); the 20-day LP165P
25x25 Moon-only case with Gauss-Jackson (its default PEC corrector at 20 s) and with the default DOP853. The Orekit
figure (a fresh JVM with Orekit on the same 20-day case, 5.5 s on this machine) is the one
measured in issue 13; the ratio is printed against it.
The same cases with ORBITDECK_AOT=0 show the numba path (its import and cache loads) side by side.
Run: python benchmarks/startup_bench.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

OREKIT_20D_PROCESS_S = 5.5  # issue 13, measured on this machine
PRESET = "thesis-table-3.1-20d-25x25"
MOON_ONLY = ["--set", "perturbations.earth=false", "--set", "perturbations.sun=false"]
CASES = {
    "1-minute propagation (dop853)": ["--set", "duration_days=0.000694444444"],
    "20 d 25x25 Moon only, gauss_jackson (pec, 20 s)": MOON_ONLY + ["--set", "integrator.method=gauss_jackson"],
    "20 d 25x25 Moon only, dop853 (default)": MOON_ONLY,
}
HEAVY = ("numba", "llvmlite", "fastapi", "starlette", "uvicorn", "plotly", "viser", "dask", "distributed", "scipy.optimize",
         "scipy.integrate", "scipy.special", "pandas", "matplotlib")


def _median_wall(argv: list[str], repeats: int, env: dict | None = None) -> tuple[float, float]:
    """Median wall time and median CPU time (user + system) of the child process [s]; the CPU time is
    what the process itself spent, less sensitive than the wall to the other sessions on the machine."""
    walls, cpus = [], []
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True, env=env)
        walls.append(time.perf_counter() - t)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def _run_argv(extra: list[str], out: str) -> list[str]:
    return [sys.executable, "-m", "orbitdeck", "run", "--preset", PRESET, *extra, "--quiet", "--out", out]


def _import_breakdown(extra: list[str], out: str) -> list[tuple[float, str]]:
    """Top-level imports of a run by cumulative time (ms)."""
    proc = subprocess.run([sys.executable, "-X", "importtime", *_run_argv(extra, out)[1:]], check=True,
                          capture_output=True, text=True)
    rows = []
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cumulative, name = line.split("|")
        if name.startswith(" ") and not name.startswith("   "):  # top level only
            rows.append((int(cumulative) / 1000.0, name.strip()))
    return sorted(rows, reverse=True)


def _heavy_modules(extra: list[str], out: str) -> list[str]:
    code = ("import sys; from orbitdeck.cli import main; main(" + repr(["run", "--preset", PRESET, *extra, "--quiet",
                                                                      "--out", out]) + ");"
            f"print(sorted(m for m in sys.modules if m.startswith({HEAVY!r})))")
    proc = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return eval(proc.stdout.strip().splitlines()[-1])  # noqa: S307 - our own printed list


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    # Python's bytecode cache as a user's machine has it: PYTHONDONTWRITEBYTECODE (set in some shells and
    # containers) would compile every orbitdeck module from source in every process (20-30 ms here).
    os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    out = os.path.join(tempfile.mkdtemp(), "result.json")
    for extra in CASES.values():  # numba's cache and the bytecode of every module a case imports
        subprocess.run(_run_argv(extra, out), check=True, capture_output=True)
    from orbitdeck import aot

    built = aot.kernels() is not None
    print(f"median of {args.repeat} whole processes (warm numba cache), load average {os.getloadavg()[0]:.1f}; "
          f"ahead-of-time kernels {'built' if built else 'NOT built (run orbitdeck warmup)'}: {aot.module_path()}")
    floors = {"python -c pass": "pass", "python -c 'import numpy'": "import numpy",
              "python -c 'import numpy, pydantic'": "import numpy, pydantic",
              "the same with OPENBLAS_NUM_THREADS=1 (as orbitdeck run sets it)": "import numpy, pydantic",
              "python -c 'import numba' (imports scipy.linalg)": "import numba"}
    print(f"  {'wall s':>7} {'cpu s':>7}")
    for name, code in floors.items():
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"} if "OPENBLAS" in name else None
        wall, cpu = _median_wall([sys.executable, "-c", code], args.repeat, env)
        print(f"  {wall:7.3f} {cpu:7.3f}  {name}")
    for name, extra in CASES.items():
        wall, cpu = _median_wall(_run_argv(extra, out), args.repeat)
        ratio = f"  (Orekit's process {OREKIT_20D_PROCESS_S} s / wall = {OREKIT_20D_PROCESS_S / wall:.1f}x)" \
            if name.startswith("20 d") else ""
        print(f"  {wall:7.3f} {cpu:7.3f}  orbitdeck run, {name}{ratio}")
    jit_env = {**os.environ, "ORBITDECK_AOT": "0"}
    for name in ("1-minute propagation (dop853)", "20 d 25x25 Moon only, gauss_jackson (pec, 20 s)"):
        wall, cpu = _median_wall(_run_argv(CASES[name], out), args.repeat, jit_env)
        print(f"  {wall:7.3f} {cpu:7.3f}  the same with ORBITDECK_AOT=0 (numba's kernels): {name}")
    extra = CASES["1-minute propagation (dop853)"]
    print("heavy modules loaded by a run:", _heavy_modules(extra, out) or "none")
    print("top-level imports of the 1-minute run (cumulative ms, one process):")
    for ms, name in _import_breakdown(extra, out)[:12]:
        print(f"  {ms:8.1f} ms  {name}")


if __name__ == "__main__":
    main()
