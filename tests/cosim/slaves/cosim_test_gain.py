"""Static gain whose output is updated at the end of each step: y(t + h) = g u(t) (test slave).

On leaving initialization mode ``y = g u`` with the input set during initialization.
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class CosimTestGain(Fmi2Slave):
    """Parameter ``gain``, input ``u``, output ``y``."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.gain = 0.5
        self.u = 0.0
        self.y = 0.0
        self.register_variable(Real("gain", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def exit_initialization_mode(self):
        self.y = self.gain * self.u

    def do_step(self, current_time, step_size):
        self.y = self.gain * self.u
        return True
