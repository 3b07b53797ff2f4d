"""Progress report for long runs: a tqdm bar on a terminal, a periodic line otherwise."""

from __future__ import annotations

import sys
import time as _time

from tqdm import tqdm

#: without a terminal, print this many lines over the run ...
LINES = 10
#: ... or per this wall time [s], whichever comes first
LINE_INTERVAL = 30.0


class Progress:
    """Report the simulated time of a run on ``stream`` (standard error by default).

    Parameters
    ----------
    n_steps : int
        Communication steps of the run.
    start_time, step_size : float
        [s], to print the simulated time.
    enabled : bool
        False: report nothing.
    stream : file, optional
    """

    def __init__(self, n_steps: int, start_time: float, step_size: float, enabled: bool = True,
                 stream=None) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.n_steps = n_steps
        self.start_time = start_time
        self.step_size = step_size
        self.enabled = enabled
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.bar = None
        if enabled and tty:
            self.bar = tqdm(total=n_steps, file=self.stream, unit="step", mininterval=0.5,
                            desc="cosim", leave=False)
        self.every = max(1, n_steps // 200)  # tqdm is cheap, but not free: update in chunks
        self.shown = 0
        self.wall0 = self.wall_last = _time.perf_counter()
        self.lines = 0

    def update(self, n: int) -> None:
        """Report that ``n`` steps are done (call it every step; it is cheap)."""
        if not self.enabled or (n % self.every and n != self.n_steps):
            return
        if self.bar is not None:
            self.bar.update(n - self.shown)
            self.shown = n
            return
        now = _time.perf_counter()
        lines = n * LINES // self.n_steps  # integer arithmetic: no line skipped by round-off
        if lines > self.lines or now - self.wall_last >= LINE_INTERVAL:
            t = self.start_time + n * self.step_size
            stop = self.start_time + self.n_steps * self.step_size
            print(f"cosim: t = {t:.6g} s of {stop:.6g} s ({100 * n / self.n_steps:.0f} %), "
                  f"{now - self.wall0:.1f} s wall time", file=self.stream, flush=True)
            self.wall_last = now
            self.lines = lines

    def close(self) -> None:
        """Remove the bar."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None
