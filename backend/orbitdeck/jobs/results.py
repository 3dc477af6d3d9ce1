"""Result files on local disk, written atomically, and fast downsampled reads for plots.

A result lives in ``<results_dir>/<key[:2]>/<key>/``:

- ``result.json``  the full result (orjson; NaN/inf become null), served as is;
- ``series.npy``   every time series as one float64 matrix (one row per sample, columns as
                   listed in ``series.json``), memory-mapped so a plot fetch reads only the
                   rows it keeps;
- ``meta.json``    the result without those series.

The files are written into a temporary folder which is renamed into place, so a reader (or
a restart) sees a complete result or none. The files and the folder are fsynced before the rename
(all at once, so the filesystem commits them together: one journal commit on ext4 rather than one
per file) and the parent folder after it. "Time series" follows the HTTP contract: every
list whose length equals ``len(t_s)``, at top level or one level down.
"""

from __future__ import annotations

import os
import re
import shutil
import threading
import time
import unicodedata
import uuid
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import orjson

_JSON_OPTS = orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS
STALE_PARTIAL_S = 86400.0


# ---- text that leaves the server -----------------------------------------------------------
_ABS_PATH = re.compile(r"(?<![\w.:/-])(?:/[\w.+@~-]+)+/([\w.+@~-]*)")
_TRACEBACK_LINE = re.compile(r'^\s*File "[^"]*", line \d+.*$', re.M)


def clean_text(text: Any, max_len: int | None = None, ascii_only: bool = False) -> str:
    """One line of plain text: every control, format, surrogate, private-use or unassigned
    character and every line or paragraph separator (``\\r``, ``\\n``, ``\\x85``, U+2028, U+2029,
    ...) becomes a space; runs of spaces collapse. ``ascii_only`` also replaces non-ASCII (CCSDS
    KVN files are ASCII)."""
    out = []
    for ch in str(text):
        cat = unicodedata.category(ch)
        if cat[0] == "C" or cat in ("Zl", "Zp") or ch.isspace():
            out.append(" ")
        elif ascii_only and ord(ch) > 126:
            out.append("?")
        else:
            out.append(ch)
    cleaned = " ".join("".join(out).split())
    return cleaned[:max_len] if max_len is not None else cleaned


def safe_filename(stem: Any, default: str = "orbitdeck") -> str:
    """A download file name: letters, digits, '.', '_' and '-' only, at most 80 characters."""
    name = re.sub(r"[^A-Za-z0-9._-]+", "_", clean_text(stem, ascii_only=True)).strip("._")[:80]
    return name or default


def public_message(text: Any, max_len: int = 2000) -> str:
    """An error message fit for users: no traceback lines, no absolute server paths (a path keeps
    only its file name), no control characters."""
    text = str(text)
    if "Traceback (most recent call last)" in text or _TRACEBACK_LINE.search(text):
        lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith((" ", "\t"))]
        lines = [ln for ln in lines if not ln.startswith("Traceback (most recent call last)")]
        text = lines[-1] if lines else ""  # the exception line only
    text = _ABS_PATH.sub(lambda m: m.group(1) or "<path>", text)
    return clean_text(text, max_len)


def dumps(obj: Any) -> bytes:
    return orjson.dumps(obj, option=_JSON_OPTS)


def series_paths(result: dict) -> Iterator[tuple[tuple[str, ...], list]]:
    """(path, list) for each list whose length equals len(t_s), top level or one level down."""
    t = result.get("t_s")
    if not isinstance(t, list):
        return
    n = len(t)
    for k, v in result.items():
        if isinstance(v, list) and len(v) == n:
            yield (k,), v
        elif isinstance(v, dict):
            for k2, v2 in v.items():
                if isinstance(v2, list) and len(v2) == n:
                    yield (k, k2), v2


def _stride_indices(n: int, count: int) -> np.ndarray:
    return np.unique(np.round(np.linspace(0.0, n - 1.0, max(2, count))).astype(np.int64))


def envelope_indices(columns, buckets: int) -> np.ndarray:
    """Per-bucket extrema: in each of ``buckets`` equal runs of rows, the rows holding the smallest
    and the largest value of every column (NaN ignored). ``columns`` may be a memory map: it is
    read one bucket at a time."""
    n = columns.shape[0]
    edges = np.linspace(0, n, buckets + 1).round().astype(np.int64)
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        if b <= a:
            continue
        block = np.asarray(columns[a:b], dtype=np.float64).reshape(b - a, -1)
        finite = np.isfinite(block)
        out.append(a + np.argmin(np.where(finite, block, np.inf), axis=0))
        out.append(a + np.argmax(np.where(finite, block, -np.inf), axis=0))
    return np.unique(np.concatenate(out)) if out else np.empty(0, dtype=np.int64)


def keep_indices(n: int, max_points: int, columns=None) -> np.ndarray:
    """``max_points`` sample indices (first and last kept); all of them if n <= max_points.

    Without ``columns``: evenly spread. With ``columns`` (the series, one row per sample): half the
    budget evenly spread, the other half the per-bucket minimum and maximum of every column
    (:func:`envelope_indices`), so a long history keeps its peaks (the largest |z| of a year-long
    formation, a thrust spike between samples) instead of whatever a stride happens to hit."""
    if n <= max_points:
        return np.arange(n)
    width = 0 if columns is None else int(np.prod(columns.shape[1:]))
    if width == 0 or max_points < 8:
        return _stride_indices(n, max_points)
    extrema_budget = max_points // 2
    buckets = extrema_budget // (2 * width)
    if buckets < 1:  # more columns than the budget can give two rows each: the global extrema of the first ones
        extrema = envelope_indices(columns, 1)[:extrema_budget]
    else:
        extrema = envelope_indices(columns, buckets)
    # evenly spread rows for the rest of the budget, topped up where they coincide with an extremum
    count = max_points - len(extrema)
    idx = np.union1d(_stride_indices(n, count), extrema)
    while len(idx) < max_points and count < n:
        count += max_points - len(idx)
        idx = np.union1d(_stride_indices(n, count), extrema)
    if len(idx) > max_points:  # one top-up too many: drop evenly spread rows, never an end or an extremum
        spare = np.setdiff1d(idx, np.union1d(extrema, [0, n - 1]))
        idx = np.setdiff1d(idx, spare[np.round(np.linspace(0, len(spare) - 1, len(idx) - max_points)).astype(np.int64)])
    return idx


def downsample(result: dict, max_points: int) -> dict:
    """Downsample an in-memory result the same way the file reader does (used for Dask results and tests)."""
    t = result.get("t_s")
    if not isinstance(t, list):
        return result
    numeric = []
    for _path, values in series_paths(result):
        try:
            arr = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError):
            continue
        if arr.ndim:
            numeric.append(arr.reshape(arr.shape[0], -1))
    columns = np.hstack(numeric) if numeric else None
    idx = keep_indices(len(t), max_points, columns).tolist()
    out = dict(result)
    for path, values in list(series_paths(result)):
        picked = [values[i] for i in idx]
        if len(path) == 1:
            out[path[0]] = picked
        else:
            out[path[0]] = dict(out[path[0]]) if out[path[0]] is result[path[0]] else out[path[0]]
            out[path[0]][path[1]] = picked
    return out


_SYNC_POOL: ThreadPoolExecutor | None = None
_SYNC_POOL_LOCK = threading.Lock()


def fsync_together(fds: list[int]) -> None:
    """fsync every descriptor, concurrently: the filesystem folds the concurrent requests into one
    journal commit (ext4, XFS), where one after the other each waits for its own (≈4 ms each here)."""
    global _SYNC_POOL
    if len(fds) <= 1:
        for fd in fds:
            os.fsync(fd)
        return
    with _SYNC_POOL_LOCK:
        if _SYNC_POOL is None:
            _SYNC_POOL = ThreadPoolExecutor(max_workers=8, thread_name_prefix="orbitdeck-fsync")
    for future in [_SYNC_POOL.submit(os.fsync, fd) for fd in fds]:
        future.result()  # an fsync error (disk full, I/O error) fails the write


def _write_file(path: Path, data: bytes) -> int:
    """Write ``data`` to a new file and return its open descriptor (for :func:`fsync_together`)."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
    except BaseException:
        os.close(fd)
        raise
    return fd


class ResultFiles:
    def __init__(self, root: Path | str):
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)

    def remove_partial_writes(self, still_writing: Callable[[str, float], bool] | None = None) -> int:
        """Delete temporary folders left by writers killed mid-write (call before workers start).
        ``still_writing(key, age_s)`` keeps those a live writer may still own (other API replicas
        share the results volume)."""
        count = 0
        for tmp in self.root.glob("*/.*.tmp-*"):
            try:
                age_s = time.time() - tmp.stat().st_mtime
            except FileNotFoundError:
                continue
            if still_writing is not None and still_writing(tmp.name[1:].split(".tmp-")[0], age_s):
                continue
            shutil.rmtree(tmp, ignore_errors=True)
            count += 1
        # live histories (jobs/partials.py) of workers that died: untouched for a day (a running job appends
        # every few seconds, so another replica's running job is never caught)
        now = time.time()
        for stale in self.root.glob("partial/*.jsonl"):
            try:
                if now - stale.stat().st_mtime > STALE_PARTIAL_S:
                    stale.unlink()
                    count += 1
            except OSError:
                pass
        return count

    def folder(self, key: str) -> Path:
        if not key or not key.isalnum():
            raise ValueError(f"bad result key {key!r}")
        return self.root / key[:2] / key

    def exists(self, key: str) -> bool:
        return (self.folder(key) / "result.json").is_file()

    def write(self, key: str, result: dict) -> Path:
        """Write the four files into a temporary folder, fsync them and the folder together, and
        rename it into place (then fsync the parent folder, so the rename is on disk too)."""
        final = self.folder(key)
        final.parent.mkdir(parents=True, exist_ok=True)
        tmp = final.parent / f".{key}.tmp-{uuid.uuid4().hex[:8]}"
        tmp.mkdir()
        fds: list[int] = []
        try:
            meta = dict(result)
            columns: list[dict] = []
            blocks: list[np.ndarray] = []
            for path, values in series_paths(result):
                try:
                    arr = np.asarray(values, dtype=np.float64)
                except (TypeError, ValueError):
                    continue  # not numeric (or ragged): stays in meta.json
                if arr.ndim == 0:
                    continue
                flat = arr.reshape(arr.shape[0], -1)
                columns.append({"path": list(path), "shape": list(arr.shape[1:]), "start": sum(b.shape[1] for b in blocks)})
                blocks.append(flat)
                if len(path) == 1:
                    meta.pop(path[0], None)
                else:
                    meta[path[0]] = {k: v for k, v in meta[path[0]].items() if k != path[1]}
            n = len(result.get("t_s") or [])
            matrix = np.hstack(blocks) if blocks else np.zeros((n, 0))
            with open(tmp / "series.npy", "wb") as f:
                np.save(f, np.ascontiguousarray(matrix))
                fds.append(os.dup(f.fileno()))  # flushed by the close; synced with the others
            fds.append(_write_file(tmp / "series.json", dumps({"n": n, "columns": columns})))
            fds.append(_write_file(tmp / "meta.json", dumps(meta)))
            fds.append(_write_file(tmp / "result.json", dumps(result)))
            fds.append(os.open(tmp, os.O_RDONLY))  # the folder's entries for the four files
            fsync_together(fds)
            if final.exists():  # a re-run of an interrupted job: replace, never duplicate
                shutil.rmtree(final)
            os.rename(tmp, final)
            dir_fd = os.open(final.parent, os.O_RDONLY)
            try:
                os.fsync(dir_fd)
            finally:
                os.close(dir_fd)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        finally:
            for fd in fds:
                os.close(fd)
        return final

    def full_path(self, key: str) -> Path:
        return self.folder(key) / "result.json"

    def load(self, key: str) -> dict:
        return orjson.loads(self.full_path(key).read_bytes())

    def sample_count(self, key: str) -> int:
        """Samples of the result's time series (from the small ``series.json``)."""
        try:
            return int(orjson.loads((self.folder(key) / "series.json").read_bytes())["n"])
        except FileNotFoundError:
            raise
        except (OSError, ValueError, KeyError, TypeError):
            return 0

    def downsampled_json(self, key: str, max_points: int) -> bytes:
        """The result with every time series cut to ``max_points`` samples, as JSON bytes."""
        folder = self.folder(key)
        meta = orjson.loads((folder / "meta.json").read_bytes())
        layout = orjson.loads((folder / "series.json").read_bytes())
        matrix = np.load(folder / "series.npy", mmap_mode="r")
        idx = self._kept_rows(folder, layout["n"], max_points, matrix)
        rows = np.asarray(matrix[idx]) if matrix.shape[1] else matrix
        for col in layout["columns"]:
            width = int(np.prod(col["shape"])) if col["shape"] else 1
            block = np.ascontiguousarray(rows[:, col["start"] : col["start"] + width]).reshape([len(idx)] + col["shape"])
            path = col["path"]
            if len(path) == 1:
                meta[path[0]] = block
            else:
                meta.setdefault(path[0], {})[path[1]] = block
        # lists left in meta (non-numeric series) follow the same indices
        n = layout["n"]
        for k, v in list(meta.items()):
            if isinstance(v, list) and len(v) == n and n > len(idx):
                meta[k] = [v[i] for i in idx]
            elif isinstance(v, dict):
                for k2, v2 in list(v.items()):
                    if isinstance(v2, list) and len(v2) == n and n > len(idx):
                        v[k2] = [v2[i] for i in idx]
        return dumps(meta)

    @staticmethod
    def _kept_rows(folder: Path, n: int, max_points: int, matrix) -> np.ndarray:
        """keep_indices with the series' extrema, computed once per (result, max_points) and kept
        next to the result (the envelope reads every row; a plot fetch then reads only the kept ones)."""
        if n <= max_points:
            return np.arange(n)
        cache = folder / f"kept-{max_points}.npy"
        try:
            return np.load(cache)
        except (FileNotFoundError, ValueError, OSError):
            pass
        idx = keep_indices(n, max_points, matrix if matrix.shape[1] else None)
        tmp = folder / f".kept-{max_points}.{uuid.uuid4().hex[:8]}.npy"
        try:
            np.save(tmp, idx)
            os.replace(tmp, cache)
        except OSError:  # a read-only results folder: computed again next time
            tmp.unlink(missing_ok=True)
        return idx

    def cached_file(self, key: str, name: str) -> Path:
        """Path for a derived file kept next to the result (e.g. the viser scene)."""
        return self.folder(key) / name
