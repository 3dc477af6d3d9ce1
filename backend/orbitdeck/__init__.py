"""OrbitDeck: mission design for low-thrust lunar orbiters and formation flying.

Layers (imports point one way only):
physics <- propagation <- control, formation <- jobs <- api.
Internal units: km, s, rad (km/s, km/s^2). The job layer converts at its edge.
"""

__version__ = "0.1.0"

from orbitdeck import numba_cache as _numba_cache  # noqa: E402  (must run before numba is imported)

_numba_cache.configure()
