"""Piecewise closed-form relative motion: the common shape of every law's analytic solution.

Every law of the paper has, on each time segment and for each axis i, with tau = t - t_start,

    r_i(tau) = c_i + d_i tau + p_i cos(w_i tau) + q_i sin(w_i tau)
    a_i(tau) = C_i + A_i cos(w_i tau) + B_i sin(w_i tau)      (commanded thrust acceleration)

(one frequency per axis: n for ballistic CW motion, 2n for the single-axis circle, gamma n for
the general circle, n/k for modified out-of-plane motion, 0 for static holds). The
acceleration coefficients are used for the exact per-axis impulse (:mod:`budgets`); the
command reported to the user is the law's own formula evaluated on the trajectory
(``Segment.law``), so the two can be checked against each other.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

LawFn = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def _vec(x) -> np.ndarray:
    return np.asarray(x, dtype=float).reshape(3)


@dataclass(frozen=True)
class Segment:
    """One arc of a formation: closed-form position coefficients, thrust coefficients, and the law.

    ``law(t, r, v) -> a`` is the paper's thrust command in its own form (feedback on position
    where the paper writes it so, e.g. eq 7 and eq 10; explicit in time for eq 9 and 13); the
    numerical verifications integrate the CW and nonlinear equations with it.
    """

    t_start: float
    t_end: float
    c: np.ndarray
    d: np.ndarray
    p: np.ndarray
    q: np.ndarray
    w: np.ndarray
    acc_c: np.ndarray
    acc_a: np.ndarray
    acc_b: np.ndarray
    law: LawFn
    label: str = ""

    @staticmethod
    def make(t_start, t_end, c, d, p, q, w, acc_c, acc_a, acc_b, law, label="") -> "Segment":
        return Segment(
            float(t_start), float(t_end), _vec(c), _vec(d), _vec(p), _vec(q), _vec(w),
            _vec(acc_c), _vec(acc_a), _vec(acc_b), law, label,
        )

    def _trig(self, t):
        tau = np.asarray(t, dtype=float)[..., None] - self.t_start
        wt = self.w * tau
        return tau, np.cos(wt), np.sin(wt)

    def position(self, t) -> np.ndarray:
        tau, cs, sn = self._trig(t)
        return self.c + self.d * tau + self.p * cs + self.q * sn

    def velocity(self, t) -> np.ndarray:
        tau, cs, sn = self._trig(t)
        return self.d + self.w * (-self.p * sn + self.q * cs)

    def acceleration_kinematic(self, t) -> np.ndarray:
        """Second time derivative of the closed-form position."""
        _, cs, sn = self._trig(t)
        return -self.w**2 * (self.p * cs + self.q * sn)

    def thrust_from_coefficients(self, t) -> np.ndarray:
        _, cs, sn = self._trig(t)
        return self.acc_c + self.acc_a * cs + self.acc_b * sn

    def thrust_from_law(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        r, v = self.position(t), self.velocity(t)
        return np.array([self.law(ti, ri, vi) for ti, ri, vi in zip(t, r, v)]).reshape(len(t), 3)


@dataclass
class Trajectory:
    """A sequence of contiguous segments covering [0, duration]."""

    segments: list[Segment]
    n: float
    extras: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.segments[-1].t_end

    def boundaries(self) -> list[float]:
        return [s.t_start for s in self.segments] + [self.duration]

    def _index(self, t: np.ndarray) -> np.ndarray:
        starts = np.array([s.t_start for s in self.segments])
        return np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.segments) - 1)

    def _piecewise(self, t, method: str) -> np.ndarray:
        """Evaluate per segment; a scalar time gives shape (3,), an array of N times (N, 3)."""
        if np.ndim(t) == 0:
            return self._piecewise(np.array([t], dtype=float), method)[0]
        t = np.asarray(t, dtype=float)
        out = np.empty((len(t), 3))
        idx = self._index(t)
        for k, seg in enumerate(self.segments):
            m = idx == k
            if m.any():
                out[m] = getattr(seg, method)(t[m])
        return out

    def position(self, t):
        return self._piecewise(t, "position")

    def velocity(self, t):
        return self._piecewise(t, "velocity")

    def thrust(self, t):
        """Commanded thrust acceleration: the law's own formula on the closed-form state."""
        return self._piecewise(t, "thrust_from_law")

    def thrust_from_coefficients(self, t):
        return self._piecewise(t, "thrust_from_coefficients")

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        s = self.segments[0]
        return s.position(s.t_start).reshape(3), s.velocity(s.t_start).reshape(3)
