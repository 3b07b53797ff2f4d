"""Echoes parameters of every type as Real outputs, to check how masters apply .ssv files."""

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String


class CosimTestEcho(Fmi2Slave):
    """Parameters ``scale`` (Real), ``count`` (Integer), ``enabled`` (Boolean), ``label``
    (String); outputs ``scale_out``, ``count_out``, ``enabled_out`` (1 or 0), ``label_length``."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.scale = 1.0
        self.count = 1
        self.enabled = False
        self.label = "none"
        fixed = {"causality": Fmi2Causality.parameter, "variability": Fmi2Variability.fixed}
        self.register_variable(Real("scale", **fixed))
        self.register_variable(Integer("count", **fixed))
        self.register_variable(Boolean("enabled", **fixed))
        self.register_variable(String("label", **fixed))
        out = {"causality": Fmi2Causality.output}
        self.register_variable(Real("scale_out", getter=lambda: float(self.scale), **out))
        self.register_variable(Real("count_out", getter=lambda: float(self.count), **out))
        self.register_variable(Real("enabled_out", getter=lambda: float(self.enabled), **out))
        self.register_variable(Real("label_length", getter=lambda: float(len(self.label)), **out))

    def do_step(self, current_time, step_size):
        return True
