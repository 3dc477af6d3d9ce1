"""A spherical-harmonic gravity field: fully normalized coefficients C̄nm, S̄nm (thesis eq 3.69)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GravityField:
    name: str
    mu_km3_s2: float
    radius_km: float
    C: np.ndarray  # (N+1, N+1) fully normalized, C[n, m]
    S: np.ndarray

    @property
    def max_degree(self) -> int:
        return self.C.shape[0] - 1

    def truncated(self, degree: int, order: int) -> "GravityField":
        """The field cut to degree n <= ``degree`` and order m <= ``order`` (thesis l_max, m_max)."""
        if not 0 <= order <= degree <= self.max_degree:
            raise ValueError(
                f"degree/order {degree}x{order} outside 0 <= order <= degree <= {self.max_degree}"
            )
        C = np.zeros((degree + 1, degree + 1))
        S = np.zeros((degree + 1, degree + 1))
        C[:, : order + 1] = self.C[: degree + 1, : order + 1]
        S[:, : order + 1] = self.S[: degree + 1, : order + 1]
        C = np.tril(C)
        S = np.tril(S)
        C[0, 0] = 1.0  # the central term is always present
        return GravityField(f"{self.name} {degree}x{order}", self.mu_km3_s2, self.radius_km, C, S)
