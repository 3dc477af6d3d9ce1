"""Design-space presets: ``data/presets/design-space/NAME.json``, trade maps and inverse designs.

A file is a request (``"kind": "trade"`` or ``"design"``) whose ``base`` may be given as a job preset
(``base_preset``) with ``base_overrides`` ({dotted path: value}), so the thesis orbit and its controller
are written once, in the job presets.
"""

from __future__ import annotations

import json

from orbitdeck.execution.sweeps import set_path
from orbitdeck.jobs.presets import META_KEYS, load_preset
from orbitdeck.paths import presets_dir


def study_presets_dir():
    return presets_dir() / "design-space"


def load_study_preset(name: str) -> dict:
    """A design-space preset (``data/presets/design-space/NAME.json``) as a request: its ``base_preset``
    (a job preset) with ``base_overrides`` ({dotted path: value}) becomes ``base``; metadata dropped."""
    path = study_presets_dir() / f"{name}.json"
    if not path.is_file():
        raise KeyError(f"no design-space preset named {name!r}")
    data = json.loads(path.read_text())
    out = {k: v for k, v in data.items() if k not in META_KEYS and k not in ("base_preset", "base_overrides")}
    if "base_preset" in data:
        base = load_preset(data["base_preset"])
        for dotted, value in (data.get("base_overrides") or {}).items():
            set_path(base, dotted, value)
        out["base"] = base
    return out


def list_study_presets() -> list[dict]:
    out = []
    for p in sorted(study_presets_dir().glob("*.json")):
        d = json.loads(p.read_text())
        out.append({"name": p.stem, "kind": d.get("kind"), "map": d.get("map"), "title": d.get("title", ""),
                    "source": d.get("source", ""), "notes": d.get("notes", ""), "request": load_study_preset(p.stem)})
    return out
