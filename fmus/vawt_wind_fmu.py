"""WindSource: the mean-wind-speed signal of :mod:`vawt.wind_signal` as an FMI 2.0 slave.

So that a system description runs in any SSP master without a master-side signal: the output
``wind_speed`` after each do_step is the signal at the end of the step (at the start time after
initialisation).
"""

from vawt_fmu_support import (
    InitialOutput,
    Variable,
    VariableError,
    VawtSlave,
    bundled,
    check_choice,
    named_files,
    span,
)

_PARAMETERS = ("mode", "wind_speed_start", "wind_speed_end", "step_time", "csv_file")


class WindSource(VawtSlave):
    """Mean wind speed: constant, a step, or a CSV table (linear interpolation)."""

    description = (
        "Mean wind speed source: constant, a step at step_time, or a table (time, "
        "wind_speed) read from a CSV file and linearly interpolated"
    )
    DEFAULT_EXPERIMENT = (0.0, 60.0, 0.1)
    wind_speed = InitialOutput("wind_speed_start")  # the parameter's value until initialised

    def variables(self):
        L = bundled(self.resources, "vawt.wind_signal").LIMITS  # noqa: N806
        return self._variables(L)

    @staticmethod
    def _variables(L):  # noqa: N803
        return (
            Variable(
                "mode",
                "parameter",
                "Signal: constant (wind_speed_start), step "
                "(wind_speed_start before step_time, wind_speed_end from it) or csv (csv_file)",
                kind="String",
                start="constant",
            ),
            Variable(
                "wind_speed_start",
                "parameter",
                "Wind speed of constant, and before the step",
                unit="m/s",
                start=8.0,
                **span(L["wind_speed"]),
            ),
            Variable(
                "wind_speed_end",
                "parameter",
                "Wind speed from step_time on (step)",
                unit="m/s",
                start=10.0,
                **span(L["wind_speed"]),
            ),
            Variable("step_time", "parameter", "Time of the step (step)", unit="s", start=30.0,
                     **span(L["step_time"])),
            Variable(
                "csv_file",
                "parameter",
                "CSV file with the columns time [s] and wind_speed "
                "[m/s] (csv); outside its times the end values are held",
                kind="String",
                start="",
            ),
            Variable(
                "wind_speed",
                "output",
                "Mean wind speed at the end of the step",
                unit="m/s",
                initial_dependencies=_PARAMETERS,
            ),
        )

    DOC_EQUATIONS = """
<ul>
<li><code>constant</code>: <i>U</i>(<i>t</i>) = <code>wind_speed_start</code>.</li>
<li><code>step</code>: <i>U</i>(<i>t</i>) = <code>wind_speed_start</code> for <i>t</i> &lt;
<code>step_time</code>, <code>wind_speed_end</code> for <i>t</i> &ge; <code>step_time</code>.</li>
<li><code>csv</code>: <i>U</i>(<i>t</i>) interpolated linearly in the table of
<code>csv_file</code> (header with the columns <code>time</code> and <code>wind_speed</code>,
comma-separated; lines starting with # are comments; times strictly increasing); the first or
last value is held outside the table.</li>
</ul>
<p>After a step from <i>t</i> to <i>t</i> + <i>h</i> the output is <i>U</i>(<i>t</i> + <i>h</i>);
after initialisation it is <i>U</i>(<i>t</i><sub>start</sub>).</p>
"""
    DOC_REFERENCES = ("K. O. Merz, Energy Procedia 24 (2012) 44-51, section 5.1 (the 8 m/s case).",)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._core = None
        self._signal = None

    MODEL_ATTRIBUTES = ("_core", "_signal")

    def build_models(self, parameters, state):
        p = parameters
        core = bundled(self.resources, "vawt.wind_signal")
        check_choice("mode", p.mode, core.MODES)
        table = None
        if p.mode == "csv":
            try:
                table = bundled(self.resources, "vawt.io.wind_csv").load_csv(p.csv_file)
            except ValueError as exc:
                raise VariableError(
                    "csv_file",
                    p.csv_file,
                    f"a CSV file with the columns time and wind_speed ({exc})",
                ) from None
        signal = core.build_signal(
            p.mode, p.wind_speed_start, p.wind_speed_end, p.step_time, table
        )
        return {"_core": core, "_signal": signal}

    def input_files(self, parameters):
        # load_csv reads the one file it is given
        if parameters.mode != "csv":
            return {}
        return named_files("csv_file", parameters.csv_file, {"": parameters.csv_file})

    def initialize(self, start_time):
        parameters = self.parameters()
        models = self.build_models(parameters, {})
        self.install_models(models, self.model_key(parameters, {}))
        self.wind_speed = self._core.wind_speed(self._signal, start_time)

    def advance(self, current_time, step_size):
        self.wind_speed = self._core.wind_speed(self._signal, current_time + step_size)
