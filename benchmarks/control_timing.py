"""Timing of control presets for ``control_bench.py`` and ``campaign_bench.py``: median wall and CPU time over
repeats, the figures of the result, and the comparison with the same figures saved from another build
(the "before" of a change: run the benchmark with ``PYTHONPATH`` on that build's ``backend`` and ``--save``).

CPU time (``time.process_time``) is what a change of the code moves; wall time also counts the other jobs
sharing the machine's cores.
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job

ELEMENTS = ("a_km", "e", "i_deg", "raan_deg", "argp_deg", "nu_deg")


def add_arguments(ap) -> None:
    ap.add_argument("--repeat", type=int, default=3, help="runs per preset (medians)")
    ap.add_argument("--save", type=Path, help="write the figures to this JSON file")
    ap.add_argument("--compare", type=Path, help="JSON file of figures saved from another build (the 'before')")


def figures(res: dict) -> dict:
    """What a change must not move beyond the tolerances: Δv, propellant, peak thrust, errors, final elements."""
    s = res["summary"]
    out = {"status": res["status"], "arcs": s["arcs"], "iterations_mean": s["iterations_mean"],
           "dv_ms": res["dv_ms"], "propellant_kg": res["propellant_kg"], "thrust_max_N": res["thrust_max_N"],
           "node_error_max_deg": s["node_error_max_deg"], "inclination_error_max_deg": s["inclination_error_max_deg"]}
    out.update({f"final_{k}": float(res["elements"][k][-1]) for k in ELEMENTS})
    return out


def time_preset(name: str, repeat: int, days: float | None = None, progress=None) -> tuple[dict, dict]:
    """(timing record, the last run's result) of ``repeat`` runs of a preset."""
    spec = load_preset(name)
    if days is not None:
        spec["duration_days"] = days
    walls, cpus, res = [], [], None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        res = run_job(spec, progress=progress) if progress is not None else run_job(spec)
        cpus.append(time.process_time() - c0)
        walls.append(time.perf_counter() - w0)
    return {"preset": name, "days": spec["duration_days"], "wall_s": walls, "cpu_s": cpus,
            "wall_median_s": statistics.median(walls), "cpu_median_s": statistics.median(cpus),
            "figures": figures(res)}, res


def warm_up(name: str) -> None:
    """Load the compiled kernels (a short run of the preset) so the timed runs do not pay it."""
    spec = load_preset(name)
    spec["duration_days"] = 0.05
    run_job(spec)


def _key(rec: dict) -> str:
    return f"{rec['preset']}@{rec['days']:g}d"


def report(rec: dict, before: dict | None, target_s: float | None = None) -> str:
    lines = [f"{rec['preset']} ({rec['days']:g} d): wall median {rec['wall_median_s']:.2f} s, CPU median "
             f"{rec['cpu_median_s']:.2f} s over {len(rec['wall_s'])} runs"
             + (f" (target ≤ {target_s:g} s)" if target_s is not None else "")]
    f = rec["figures"]
    b = (before or {}).get(_key(rec))
    if b is None:
        lines.append(f"  Δv {f['dv_ms']:.6f} m/s, propellant {f['propellant_kg']:.6f} kg, peak {f['thrust_max_N']:.6f} N, "
                     f"{f['arcs']} arcs, {f['iterations_mean']:.4f} iterations/arc, {f['status'][:60]}")
        return "\n".join(lines)
    lines.append(f"  before: wall median {b['wall_median_s']:.2f} s, CPU median {b['cpu_median_s']:.2f} s -> "
                 f"CPU × {rec['cpu_median_s'] / b['cpu_median_s']:.3f} ({b['cpu_median_s'] / rec['cpu_median_s']:.2f}× "
                 f"faster), wall × {rec['wall_median_s'] / b['wall_median_s']:.3f}")
    bf = b["figures"]
    for k in ("dv_ms", "propellant_kg", "thrust_max_N", "node_error_max_deg", "inclination_error_max_deg",
              "iterations_mean") + tuple(f"final_{e}" for e in ELEMENTS):
        d = f[k] - bf[k]
        rel = d / bf[k] if bf[k] else float("nan")
        lines.append(f"  {k:28s} before {bf[k]:.10g}  after {f[k]:.10g}  diff {d:+.3e} (rel {rel:+.2e})")
    lines.append(f"  arcs {bf['arcs']} -> {f['arcs']}, status {bf['status'][:40]!r} -> {f['status'][:40]!r}")
    return "\n".join(lines)


def load(path: Path | None) -> dict | None:
    return json.loads(path.read_text()) if path is not None and path.exists() else None


def save(path: Path | None, records: list[dict]) -> None:
    if path is None:
        return
    old = load(path) or {}
    old.update({_key(r): r for r in records})
    path.write_text(json.dumps(old, indent=1))
