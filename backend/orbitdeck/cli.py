"""The ``orbitdeck`` command: run, presets, serve, report."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

# The command's own processes load no pydantic plugins (the project has none): looking for them reads the
# entry points of every installed distribution, 30-40 ms of each start (``-X importtime``).
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")

from orbitdeck.jobs.specs import SpecError, parse_spec  # noqa: E402
from orbitdeck.jobs.specs.common import set_path  # noqa: E402
from orbitdeck.reports import REPORTS


def _print_progress(fraction: float, message: str = "") -> None:
    if sys.stderr.isatty():
        sys.stderr.write(f"\r{100 * fraction:5.1f}% {message[:60]:<60}")
        sys.stderr.flush()


def _cmd_run(args) -> int:
    # One job in one process: OpenBLAS's thread pool (started when NumPy is imported, not yet here) does
    # nothing for the 3x3-6x6 algebra of a job and costs ≈50 ms of CPU and 20-70 ms of wall at each start.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from orbitdeck.jobs.presets import load_preset
    from orbitdeck.jobs.runner import run_job

    try:
        if args.preset:
            spec = load_preset(args.preset)
        elif args.spec:
            spec = json.loads(Path(args.spec).read_text())
        else:
            print("orbitdeck run: give SPEC.json or --preset NAME", file=sys.stderr)
            return 2
        for override in args.set or []:
            path, sep, value = override.partition("=")
            if not sep or not path:
                raise SpecError.single("--set", override, "give PATH=VALUE, e.g. duration_days=1")
            _set_path(spec, path, _set_value(value))
        model = parse_spec(spec)
    except SpecError as exc:
        print("invalid spec:", file=sys.stderr)
        for e in exc.errors:
            print(f"  {e['loc']}: {e['msg']} (got {e['value']!r})", file=sys.stderr)
        return 2
    except (KeyError, FileNotFoundError, json.JSONDecodeError) as exc:
        print(f"orbitdeck run: {exc}", file=sys.stderr)
        return 2
    result = run_job(model, progress=None if args.quiet else _print_progress)
    if not args.quiet and sys.stderr.isatty():
        sys.stderr.write("\n")
    from orbitdeck.jobs.results import dumps  # the service's encoding: orjson, NaN/inf as null (valid JSON)

    out = Path(args.out) if args.out else None
    data = dumps(result)
    if out:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(data)
        print(f"{result['status']}; wrote {out} ({len(data) / 1e6:.1f} MB, {result['stats'].get('wall_s', 0):.2f} s)")
    else:
        print(data.decode())
    return 0


def _set_value(text: str):
    """A --set value: JSON (numbers, true/false, lists, objects, "quoted strings"), else the text as a string."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _set_path(spec: dict, path: str, value) -> None:
    """``--set PATH=VALUE``: ``specs.common.set_path``, refused at the part of the path reached."""
    set_path(spec, path, value)


def _cmd_presets(args) -> int:
    from orbitdeck.jobs.presets import list_presets

    for p in list_presets():
        print(f"{p['name']:<48} {p['kind']:<10} {p.get('title', '')}")
    return 0


def _cmd_serve(args) -> int:
    import uvicorn

    uvicorn.run("orbitdeck.api.app:create_app", factory=True, host=args.host, port=args.port)
    return 0


def _cmd_report(args) -> int:
    from orbitdeck.reports import generate_report

    path = generate_report(args.name, Path(args.out_dir), quick=args.quick)
    print(f"wrote {path}")
    return 0


def _cmd_warmup(args) -> int:
    from orbitdeck.warmup import warmup

    total = 0.0
    for name, seconds in warmup().items():
        total += seconds
        print(f"{seconds:8.2f} s  {name}")
    import os

    print(f"{total:8.2f} s  total (compiled kernels cached in {os.environ.get('NUMBA_CACHE_DIR')}; the next run loads them)")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="orbitdeck", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("run", help="run a job spec (JSON file or preset)")
    p.add_argument("spec", nargs="?", help="job spec JSON file")
    p.add_argument("--preset", help="run a preset from data/presets by name")
    p.add_argument("--out", help="write the result JSON here (default: stdout)")
    p.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help="override a spec field: duration_days=1, initial.cartesian.r_km.0=1837.4 (a list item), "
                        "controller.solver=stm (a value that is not JSON is taken as a string)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("presets", help="list the ready specs in data/presets")
    p.set_defaults(func=_cmd_presets)

    p = sub.add_parser("serve", help="start the dashboard and REST API")
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8000)
    p.set_defaults(func=_cmd_serve)

    p = sub.add_parser("report", help="generate a reproduction report ("
                       + ", ".join([*REPORTS, "all"]) + ")")
    p.add_argument("name")
    p.add_argument("--out-dir", default="reports/out")
    p.add_argument("--quick", action="store_true", help="short versions of the long runs")
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser("warmup", help="compile and cache the numba kernels, and report the compile time")
    p.set_defaults(func=_cmd_warmup)

    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
