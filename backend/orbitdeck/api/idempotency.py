"""Idempotency keys for POST /api/jobs: a retried or doubled request with the same
``Idempotency-Key`` header returns the job the first one created, not a second job.

Each key is one small file under ``<results_dir>/idempotency/`` (the volume every replica shares),
created with ``O_CREAT | O_EXCL`` so exactly one request of a race claims it, whichever replica it
reaches. The file holds the request body's hash and, once submitted, the job id. The same key with
a different body is refused (422), as is a key still being submitted by its first request after
``WAIT_S``. Keys older than ``TTL_S`` are forgotten.
"""

from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path

from orbitdeck.jobs.specs import SpecError

FOLDER = "idempotency"
MAX_KEY_CHARS = 200
TTL_S = 24 * 3600.0
WAIT_S = 10.0


class IdempotencyKeys:
    def __init__(self, results_root: Path | str):
        self.folder = Path(results_root) / FOLDER

    def _path(self, key: str) -> Path:
        if not key or len(key) > MAX_KEY_CHARS or not key.isprintable():
            raise SpecError.single("Idempotency-Key", key[:MAX_KEY_CHARS],
                                   f"must be 1..{MAX_KEY_CHARS} printable characters (e.g. a UUID)")
        return self.folder / hashlib.sha256(key.encode()).hexdigest()

    def claim(self, key: str, body: bytes) -> str | None:
        """None: this request owns the key (submit, then :meth:`record` or :meth:`release`).
        A job id: the key's first request created that job."""
        path = self._path(key)
        digest = hashlib.sha256(body).hexdigest()
        self.folder.mkdir(parents=True, exist_ok=True)
        try:
            if time.time() - path.stat().st_mtime > TTL_S:
                path.unlink(missing_ok=True)
        except FileNotFoundError:
            pass
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            return self._first_job(path, digest, key)
        with os.fdopen(fd, "w") as f:
            f.write(digest + "\n")
        return None

    def _first_job(self, path: Path, digest: str, key: str) -> str:
        end = time.monotonic() + WAIT_S
        while True:
            try:
                lines = path.read_text().split("\n")
            except FileNotFoundError:
                lines = []
            if lines and lines[0] and lines[0] != digest:
                raise SpecError.single("Idempotency-Key", key, "this key was used for a different request body; "
                                       "allowed: one key per job spec (send a new key for a new job)")
            if len(lines) > 1 and lines[1]:
                return lines[1]
            if time.monotonic() > end:
                raise SpecError.single("Idempotency-Key", key, "the first request with this key has not finished "
                                       "submitting; retry in a moment")
            time.sleep(0.05)

    def record(self, key: str, job_id: str) -> None:
        with open(self._path(key), "a") as f:
            f.write(job_id + "\n")

    def release(self, key: str) -> None:
        """The first request failed (refused spec, queue full): the key may be used again."""
        self._path(key).unlink(missing_ok=True)
