"""First-order decay toward its input, exact for an input held over the step (test slave).

x(t + h) = x(t) exp(-h / T) + (1 - exp(-h / T)) u(t)

``clock`` is the communication point the last step started from (the start time before the
first step), so a test can see the times the master passes.
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class CosimTestDecay(Fmi2Slave):
    """Outputs ``x`` (the state) and ``clock`` [s]; ``x`` is ``initial_state`` until the first
    step, whenever the parameters are set (before or during initialization mode)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.time_constant = 2.0
        self.initial_state = 1.0
        self.u = 0.0
        self.clock = 0.0
        self._x = None
        fixed = {"causality": Fmi2Causality.parameter, "variability": Fmi2Variability.fixed}
        self.register_variable(Real("time_constant", **fixed))
        self.register_variable(Real("initial_state", **fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("x", causality=Fmi2Causality.output, getter=self._state))
        self.register_variable(Real("clock", causality=Fmi2Causality.output))

    def _state(self):
        return self.initial_state if self._x is None else self._x

    def setup_experiment(self, start_time, stop_time, tolerance):
        self.clock = start_time

    def do_step(self, current_time, step_size):
        a = math.exp(-step_size / self.time_constant)
        self._x = a * self._state() + (1.0 - a) * self.u
        self.clock = current_time
        return True
