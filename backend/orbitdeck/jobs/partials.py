"""Partial histories of a running job, so the dashboard can draw them while the job runs.

The worker appends what it has computed to ``<results_dir>/partial/<job_id>.jsonl``: one JSON
line per phase change (``{"phase": "loading kernels", "wall": unix s}``) and one per chunk of
samples (``{"chunk": k, "t_s": [...], "elements": {...}, ...}``, the same keys and units as the
final result's histories). The results folder is the volume every replica shares, so any API
process can serve ``GET /api/jobs/{id}/partial?since=k`` whichever machine runs the job. A Dask
worker (which may not see that volume) sends the same records as worker events instead
(:class:`PartialSender`); the API process following the job appends them (:func:`append_partial`). A line
is written with one ``write`` on an append-only file; a reader ignores a last line without its
newline (still being written). The file is removed when the job's result is written.

The propagation and control loops call ``progress.partial(...)`` with raw arrays (km, km/s,
rotating frame) when the progress object has it; the job kinds wrap the progress with a
converter (:func:`converting`) that turns them into result units. Each chunk keeps at most its
share of :data:`PARTIAL_POINTS` over the whole span (per-bucket extrema kept), so a live plot
costs about what the final one does. A recorder made with ``hold_s`` keeps the raw chunks of its
first ``hold_s`` seconds unconverted and records them (in order, one chunk each) only once the job
outlasts that: a job over before anyone could watch it (the dashboard polls every 0.6 s) spends
nothing on live histories, which for a 0.1-day propagation cost as much as its integration.
"""

from __future__ import annotations

import math
import os
import re
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import orjson

from orbitdeck.jobs.results import keep_indices

PARTIAL_DIR = "partial"
PARTIAL_POINTS = 4000  # samples of a whole run's live history


def partial_path(results_root: Path | str, job_id: str) -> Path:
    if not job_id or not job_id.replace("-", "").isalnum():
        raise ValueError(f"bad job id {job_id!r}")
    return Path(results_root) / PARTIAL_DIR / f"{job_id}.jsonl"


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return np.where(np.isfinite(value), value, np.nan).tolist()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


class _PartialSink:
    """A progress callback with a ``partial`` sink: forwards progress to ``progress`` and hands
    phases and sample chunks, as records, to :meth:`_line` (a file, or a message to the API)."""

    def __init__(self, progress: Callable[[float, str], None], hold_s: float = 0.0):
        self.progress = progress
        self.hold_until = time.monotonic() + hold_s
        self.chunks = 0
        self.computing = False
        self.fraction, self.message = 0.0, ""

    def __call__(self, fraction: float, message: str = "") -> None:
        if not self.computing and fraction > 0.0:  # the kernels are loaded and the force model built
            self.computing = True
            self.phase("computing")
        self.fraction, self.message = float(fraction), str(message)[:300]
        self.progress(fraction, message)

    def _line(self, record: dict) -> None:
        raise NotImplementedError

    def holding(self) -> bool:
        """True while chunks are still held back (the first ``hold_s`` seconds of the job)."""
        return time.monotonic() < self.hold_until

    def phase(self, name: str) -> None:
        """A named phase of the run ("loading kernels", "computing", "writing result")."""
        self._line({"phase": name, "wall": time.time()})

    def partial(self, histories: dict) -> None:
        """One chunk of samples in result units (``t_s`` plus histories of the same length)."""
        if not len(histories.get("t_s", ())):
            return
        # the loops emit a chunk just before reporting its progress: the fraction recorded is the previous one
        self._line({"chunk": self.chunks, "wall": time.time(), "fraction": self.fraction, "message": self.message,
                    **_plain(histories)})
        self.chunks += 1


class PartialRecorder(_PartialSink):
    """The local worker's recorder: appends the records to the job's partial file itself."""

    def __init__(self, progress: Callable[[float, str], None], results_root: Path | str, job_id: str,
                 hold_s: float = 0.0):
        super().__init__(progress, hold_s)
        self.path = partial_path(results_root, job_id)
        try:  # a re-run of a recovered job starts afresh; no writable folder: the job runs without live histories
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_APPEND, 0o644)
        except OSError:
            self.fd = None

    def _line(self, record: dict) -> None:
        if self.fd is None:
            return
        try:
            os.write(self.fd, orjson.dumps(record, option=orjson.OPT_SERIALIZE_NUMPY) + b"\n")
        except OSError:  # disk full: the live histories stop, the job goes on
            self.close(remove=True)

    def partial(self, histories: dict) -> None:
        if self.fd is not None:
            super().partial(histories)

    def close(self, remove: bool = True) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None
        if remove:
            remove_partial(self.path.parent.parent, self.path.stem)


class PartialSender(_PartialSink):
    """A remote (Dask) worker's recorder: each record goes to ``send`` (a worker event); the API
    process that follows the job appends it with :func:`append_partial`, so the worker needs no
    access to the results volume."""

    def __init__(self, progress: Callable[[float, str], None], send: Callable[[dict], None], hold_s: float = 0.0):
        super().__init__(progress, hold_s)
        self.send = send

    def _line(self, record: dict) -> None:
        try:
            self.send(record)
        except Exception:  # a lost event loses a chunk of the live view, never the job
            pass


def append_partial(results_root: Path | str, job_id: str, record: dict, truncate: bool = False) -> None:
    """Append one record (a phase or a chunk) to the job's partial file; ``truncate`` starts it afresh."""
    path = partial_path(results_root, job_id)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        flags = os.O_WRONLY | os.O_CREAT | os.O_APPEND | (os.O_TRUNC if truncate else 0)
        fd = os.open(path, flags, 0o644)
        try:
            os.write(fd, orjson.dumps(record, option=orjson.OPT_SERIALIZE_NUMPY) + b"\n")
        finally:
            os.close(fd)
    except OSError:  # no writable folder: the job runs without live histories
        pass


def remove_partial(results_root: Path | str, job_id: str) -> None:
    try:
        partial_path(results_root, job_id).unlink(missing_ok=True)
    except (OSError, ValueError):
        pass


class _Converting:
    """Progress whose ``partial(*arrays)`` converts raw arrays with ``convert`` before recording;
    while the recorder is :meth:`~_PartialSink.holding`, the raw arrays wait unconverted."""

    def __init__(self, progress, convert: Callable[..., dict]):
        self.progress = progress
        self.convert = convert
        self.held: list[tuple] = []
        self.holding = getattr(progress, "holding", lambda: False)

    def __call__(self, fraction: float, message: str = "") -> None:
        self.progress(fraction, message)

    def partial(self, *arrays) -> None:
        if self.holding():
            self.held.append(arrays)  # the loops hand over fresh arrays they do not change afterwards
            return
        for held in self.held:
            self.progress.partial(self.convert(*held))
        self.held.clear()
        self.progress.partial(self.convert(*arrays))


def converting(progress, convert: Callable[..., dict]):
    """``progress`` with a converting ``partial`` sink, or ``progress`` itself when nothing records
    partial histories (the CLI, Dask), so the loops skip the conversion entirely."""
    if getattr(progress, "partial", None) is None:
        return progress
    return _Converting(progress, convert)


def chunk_indices(t: np.ndarray, span_s: float, columns: np.ndarray) -> np.ndarray:
    """Indices a chunk keeps: its share of PARTIAL_POINTS over ``span_s``, per-bucket extrema of ``columns`` kept."""
    share = (float(t[-1]) - float(t[0])) / span_s if span_s > 0 and len(t) > 1 else 1.0
    budget = max(2, math.ceil(PARTIAL_POINTS * share))
    return keep_indices(len(t), budget, columns)


def lunar_histories(fm, span_s: float, t: np.ndarray, y: np.ndarray) -> dict:
    """Osculating elements and periapsis altitude of rotating-frame states ``y`` (as the result has them)."""
    from orbitdeck.physics.constants import MOON_RADIUS_KM
    from orbitdeck.physics.elements import cartesian_to_elements, periapsis_altitude_km

    r_in, v_in = fm.rotating_to_inertial(t, y[:, :3], y[:, 3:6])
    a, e, i, raan, argp, nu = cartesian_to_elements(r_in, v_in, fm.mu)
    elements = {"a_km": a, "e": e, "i_deg": np.degrees(i), "raan_deg": np.degrees(raan),
                "argp_deg": np.degrees(argp), "nu_deg": np.degrees(nu)}
    out = {"t_s": np.asarray(t, dtype=float), "elements": elements,
           "periapsis_alt_km": periapsis_altitude_km(a, e, MOON_RADIUS_KM)}
    return out


def control_histories(fm, span_s: float, node0_deg: float, node_rate_deg_s: float, target_i_deg: float,
                      t: np.ndarray, y: np.ndarray, u: np.ndarray, mass_kg: np.ndarray) -> dict:
    """The control result's live histories: elements, node and inclination errors, |F| and Δv."""
    out = lunar_histories(fm, span_s, t, y)
    el = out["elements"]
    out["node_error_deg"] = (el["raan_deg"] - (node0_deg + node_rate_deg_s * t) + 180.0) % 360.0 - 180.0
    out["inclination_error_deg"] = el["i_deg"] - target_i_deg
    out["thrust_N"] = np.linalg.norm(u, axis=1) * 1000.0 * mass_kg
    out["dv_cumulative_ms"] = y[:, 12] * 1000.0
    out["mass_kg"] = np.asarray(mass_kg, dtype=float)
    return decimated(out, span_s)


def decimated(histories: dict, span_s: float) -> dict:
    """The chunk cut to its share of the live budget (every history at the same indices)."""
    t = histories["t_s"]
    flat = [(k, v) for k, v in histories.items() if isinstance(v, np.ndarray) and k != "t_s"]
    flat += [((k, k2), v2) for k, v in histories.items() if isinstance(v, dict) for k2, v2 in v.items()]
    columns = np.column_stack([np.asarray(v, dtype=float) for _, v in flat]) if flat else np.empty((len(t), 0))
    idx = chunk_indices(t, span_s, columns)
    if len(idx) == len(t):
        return histories
    out: dict = {"t_s": t[idx]}
    for key, v in flat:
        if isinstance(key, tuple):
            out.setdefault(key[0], {})[key[1]] = v[idx]
        else:
            out[key] = v[idx]
    return out


def lunar_converter(fm, span_s: float) -> Callable[[np.ndarray, np.ndarray], dict]:
    return lambda t, y: decimated(lunar_histories(fm, span_s, t, y), span_s)


def empty_partial(since: int = 0) -> dict:
    return {"next": since, "chunks": 0, "phase": None, "phases": [], "histories": None, "fraction": None, "message": None}


def read_partial(results_root: Path | str, job_id: str, since: int = 0) -> dict:
    """Chunks ``since`` onwards merged into one block of histories, with the phases so far and the
    progress the newest chunk was recorded at: ``{"next": k, "chunks": n, "phase": name, "phases":
    [{phase, wall}], "histories": {...} | None, "fraction": f, "message": text}``."""
    path = partial_path(results_root, job_id)
    try:
        data = path.read_bytes()
    except OSError:  # none yet (or no readable folder): nothing to show
        return empty_partial(since)
    lines = data.split(b"\n")[:-1]   # the last piece has no newline yet (or is empty)
    phases, chunks, total, latest = [], [], 0, None
    for line in lines:
        try:
            rec = orjson.loads(line)
        except orjson.JSONDecodeError:
            continue
        if "phase" in rec:
            phases.append(rec)
        elif "chunk" in rec:
            total, latest = rec["chunk"] + 1, rec
            if rec["chunk"] >= since:
                chunks.append(rec)
    return {"next": max(since, total), "chunks": len(chunks), "phase": phases[-1]["phase"] if phases else None,
            "phases": phases, "histories": _merge(chunks),
            "fraction": latest["fraction"] if latest else None, "message": latest["message"] if latest else None}


def _merge(chunks: list[dict]) -> dict | None:
    if not chunks:
        return None
    out: dict = {}
    for rec in chunks:
        for k, v in rec.items():
            if k in ("chunk", "wall", "fraction", "message"):
                continue
            if isinstance(v, dict):
                slot = out.setdefault(k, {})
                for k2, v2 in v.items():
                    slot.setdefault(k2, []).extend(v2)
            elif isinstance(v, list):
                out.setdefault(k, []).extend(v)
    return out


_ARC = re.compile(r"\barc (\d+)\b")


def progress_report(partial: dict, status: str, fraction: float, message: str, now: float | None = None) -> dict:
    """What the page shows as progress: the phase in words ("arc 12 of ≈ 40", the arcs' total
    estimated from the time reached), the compute time so far and an ETA from the rate since
    the computing phase began. Times in s; ``eta_s`` is None until it can be estimated."""
    now = time.time() if now is None else now
    phases = {p["phase"]: p["wall"] for p in partial.get("phases", [])}
    phase = partial.get("phase") or {"queued": "queued", "running": "starting the worker"}.get(status)
    text = phase or status
    m = _ARC.search(message or "")
    if phase == "computing" and m and fraction > 0:
        k = int(m.group(1))
        text = f"computing: arc {k} of ≈ {max(k, round(k / fraction))}"
    elif phase == "computing":
        text = f"computing: {100.0 * fraction:.0f} % of the simulated span"
    started = phases.get("computing")
    eta = None
    if phase == "computing" and started is not None and 0.02 <= fraction < 1.0:
        eta = (now - started) * (1.0 - fraction) / fraction
    return {"phase": phase, "text": text, "computing_s": None if started is None else now - started, "eta_s": eta}
