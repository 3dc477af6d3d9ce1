"""The two-body right-hand side the integrator tests share (μ in the model's first float array)."""

import numba as nb
import numpy as np

from orbitdeck.propagation.integrator import RHS_SIG


@nb.njit(RHS_SIG, cache=True)
def kepler_rhs(t, y, m, out):
    r = np.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2)
    mu = m[0][0]
    out[0], out[1], out[2] = y[3], y[4], y[5]
    out[3], out[4], out[5] = -mu * y[0] / r**3, -mu * y[1] / r**3, -mu * y[2] / r**3
