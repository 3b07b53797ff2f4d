"""Benchmark of the dynamic-stall models in the rotor step: figures and ratios, no assertions.

    python benchmarks/bench_stall.py [--steps N] [--repeats R]

Lines: CPU time per rotor step (Sandia 17 m, 20x36 elements, dt = 0.01 s) with each model of
``vawt.dynamic_stall.MODELS``, and the stall update alone per step; then the ratio of the
``beddoes_leishman`` step to the ``oye`` step (goal: at most 1.5) and their difference per step
and per blade element. CPU time of this process (time.process_time: single-threaded work, less
disturbed than wall time when other processes share the cores); the models run in turn,
``repeats`` rounds of ``steps`` steps each, best round of each, so that a change of the
machine's load between rounds moves every model alike. Figures on a loaded machine still vary
by 10-20 %; the ratio less.
"""

import argparse
import time

import numpy as np

from vawt.dynamic_stall import MODELS
from vawt.io.turbines import load_turbine
from vawt.rotor import build_rotor, initial_state, step

OMEGA = 33.6 * 2 * np.pi / 60  # Sandia 17 m operating speed [rad/s]
WIND, DT = 8.0, 0.01
ROWS, COLUMNS = 20, 36
NAMES = ("none", "oye", "beddoes_leishman")


def _timed(run, steps):
    t0 = time.process_time()
    run(steps)
    return (time.process_time() - t0) / steps


def model_runs(name):
    """(rotor steps, stall updates): functions of a number of steps, with the model ``name``."""
    model = build_rotor(load_turbine("sandia17m"), rows=ROWS, columns=COLUMNS,
                        dynamic_stall=name, nominal_wind_speed=WIND, nominal_rotor_speed=OMEGA)
    state = initial_state(model)
    for _ in range(100):
        state, out = step(model, state, DT, WIND, OMEGA)
    holder = {"state": state}

    def rotor_steps(n):
        s = holder["state"]
        for _ in range(n):
            s, _ = step(model, s, DT, WIND, OMEGA)
        holder["state"] = s

    stall = MODELS[name]
    s = holder["state"]
    alpha = out.angle_of_attack
    shape = alpha.shape
    speed, cl, cd = np.full(shape, 40.0), np.full(shape, 0.5), np.full(shape, 0.02)
    cm = np.zeros(shape)
    tau = np.full(shape, 0.05)

    def stall_updates(n):
        for _ in range(n):
            stall.update(model.stall_parameters, s.separation, s.stall_flag, s.stall_memory, alpha,
                         speed, cl, cd, cm, tau, DT)

    return rotor_steps, stall_updates


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    runs = {name: model_runs(name) for name in NAMES}
    best = {name: [np.inf, np.inf] for name in NAMES}
    for _ in range(args.repeats):
        for name in NAMES:
            for k, run in enumerate(runs[name]):
                best[name][k] = min(best[name][k], _timed(run, args.steps))
    for name, (t_step, t_stall) in best.items():
        print(f"rotor step {ROWS}x{COLUMNS}, {name:<17} {t_step * 1e6:8.1f} us  "
              f"(stall update {t_stall * 1e6:6.1f} us)")
    ratio = best["beddoes_leishman"][0] / best["oye"][0]
    extra = best["beddoes_leishman"][0] - best["oye"][0]
    print(f"beddoes_leishman / oye rotor step:   {ratio:8.2f}  (goal <= 1.5)")
    print(f"beddoes_leishman - oye rotor step:   {extra * 1e6:8.1f} us "
          f"({extra * 1e9 / (ROWS * COLUMNS):.0f} ns per blade element)")


if __name__ == "__main__":
    main()
