"""Ready job specs for the seeds' cases: ``data/presets/NAME.json``.

A preset file is a job spec plus optional descriptive keys ``title`` and ``source``
(the seed's table or figure), which are stripped before validation.
"""

from __future__ import annotations

import json

from orbitdeck.paths import presets_dir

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


def list_presets() -> list[dict]:
    out = []
    for path in sorted(presets_dir().glob("*.json")):
        data = json.loads(path.read_text())
        out.append(
            {
                "name": path.stem,
                "kind": data.get("kind"),
                "title": data.get("title", ""),
                "source": data.get("source", ""),
                "spec": {k: v for k, v in data.items() if k not in META_KEYS},
            }
        )
    return out
