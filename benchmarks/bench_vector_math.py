"""Cost per element of vawt.vector_math's exp and atan2 against the C library's, in a numba loop.

Prints ns per element and the ratio, and whether LLVM vectorized the loop (256-bit ymm registers
in the machine code). Run: python benchmarks/bench_vector_math.py
"""

import math
import re
import time

import numpy as np
from numba import njit

from vawt.vector_math import atan2_element, exp_element


@njit(error_model="numpy")
def _exp_vector(x, out):
    for i in range(x.size):
        out[i] = exp_element(x[i])


@njit(error_model="numpy")
def _exp_library(x, out):
    for i in range(x.size):
        out[i] = math.exp(x[i])


@njit(error_model="numpy")
def _atan2_vector(y, x, out):
    for i in range(x.size):
        out[i] = atan2_element(y[i], x[i])


@njit(error_model="numpy")
def _atan2_library(y, x, out):
    for i in range(x.size):
        out[i] = math.atan2(y[i], x[i])


def _ns_per_element(function, args, n, repeats=2000):
    function(*args)
    best = math.inf
    for _ in range(5):
        start = time.process_time()
        for _ in range(repeats):
            function(*args)
        best = min(best, (time.process_time() - start) / repeats / n * 1e9)
    return best


def _vectorized(function):
    asm = next(iter(function.inspect_asm().values()))
    return len(re.findall(r"ymm", asm)) > 20


def main():
    n = 1440  # the exponentials of one 20 x 36 induction update
    rng = np.random.default_rng(1)
    x = rng.uniform(-5.0, 0.0, n)
    y = rng.standard_normal(n)
    z = rng.standard_normal(n)
    out = np.empty(n)
    rows = [
        ("exp", _exp_vector, _exp_library, (x, out)),
        ("atan2", _atan2_vector, _atan2_library, (y, z, out)),
    ]
    print(f"{'function':8s} {'vector_math ns':>15s} {'C library ns':>13s} {'ratio':>6s} vectorized")
    for name, fast, library, args in rows:
        t_fast = _ns_per_element(fast, args, n)
        t_library = _ns_per_element(library, args, n)
        print(f"{name:8s} {t_fast:15.2f} {t_library:13.2f} {t_library / t_fast:6.2f} "
              f"{_vectorized(fast)}")


if __name__ == "__main__":
    main()
