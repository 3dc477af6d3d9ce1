"""Named gravity models shipped under ``data/gravity`` and user files placed there."""

from __future__ import annotations

from pathlib import Path

from orbitdeck.paths import gravity_dir

NAMED_MODELS = {"LP165P": "jgl165p1.sha"}


def model_path(model: str) -> Path:
    """Path of a named model (``LP165P``) or of a file name under ``data/gravity``."""
    name = NAMED_MODELS.get(model, model)
    path = gravity_dir() / name
    if Path(name).name != name or not path.is_file():
        raise FileNotFoundError(model)
    return path


def available_models() -> list[str]:
    files = sorted(p.name for p in gravity_dir().glob("*") if p.suffix.lower() in (".sha", ".gfc", ".cof"))
    named = [k for k, v in NAMED_MODELS.items() if v in files]
    return named + [f for f in files if f not in NAMED_MODELS.values()]
