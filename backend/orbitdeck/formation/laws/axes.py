"""Per-axis closed-form pieces shared by the laws: (c, d, p, q, w) of the position and (C, A, B)
of the thrust, in the form of :class:`orbitdeck.formation.motion.Segment`."""

from __future__ import annotations

from dataclasses import dataclass

from orbitdeck.formation.cw import ballistic_inplane_coefficients
from orbitdeck.formation.motion import LawFn, Segment


@dataclass(frozen=True)
class Axis:
    c: float = 0.0
    d: float = 0.0
    p: float = 0.0
    q: float = 0.0
    w: float = 0.0
    acc_c: float = 0.0
    acc_a: float = 0.0
    acc_b: float = 0.0


def assemble(t_start: float, t_end: float, ax: Axis, ay: Axis, az: Axis, law: LawFn, label: str) -> Segment:
    axes = (ax, ay, az)
    return Segment.make(
        t_start, t_end,
        c=[a.c for a in axes], d=[a.d for a in axes], p=[a.p for a in axes], q=[a.q for a in axes],
        w=[a.w for a in axes], acc_c=[a.acc_c for a in axes], acc_a=[a.acc_a for a in axes],
        acc_b=[a.acc_b for a in axes], law=law, label=label,
    )


def ballistic_inplane(r0, v0, n: float) -> tuple[Axis, Axis]:
    """Unforced x-y motion, eq 2a-b."""
    (cx, dx, px, qx), (cy, dy, py, qy) = ballistic_inplane_coefficients(r0, v0, n)
    return Axis(cx, dx, px, qx, n), Axis(cy, dy, py, qy, n)


def ballistic_z(z0: float, vz0: float, n: float) -> Axis:
    """Unforced out-of-plane oscillation, eq 2c."""
    return Axis(p=z0, q=vz0 / n, w=n)


def held(value: float, thrust: float) -> Axis:
    """A coordinate held constant by a constant thrust acceleration (static formations, eq 4)."""
    return Axis(c=value, acc_c=thrust)
