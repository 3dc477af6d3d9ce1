"""Exports of a result: CCSDS OEM 2.0 (KVN), CSV, JSON, and the spec to re-run.

OEM (CCSDS 502.0-B-2, Orbit Ephemeris Message, keyword = value notation): one segment, km and
km/s, epochs in TDB = the spec's UTC epoch converted to TDB (``physics.timescales``) plus
``t_s``. Lunar jobs: ``CENTER_NAME = MOON``; the default ``inertial`` frame is the
selenographic axes frozen at the epoch (thesis App. B), written as ``MOON_ME`` (mean
rotation) or ``MOON_PA`` (DE421 librations) with ``REF_FRAME_EPOCH`` = the start epoch;
``rotating`` gives the same body-fixed frame without a frozen epoch. Formation jobs: the
chaser about the target's central body (``CENTER_NAME = EARTH`` or ``MOON``): the CW state
(x radial, y along-track, z orbit normal; paper Fig 1) plus the target's circular orbit,
in axes where that orbit is equatorial and the target is on +X at t = 0, written as
``ICRF`` and said so in comments (the paper fixes no inertial orientation).
"""

from __future__ import annotations

import csv
import io
import json
import math
from datetime import datetime, timedelta, timezone
from typing import Any

import numpy as np

from orbitdeck.jobs.results import series_paths
from orbitdeck.physics.timescales import utc_iso_to_jd_tdb

EXPORT_FORMATS = ("oem", "csv", "json", "spec")
MEDIA_TYPES = {"oem": "text/plain", "csv": "text/csv", "json": "application/json", "spec": "application/json"}
J2000 = datetime(2000, 1, 1, 12, 0, 0)
JD_J2000 = 2451545.0


class ExportError(ValueError):
    """The result cannot be written in the asked format (e.g. no trajectory)."""


def _tdb_calendar(jd_tdb: float) -> datetime:
    return J2000 + timedelta(days=jd_tdb - JD_J2000)


def _fmt_epoch(dt: datetime) -> str:
    return dt.strftime("%Y-%m-%dT%H:%M:%S.%f")


def start_epoch_tdb(spec: dict) -> tuple[float, str]:
    """(JD TDB of t = 0, how it was obtained)."""
    epoch = spec.get("epoch")
    if epoch:
        return utc_iso_to_jd_tdb(epoch), f"t = 0 at the spec epoch {epoch} (UTC), converted to TDB"
    return JD_J2000, "the spec has no epoch: t = 0 is placed at J2000 (2000-01-01T12:00:00 TDB)"


def epochs_tdb(spec: dict, t_s) -> list[str]:
    jd0, _ = start_epoch_tdb(spec)
    base = _tdb_calendar(jd0)
    return [_fmt_epoch(base + timedelta(seconds=float(t))) for t in t_s]


def _lunar_states(result: dict, frame: str):
    spec = result.get("spec", {})
    rotation = (spec.get("perturbations") or {}).get("rotation", "mean")
    ref_frame = "MOON_PA" if rotation == "true" else "MOON_ME"
    if frame == "rotating":
        r, v = result.get("r_rotating_km"), result.get("v_rotating_kms")
        comments = [
            f"Body-fixed selenographic frame ({'DE421 principal axes' if rotation == 'true' else 'mean rotation, thesis eq 3.14'})."
        ]
        extra = {}
    else:
        r, v = result.get("r_inertial_km"), result.get("v_inertial_kms")
        comments = [
            "OrbitDeck inertial frame: the selenographic axes frozen at REF_FRAME_EPOCH (thesis App. B),",
            f"rotation model {rotation!r}.",
        ]
        extra = {"REF_FRAME_EPOCH": None}  # filled with the start epoch
    if r is None or v is None:
        raise ExportError(f"this result has no {frame} trajectory (r/v arrays)")
    return np.asarray(r, float), np.asarray(v, float), "MOON", ref_frame, comments, extra


def _formation_states(result: dict):
    from orbitdeck.formation.bodies import BODIES, mean_motion

    spec = result.get("spec", {})
    target = spec.get("target") or {}
    body = BODIES[target.get("central_body", "earth")]
    if target.get("altitude_km") is not None:
        radius_km = body.radius_km + target["altitude_km"]
    else:
        radius_km = target.get("orbit_radius_km") or body.default_orbit_radius_km
    mu = target.get("mu_km3_s2") or body.mu_km3_s2
    n = mean_motion(mu * 1e9, radius_km * 1e3)
    t = np.asarray(result["t_s"], float)
    rel_r = np.asarray(result["r_rel_m"], float) / 1000.0
    rel_v = np.asarray(result["v_rel_ms"], float) / 1000.0
    theta = n * t
    c, s = np.cos(theta), np.sin(theta)
    # position and velocity in the target-orbit frame rotating with the CW axes
    px, py, pz = radius_km + rel_r[:, 0], rel_r[:, 1], rel_r[:, 2]
    wx, wy, wz = rel_v[:, 0] - n * py, rel_v[:, 1] + n * px, rel_v[:, 2]
    r = np.stack([c * px - s * py, s * px + c * py, pz], axis=1)
    v = np.stack([c * wx - s * wy, s * wx + c * wy, wz], axis=1)
    comments = [
        f"Chaser about the {body.name}: CW state (paper eq 1, x radial, y along-track, z orbit normal)",
        f"added to the target's circular orbit, radius {radius_km:g} km, n = {n:.9e} rad/s.",
        "Axes: the target orbit is taken as the XY plane with the target on +X at t = 0",
        "(the paper fixes no inertial orientation); labelled ICRF for readers that need a name.",
    ]
    return r, v, body.name.upper(), "ICRF", comments, {}


def to_oem(result: dict, job_id: str, frame: str = "inertial") -> str:
    """CCSDS OEM 2.0 KVN text of the result's trajectory."""
    if frame not in ("inertial", "rotating"):
        raise ExportError(f"frame {frame!r}: allowed 'inertial' or 'rotating'")
    spec = result.get("spec", {})
    t = result.get("t_s")
    if not t:
        raise ExportError("this result has no time samples (t_s)")
    if result.get("kind") == "formation" or "r_rel_m" in result:
        r, v, center, ref_frame, comments, extra = _formation_states(result)
    else:
        r, v, center, ref_frame, comments, extra = _lunar_states(result, frame)
    if r.shape != (len(t), 3) or v.shape != (len(t), 3):
        raise ExportError("trajectory arrays do not match t_s")
    epochs = epochs_tdb(spec, t)
    _, epoch_note = start_epoch_tdb(spec)
    name = (spec.get("name") or f"ORBITDECK-{job_id[:8]}").replace("\n", " ")[:80]
    lines = [
        "CCSDS_OEM_VERS = 2.0",
        f"COMMENT OrbitDeck {result.get('kind', '')} job {job_id}, code {result.get('code_version', '')}",
        f"CREATION_DATE = {datetime.now(timezone.utc).strftime('%Y-%m-%dT%H:%M:%S')}",
        "ORIGINATOR = ORBITDECK",
        "",
        "META_START",
        f"OBJECT_NAME = {name}",
        f"OBJECT_ID = {job_id}",
        f"CENTER_NAME = {center}",
        f"REF_FRAME = {ref_frame}",
    ]
    if "REF_FRAME_EPOCH" in extra:
        lines.append(f"REF_FRAME_EPOCH = {epochs[0]}")
    lines += [
        "TIME_SYSTEM = TDB",
        f"START_TIME = {epochs[0]}",
        f"STOP_TIME = {epochs[-1]}",
        "META_STOP",
        "",
        *(f"COMMENT {c}" for c in comments),
        f"COMMENT {epoch_note}. Units km, km/s.",
    ]
    finite = np.isfinite(r).all(axis=1) & np.isfinite(v).all(axis=1)
    for k, epoch in enumerate(epochs):
        if not finite[k]:
            continue  # e.g. samples after an impact
        x, y, z = r[k]
        vx, vy, vz = v[k]
        lines.append(f"{epoch} {x:.9f} {y:.9f} {z:.9f} {vx:.12f} {vy:.12f} {vz:.12f}")
    return "\n".join(lines) + "\n"


def _columns(result: dict) -> list[tuple[str, list]]:
    cols = []
    for path, values in series_paths(result):
        name = ".".join(path)
        first = next((x for x in values if x is not None), None)
        if isinstance(first, list):
            width = len(first)
            suffixes = ["x", "y", "z"] if width == 3 else [str(i) for i in range(width)]
            for i, suffix in enumerate(suffixes):
                cols.append((f"{name}_{suffix}", [row[i] if isinstance(row, list) and len(row) > i else None for row in values]))
        elif isinstance(first, (int, float)) and not isinstance(first, bool):
            cols.append((name, values))
    return cols


def to_csv(result: dict) -> str:
    """One row per sample: t_s, the TDB epoch, then every time series (vectors as _x/_y/_z)."""
    t = result.get("t_s")
    if not t:
        raise ExportError("this result has no time samples (t_s)")
    cols = [c for c in _columns(result) if c[0] != "t_s"]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["t_s", "epoch_tdb"] + [name for name, _ in cols])
    epochs = epochs_tdb(result.get("spec", {}), t)
    for k in range(len(t)):
        writer.writerow([repr(float(t[k])), epochs[k]] + [_cell(values[k]) for _, values in cols])
    return out.getvalue()


def _cell(x: Any) -> str:
    if x is None:
        return ""
    if isinstance(x, float):
        return repr(x) if math.isfinite(x) else ""
    return str(x)


def spec_file(spec: dict) -> str:
    """The validated spec (defaults filled) as JSON, runnable with ``orbitdeck run FILE``."""
    return json.dumps(spec, indent=2, sort_keys=False) + "\n"
