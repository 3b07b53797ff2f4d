"""Benchmark of the rotor step (issue 2): prints figures and ratios, asserts nothing.

    python benchmarks/bench_rotor.py [--steps N]

Lines: CPU time per step (best of five, time.process_time: other processes on a shared machine
do not count) for 20x36 and 40x72 elements (Sandia 17 m) and for 2x4 (the cost per step that
does not scale with the elements: Python, the records, the call), the 20x36 step with every
addition of issue 11 on (flow curvature, high induction, end losses, two struts per blade and a
column; goal within 10 % of the plain step), the 20x36 step with the author's "breakpoints"
Reynolds blend instead of the bundled file's bilinear look-up, and simulated seconds per second for
the Sandia 17 m at 20x36, dt = 0.01 s (goal: >= 150, issue 10 item 6), with its ratio to the
goal and to the author's Fortran program.
"""

import argparse
import time
from dataclasses import replace

import numpy as np

from vawt.aero_options import AeroOptions
from vawt.io.airfoils import read_merz_library
from vawt.io.bundled import models_dir
from vawt.io.turbines import load_turbine
from vawt.polars import blade_aspect_ratio, build_polar
from vawt.rotor import build_rotor, initial_state, step
from vawt.struts import Column, Strut
from vawt.turbulence import uniform_box

OMEGA = 33.6 * 2 * np.pi / 60  # Sandia 17 m operating speed [rad/s]
#: Goal of issue 10 item 6 [simulated s per wall s] at 20 x 36, dt = 0.01 s.
GOAL_RATE = 150.0
#: The author's VAWT-BEM (gfortran -O2, RK4) on the same case and machine kind, best of 5
#: (tests/data/reference_vawtbem/README.md): 1.82 ms per step.
AUTHOR_RATE = 5.5


def with_every_addition(turbine):
    """The turbine with every option of vawt.aero_options on, two struts per blade and a column.

    The Sandia 17 m file switches the additions off (it is a paper case); this is the cost of
    the step with all of them (issue 11 item 2: within 10 % of the step without).
    """
    strut = Strut(z=0.0, inner_radius=0.5, outer_radius=8.0, chord=0.3, airfoil=None,
                  drag_coefficient=0.02)
    return replace(turbine, options=AeroOptions(), struts=(strut, replace(strut, z=4.0)),
                   column=Column(diameter=0.4, z_bottom=-8.5, z_top=8.5, drag_coefficient=1.1))


def with_reynolds_interpolation(turbine, scheme):
    """The turbine with its NACA 0012 library re-read with ``reynolds_interpolation = scheme``.

    With ``"breakpoints"`` (the author's blend) the look-up grid has 53 Reynolds numbers
    instead of the library's 7: a larger table, which costs the rotor step cache misses.
    """
    tables, extension = read_merz_library(
        models_dir() / "airfoils" / "merz_AirfoilLibrary_NACA0012.dat", "naca0012")
    lengths = np.hypot(np.diff(turbine.node_r), np.diff(turbine.node_z))
    polar = build_polar("naca0012", "merz_AirfoilLibrary_NACA0012.dat", tables,
                        blade_aspect_ratio(lengths, turbine.chord), extension,
                        reynolds_interpolation=scheme)
    return replace(turbine, polars={"naca0012": polar})


def time_steps(rows, columns, steps, dt=0.01, wind=8.0, field=None, turbine=None):
    """Mean wall time per step [s] after a short warm-up."""
    model = build_rotor(
        turbine or load_turbine("sandia17m"),
        rows=rows,
        columns=columns,
        field=field,
        nominal_wind_speed=wind,
        nominal_rotor_speed=OMEGA,
    )
    state = initial_state(model)
    for _ in range(50):
        state, _ = step(model, state, dt, wind, OMEGA)
    best = np.inf
    for _ in range(5):  # best of five: the least disturbed by other processes
        # CPU time of this process: on a shared machine wall time also counts the others' work
        t0 = time.process_time()
        for _ in range(steps):
            state, _ = step(model, state, dt, wind, OMEGA)
        best = min(best, (time.process_time() - t0) / steps)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    t20 = time_steps(20, 36, args.steps)
    t40 = time_steps(40, 72, max(args.steps // 4, 100))
    t2 = time_steps(2, 4, args.steps)
    tall = time_steps(20, 36, args.steps, turbine=with_every_addition(load_turbine("sandia17m")))
    tblend = time_steps(
        20, 36, args.steps,
        turbine=with_reynolds_interpolation(load_turbine("sandia17m"), "breakpoints"))
    print(f"rotor step 20x36 (720 elements):   {t20 * 1e6:8.1f} us")
    print(
        f"rotor step 40x72 (2880 elements):  {t40 * 1e6:8.1f} us  ({t40 / t20:.2f}x the 20x36 step)"
    )
    # The cost that does not scale with the elements: the 2 x 4 step, and the 20 x 36 step
    # less the per-element cost from the 40 x 72 one.
    per_element = (t40 - t20) / (2880 - 720)
    print(
        f"rotor step 2x4 (8 elements):       {t2 * 1e6:8.1f} us  (fixed cost per step; from the "
        f"two grids above: {(t20 - 720 * per_element) * 1e6:.1f} us + "
        f"{per_element * 1e9:.0f} ns per element)"
    )
    rate = 0.01 / t20
    print(
        f"rotor step 20x36, every addition:  {tall * 1e6:8.1f} us  "
        f"(+{(tall / t20 - 1) * 100:.0f} % for the options, struts and column; goal <= 10 %)"
    )
    print(
        f"rotor step 20x36, 'breakpoints':    {tblend * 1e6:8.1f} us  "
        f"({(tblend / t20 - 1) * 100:+.0f} % for the author's Reynolds blend)"
    )
    print(
        f"Sandia 17 m 20x36 dt=0.01 s:       {rate:8.1f} simulated s per wall s "
        f"(goal >= {GOAL_RATE:.0f}: {rate / GOAL_RATE:.2f} of it; "
        f"{rate / AUTHOR_RATE:.1f}x the author's Fortran at {AUTHOR_RATE})"
    )
    # Sampling a turbulence box at the surface elements each step (the values do not matter for
    # the cost: a zero box of the size a generated one would have).
    box = uniform_box(1024, 16, 16, 2.0, 1.5, 1.5, 8.0, y0=-11.25, z0=1.75)
    tbox = time_steps(20, 36, args.steps, field=box)
    print(
        f"rotor step 20x36 in a Mann box:    {tbox * 1e6:8.1f} us  "
        f"(+{(tbox / t20 - 1) * 100:.0f} % for sampling the box; goal < 30 %)"
    )


if __name__ == "__main__":
    main()
