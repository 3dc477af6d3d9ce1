"""Gravity evaluation cost (median µs per call) at 25x25, 50x50, 165x165: acceleration and gradient.

Run: python benchmarks/gravity_bench.py   (numba compilation is cached and timed separately)
"""

import statistics
import time

import numba as nb
import numpy as np

t_import = time.perf_counter()
from orbitdeck.physics.gravity.kernels import GravityKernel, gravity_acceleration, gravity_acceleration_gradient  # noqa: E402
from orbitdeck.physics.gravity.models import model_path  # noqa: E402
from orbitdeck.physics.gravity.readers import load_field  # noqa: E402

t_import = time.perf_counter() - t_import


@nb.njit(cache=True)
def _loop_acc(pts, grav, n, m, mu, R):
    out = np.empty(3)
    s = 0.0
    for i in range(pts.shape[0]):
        gravity_acceleration(pts[i], grav, n, m, mu, R, out)
        s += out[0]
    return s


@nb.njit(cache=True)
def _loop_grad(pts, grav, n, m, mu, R):
    out = np.empty(3)
    G = np.empty((3, 3))
    s = 0.0
    for i in range(pts.shape[0]):
        gravity_acceleration_gradient(pts[i], grav, n, m, mu, R, out, G)
        s += G[0, 0]
    return s


def _median_us(fn, pts, args, repeats=7):
    fn(pts[:10], *args)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn(pts, *args)
        times.append((time.perf_counter() - t) / pts.shape[0] * 1e6)
    return statistics.median(times)


def main():
    field = load_field(str(model_path("LP165P")))
    rng = np.random.default_rng(1)
    d = rng.normal(size=(20000, 3))
    pts = np.ascontiguousarray(d / np.linalg.norm(d, axis=1)[:, None] * 1837.4)
    print(f"(module import incl. cached compiled kernels: {t_import:.2f} s)")
    print(f"{'field':>10} {'accel µs':>10} {'accel+gradient µs':>18}")
    for deg in (25, 50, 165):
        k = GravityKernel(field, deg, deg)
        n = 20000 if deg < 100 else 2000
        args = k.pack()
        acc = _median_us(_loop_acc, pts[:n], args)
        grad = _median_us(_loop_grad, pts[:n], args)
        print(f"{deg:>4}x{deg:<5} {acc:>10.2f} {grad:>18.2f}")


if __name__ == "__main__":
    main()
