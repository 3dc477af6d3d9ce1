"""Readers for gravity field files: PDS SHADR ``.sha`` (LP165P), ICGEM ``.gfc``, GMAT ``.cof``.

All return a :class:`GravityField` with fully normalized coefficients. Files with
unnormalized coefficients (SHADR flag 0, ICGEM ``norm unnormalized``) are normalized
on reading: C̄nm = Cnm / Nnm, Nnm = sqrt((2-δm0)(2n+1)(n-m)!/(n+m)!).
"""

from __future__ import annotations

import re
from functools import lru_cache
from math import lgamma, log, exp
from pathlib import Path

import numpy as np

from orbitdeck.physics.gravity.field import GravityField

_FLOAT = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[EeDd][-+]?\d+)?")


def _floats(text: str) -> list[float]:
    return [float(t.replace("D", "E").replace("d", "e")) for t in _FLOAT.findall(text)]


def normalization_factor(n: int, m: int) -> float:
    """Nnm such that P̄nm = Nnm Pnm (unnormalized → fully normalized)."""
    k = 1.0 if m == 0 else 2.0
    return exp(0.5 * (log(k * (2 * n + 1)) + lgamma(n - m + 1) - lgamma(n + m + 1)))


def _normalize(C: np.ndarray, S: np.ndarray) -> None:
    for n in range(C.shape[0]):
        for m in range(n + 1):
            f = normalization_factor(n, m)
            C[n, m] /= f
            S[n, m] /= f


def _store(C, S, n, m, c, s, nmax):
    if n <= nmax and m <= n:
        C[n, m] = c
        S[n, m] = s


def read_sha(path: Path, max_degree: int | None = None) -> GravityField:
    """PDS SHADR ASCII: header ``R, GM, σGM, degree, order, norm flag, ...`` then ``n, m, C, S, σC, σS``."""
    with open(path) as f:
        head = _floats(f.readline())
        radius, mu, degree, flag = head[0], head[1], int(head[3]), int(head[5])
        nmax = degree if max_degree is None else min(degree, max_degree)
        C = np.zeros((nmax + 1, nmax + 1))
        S = np.zeros((nmax + 1, nmax + 1))
        for line in f:
            v = line.split(",")
            if len(v) < 4:
                continue
            n = int(v[0])
            if n > nmax:
                break
            _store(C, S, n, int(v[1]), float(v[2]), float(v[3]), nmax)
    if flag == 0:
        _normalize(C, S)
    C[0, 0] = 1.0
    return GravityField(Path(path).stem, mu, radius, C, S)


def read_gfc(path: Path, max_degree: int | None = None) -> GravityField:
    """ICGEM ``.gfc``: keyword header up to ``end_of_head``, then ``gfc n m C S [σC σS]`` lines."""
    header: dict[str, str] = {}
    rows = []
    with open(path) as f:
        for line in f:
            if line.strip().startswith("end_of_head"):
                break
            parts = line.split()
            if len(parts) >= 2:
                header[parts[0].lower()] = parts[1]
        for line in f:
            parts = line.split()
            if parts and parts[0].lower() in ("gfc", "gfct"):
                rows.append(parts[1:5])
    mu = float(header["earth_gravity_constant"].replace("D", "E"))
    radius = float(header["radius"].replace("D", "E"))
    # ICGEM gives SI units (m^3/s^2, m); convert to km.
    if radius > 1.0e5:
        radius /= 1000.0
        mu /= 1.0e9
    degree = int(header["max_degree"])
    nmax = degree if max_degree is None else min(degree, max_degree)
    C = np.zeros((nmax + 1, nmax + 1))
    S = np.zeros((nmax + 1, nmax + 1))
    for n, m, c, s in rows:
        _store(C, S, int(n), int(m), float(c.replace("D", "E")), float(s.replace("D", "E")), nmax)
    if header.get("norm", "fully_normalized").lower() == "unnormalized":
        _normalize(C, S)
    C[0, 0] = 1.0
    return GravityField(Path(path).stem, mu, radius, C, S)


def read_cof(path: Path, max_degree: int | None = None) -> GravityField:
    """GMAT ``.cof``: ``POTFIELD deg ord flag mu R`` header and ``RECOEF n m C S`` records (normalized)."""
    mu = radius = None
    degree = 0
    recs = []
    with open(path) as f:
        for line in f:
            key = line[:8].strip().upper()
            if key == "POTFIELD":
                vals = _floats(line[8:])
                degree, mu, radius = int(vals[0]), vals[3], vals[4]
            elif key == "RECOEF":
                body = line[8:]
                n, m = int(body[0:3]), int(body[3:6])
                c, s = (_floats(body[6:]) + [0.0, 0.0])[:2]
                recs.append((n, m, c, s))
    if mu is None:
        raise ValueError(f"{path}: no POTFIELD header line")
    if mu > 1.0e5 * 1.0e3:  # given in m^3/s^2
        mu /= 1.0e9
        radius /= 1000.0
    nmax = degree if max_degree is None else min(degree, max_degree)
    C = np.zeros((nmax + 1, nmax + 1))
    S = np.zeros((nmax + 1, nmax + 1))
    for n, m, c, s in recs:
        _store(C, S, n, m, c, s, nmax)
    C[0, 0] = 1.0
    return GravityField(Path(path).stem, mu, radius, C, S)


READERS = {".sha": read_sha, ".gfc": read_gfc, ".cof": read_cof}


def file_max_degree(path: Path) -> int:
    """The degree a file holds, read from its header only (for validating specs cheaply)."""
    suffix = Path(path).suffix.lower()
    with open(path) as f:
        if suffix == ".sha":
            return int(_floats(f.readline())[3])
        for line in f:
            if suffix == ".gfc" and line.split()[:1] == ["max_degree"]:
                return int(line.split()[1])
            if suffix == ".cof" and line.startswith("POTFIELD"):
                return int(_floats(line[8:])[0])
    raise ValueError(f"{path}: cannot find the field's degree in its header")


@lru_cache(maxsize=8)
def load_field(path: str, max_degree: int | None = None) -> GravityField:
    suffix = Path(path).suffix.lower()
    if suffix not in READERS:
        raise ValueError(f"{path}: unknown gravity file type {suffix!r}; allowed {sorted(READERS)}")
    return READERS[suffix](Path(path), max_degree)
