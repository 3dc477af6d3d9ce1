"""The result cache key: a canonical hash of the validated spec and the code version.

Two submissions with the same spec (after defaults are filled in) and the same code produce
the same numbers, so the second is served the first one's result. The code version is the
package version plus a hash of the package's Python sources, so any code change empties
the cache without anyone having to remember to bump a number.
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from pathlib import Path

from orbitdeck import __version__

_PACKAGE_ROOT = Path(__file__).resolve().parents[1]
_SERVICE_ONLY = {"api"}  # serving code does not change numbers


@lru_cache
def code_version() -> str:
    digest = hashlib.sha256()
    for path in sorted(_PACKAGE_ROOT.rglob("*.py")):
        rel = path.relative_to(_PACKAGE_ROOT)
        if rel.parts[0] in _SERVICE_ONLY:
            continue
        digest.update(str(rel).encode())
        digest.update(path.read_bytes())
    return f"{__version__}+{digest.hexdigest()[:12]}"


def canonical_json(spec: dict) -> str:
    return json.dumps(spec, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def spec_hash(spec: dict, version: str | None = None) -> str:
    """SHA-256 of the canonical spec JSON and the code version."""
    payload = canonical_json(spec) + "\n" + (version or code_version())
    return hashlib.sha256(payload.encode()).hexdigest()
