"""Turbulence benchmark: sampling time on the rotor, and (optionally) generating the 600 s field.

    python benchmarks/bench_turbulence.py              # sampling only: a few seconds
    python benchmarks/bench_turbulence.py --generate   # also the full 600 s Mann field

Sampling is timed on a box of the default 600 s grid (random values unless ``--generate``) at
20 x 36 = 720 and 40 x 72 = 2880 points on a Darrieus-like surface (troposkien-shaped radius),
as the rotor calls it: one call per step, time advancing and the platform surging. Prints
figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from vawt.mann import generate_mann_box, generation_memory_bytes, size_box_for_rotor
from vawt.turbulence import TurbulenceBox, sample

WIDTH, HEIGHT, CENTER, U, DURATION = 130.0, 159.0, 100.0, 8.0, 600.0


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kB


def rotor_points(rows: int, columns: int):
    """Element centres on a surface of revolution: radius R (1 - zeta^2), zeta in (-1, 1)."""
    zeta = (np.arange(rows) + 0.5) / rows * 2.0 - 1.0
    psi = (np.arange(columns) + 0.5) / columns * 2.0 * np.pi
    radius = 0.5 * WIDTH * (1.0 - zeta**2)
    x = radius[:, None] * np.cos(psi)[None, :]
    y = radius[:, None] * np.sin(psi)[None, :]
    z = np.broadcast_to(CENTER + 0.5 * HEIGHT * zeta[:, None], x.shape)
    return x.ravel(), y.ravel(), np.ascontiguousarray(z).ravel()


def time_sampling(box: TurbulenceBox, rows: int, columns: int, steps: int = 3000) -> dict:
    x, y, z = rotor_points(rows, columns)
    dt = 0.05
    times = np.empty(steps)
    for n in range(steps):
        t = n * dt
        surge = 2.0 * np.sin(0.1 * t)
        start = time.perf_counter()
        sample(box, x + surge, y, z, t)
        times[n] = time.perf_counter() - start
    return {"points": x.size, "median_us": 1e6 * np.median(times),
            "p10_us": 1e6 * np.percentile(times, 10), "p90_us": 1e6 * np.percentile(times, 90)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generate", action="store_true",
                        help="generate the 600 s field of the 130 m rotor (takes seconds to a "
                             "minute) and time sampling on it")
    args = parser.parse_args()

    grid = size_box_for_rotor(WIDTH, HEIGHT, CENTER, U, DURATION)
    print(f"grid {grid.nx} x {grid.ny} x {grid.nz}, dx {grid.dx:.4g} m, dy {grid.dy:.4g} m, "
          f"dz {grid.dz:.4g} m; estimated generation memory "
          f"{generation_memory_bytes(grid) / 2**20:.0f} MiB")
    if args.generate:
        before = _peak_rss_mib()
        start = time.perf_counter()
        made = generate_mann_box(grid, U, 0.2, length_scale=36.5, gamma=0.0, seed=1,
                                 duration=DURATION)
        wall = time.perf_counter() - start
        box = made.box
        print(f"generation: {wall:.2f} s wall, peak resident memory {_peak_rss_mib():.0f} MiB "
              f"(process; {before:.0f} MiB before), TI over the box "
              f"{made.metadata['turbulence_intensity_box']:.4f}, "
              f"alphaepsilon {made.metadata['alphaepsilon']:.4f}")
    else:
        rng = np.random.default_rng(1)
        shape = (grid.nx, grid.ny, grid.nz)
        u, v, w = (rng.standard_normal(shape, dtype=np.float32) for _ in range(3))
        start = time.perf_counter()
        box = TurbulenceBox(u, v, w, grid.dx, grid.dy, grid.dz, U, grid.y0, grid.z0)
        print(f"random box of that grid built in {time.perf_counter() - start:.3f} s")
    for rows, columns in ((20, 36), (40, 72)):
        r = time_sampling(box, rows, columns)
        print(f"sample {r['points']:5d} points ({rows} x {columns}): median {r['median_us']:6.1f} "
              f"us, 10-90 % {r['p10_us']:.1f}-{r['p90_us']:.1f} us per call")


if __name__ == "__main__":
    main()
