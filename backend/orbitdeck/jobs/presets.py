"""Ready job specs for the seeds' cases: ``data/presets/NAME.json``.

A preset file is a job spec plus optional descriptive keys ``title`` and ``source``
(the seed's table or figure), which are stripped before validation. ``data/preset_run_times.json``
holds each preset's measured compute time (``benchmarks/preset_run_times.py --write``),
served as ``expected_run_s`` with the machine it was measured on.
"""

from __future__ import annotations

import json

from orbitdeck.paths import data_dir, presets_dir

META_KEYS = ("title", "source", "notes")


def _read(name: str) -> dict:
    path = presets_dir() / f"{name}.json"
    if not path.is_file():
        raise KeyError(f"no preset named {name!r}; see `orbitdeck presets`")
    return json.loads(path.read_text())


def load_preset(name: str) -> dict:
    """The preset's job spec (metadata removed), ready for ``parse_spec``."""
    data = _read(name)
    return {k: v for k, v in data.items() if k not in META_KEYS}


def run_times_path():
    return data_dir() / "preset_run_times.json"


def _run_times() -> tuple[dict, str]:
    try:
        record = json.loads(run_times_path().read_text())
    except (OSError, ValueError):
        return {}, ""
    measured = f"measured on {record.get('measured_on', '?')}, {record.get('date', '?')}"
    return record.get("seconds", {}), measured


def list_presets() -> list[dict]:
    out = []
    seconds, measured = _run_times()
    for path in sorted(presets_dir().glob("*.json")):
        data = json.loads(path.read_text())
        out.append(
            {
                "name": path.stem,
                "kind": data.get("kind"),
                "title": data.get("title", ""),
                "source": data.get("source", ""),
                "spec": {k: v for k, v in data.items() if k not in META_KEYS},
                "expected_run_s": seconds.get(path.stem),
                "run_time_note": measured if path.stem in seconds else "",
            }
        )
    return out
