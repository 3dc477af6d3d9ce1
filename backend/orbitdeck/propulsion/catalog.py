"""The thruster catalog: one JSON file per thruster in ``data/thrusters/`` (thesis 000 §2.1, paper 001 refs 12-13).

Every value a file gives that the seeds do not is marked in its ``sources`` with where it comes
from; a user may instead describe a custom thruster in the job spec (``propulsion.custom``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import lru_cache

from orbitdeck.paths import thrusters_dir


@dataclass(frozen=True)
class Thruster:
    name: str
    title: str
    kind: str                      # Hall | ion | MEMS | custom …
    propellant: str
    thrust_max_N: float            # one thruster at its highest operating point
    isp_s: float                   # at that operating point
    thrust_min_N: float | None = None   # lowest throttle point (None: not known, no floor checked)
    power_min_kW: float | None = None
    power_max_kW: float | None = None
    isp_min_s: float | None = None      # Isp at power_min_kW (None: one Isp over the range)
    operating_points: tuple | None = None   # ((power_kW, thrust_N, isp_s), …) rising in power: the throttle table
    sources: dict = field(default_factory=dict)

    def power_table(self) -> list[tuple[float, float, float]] | None:
        """One thruster's operating points (P [kW], F [N], Isp [s]): the table, else the two endpoints."""
        return power_table(self.power_min_kW, self.power_max_kW, self.thrust_min_N, self.thrust_max_N, self.isp_s,
                           self.isp_min_s, self.operating_points)

    def as_dict(self) -> dict:
        return {"name": self.name, "title": self.title, "kind": self.kind, "propellant": self.propellant,
                "thrust_min_N": self.thrust_min_N, "thrust_max_N": self.thrust_max_N, "isp_s": self.isp_s,
                "power_min_kW": self.power_min_kW, "power_max_kW": self.power_max_kW, "isp_min_s": self.isp_min_s,
                "operating_points": [list(p) for p in self.operating_points] if self.operating_points else None,
                "sources": dict(self.sources)}


def power_table(p_min, p_max, f_min, f_max, isp, isp_min=None, points=None):
    """(P [kW], F [N], Isp [s]) rows of one thruster: ``points`` when given, else the endpoints (P_min, F_min,
    Isp_min or Isp) and (P_max, F_max, Isp); None when the power range or the minimum thrust is unknown.
    ValueError unless power and thrust rise together."""
    if points:
        rows = [tuple(float(x) for x in p) for p in points]
    elif None in (p_min, p_max, f_min):
        return None
    else:
        rows = [(p_min, f_min, isp_min or isp), (p_max, f_max, isp)]
    if any(len(r) != 3 or min(r) <= 0 for r in rows) or len(rows) < 2:
        raise ValueError("operating points are rows [power_kW, thrust_N, isp_s] > 0, at least two")
    if any(b[0] <= a[0] or b[1] < a[1] for a, b in zip(rows, rows[1:])):
        raise ValueError("operating points must rise in power (strictly) and in thrust")
    return rows


def _load(path) -> Thruster:
    d = json.loads(path.read_text())
    keys = ("name", "title", "kind", "propellant", "thrust_max_N", "isp_s", "thrust_min_N", "power_min_kW",
            "power_max_kW", "isp_min_s", "sources")
    t = Thruster(**{k: d[k] for k in keys if k in d},
                 operating_points=tuple(tuple(p) for p in d["operating_points"]) if d.get("operating_points") else None)
    t.power_table()      # validates a table
    if not (t.thrust_max_N > 0 and t.isp_s > 0) or (t.thrust_min_N is not None and not
                                                     0 < t.thrust_min_N <= t.thrust_max_N):
        raise ValueError(f"{path.name}: need 0 < thrust_min_N <= thrust_max_N and isp_s > 0")
    return t


@lru_cache(maxsize=1)
def catalog() -> dict[str, Thruster]:
    """Every catalog thruster by name, in file-name order."""
    out: dict[str, Thruster] = {}
    for p in sorted(thrusters_dir().glob("*.json")):
        t = _load(p)
        out[t.name] = t
    return out


def thruster(name: str) -> Thruster:
    """The catalog entry ``name``; KeyError lists the names there are."""
    cat = catalog()
    if name not in cat:
        raise KeyError(f"unknown thruster {name!r}; the catalog has {', '.join(cat)}")
    return cat[name]
