"""The campaign file: read, validate, and expand into the list of cases.

A campaign file (TOML) has the tables ``[campaign]``, ``[parameters]``, ``[matrix]``,
``[turbulence]`` and ``[fatigue]``; every key is checked before anything runs and every error is
an :class:`~vawt.errors.InputError` naming the file and the key (``matrix.wind_speed``, ...).
The keys, their meaning and their ranges: :data:`vawt_campaigns.schema.KEYS`, docs/campaigns.md.

Cases are the Cartesian product of the matrix values, in the order of the file; a case's name
is made from its values (``U08.0_s1``, then ``Component.parameter-value`` for other keys), so
that the same file always gives the same names and a rerun finds its earlier results.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vawt.errors import InputError
from vawt.io.bundled import bundled_path, fmu_dir
from vawt_campaigns.loads import (
    IEC_TURBULENCE_CATEGORIES,
    IEC_WIND_CLASSES,
    iec_turbulence_intensity,
)
from vawt_campaigns.schema import (
    DISTRIBUTIONS,
    KEYS,
    MATRIX_NAMES,
    MAX_WIND_SPEED,
    TURBULENCE_MODELS,
    Checker,
    check_fmu_value,
    fmu_variable,
    is_parameter_key,
    system_value,
)


@dataclass(frozen=True)
class BoxSpec:
    """Everything a Mann box depends on: cases with equal specs share one box.

    Attributes
    ----------
    mean_wind_speed : float
        U [m/s].
    turbulence_intensity : float
        TI [-].
    length_scale, gamma : float
        Mann L [m] and Gamma [-].
    seed : int
    duration : float
        [s]: the box is at least U * duration long.
    turbine : str
        Turbine (name or file) whose swept surface sets the box's lateral and vertical extent.
    center_height : float
        Rotor-centre height [m]; 0: the turbine file's.
    ti_scaling : str
    high_frequency_compensation : int
    """

    mean_wind_speed: float
    turbulence_intensity: float
    length_scale: float
    gamma: float
    seed: int
    duration: float
    turbine: str
    center_height: float
    ti_scaling: str
    high_frequency_compensation: int

    @property
    def key(self) -> str:
        """Folder name of the box in the cache: readable values and a hash of all of them."""
        digest = hashlib.sha1(json.dumps(self.__dict__, sort_keys=True).encode()).hexdigest()
        return (f"U{self.mean_wind_speed:g}_TI{self.turbulence_intensity:.4g}_"
                f"L{self.length_scale:g}_G{self.gamma:g}_s{self.seed}_{digest[:10]}")


@dataclass(frozen=True)
class Case:
    """One co-simulation of the campaign.

    Attributes
    ----------
    name : str
        File name of its results (``cases/<name>.parquet``).
    values : tuple of (str, object)
        Its matrix values, in the order of the matrix keys.
    wind_speed : float
        [m/s].
    seed : int
    turbulence_intensity : float or None
        [-]; None without turbulence.
    parameters : tuple of (str, str, str, object)
        ``(component, parameter, FMI type, value)`` set in the case's system, besides the box.
    box : BoxSpec or None
    """

    name: str
    values: tuple
    wind_speed: float
    seed: int
    turbulence_intensity: float | None
    parameters: tuple
    box: BoxSpec | None

    def fingerprint(self, campaign: Campaign) -> str:
        """A hash of all that makes the case's time series: a stored result matches it or not."""
        text = json.dumps([self.parameters, self.box.__dict__ if self.box else None,
                           campaign.duration, campaign.step_size, list(campaign.channels),
                           str(campaign.system)], sort_keys=True, default=str)
        return hashlib.sha1(text.encode()).hexdigest()


@dataclass(frozen=True)
class Fatigue:
    """Fatigue settings (see :mod:`vawt_campaigns.loads`)."""

    wohler_exponents: dict = field(default_factory=dict)
    equivalent_frequency: float = 1.0
    reference_cycles: float | None = None
    lifetime_years: float = 20.0
    distribution: str = "rayleigh"
    scale: float = 0.0
    shape: float = 2.0
    bin_width: float | None = None


@dataclass(frozen=True)
class Campaign:
    """A validated campaign file.

    Attributes
    ----------
    name : str
    source : pathlib.Path
        The campaign file.
    system : pathlib.Path
        The SSP system (folder or ``.ssd``).
    duration, transient, step_size : float
        [s].
    channels : tuple of str
    power_channel : str or None
    rotor_component : str
    matrix_keys : tuple of str
    cases : tuple of Case
    fatigue : Fatigue
    box_cache : pathlib.Path or None
        None: ``OUT/boxes``.
    allowed_failures : int
    description : str
    units : dict
        channel -> unit as its FMU declares it.
    """

    name: str
    source: Path
    system: Path
    duration: float
    transient: float
    step_size: float
    channels: tuple
    power_channel: str | None
    rotor_component: str
    matrix_keys: tuple
    cases: tuple
    fatigue: Fatigue
    box_cache: Path | None
    allowed_failures: int
    description: str = ""
    units: dict = field(default_factory=dict)


def read_campaign_file(path) -> dict:
    """The raw tables of a campaign file (a path, or the name of a bundled campaign)."""
    source = bundled_path("campaigns", path)
    if source.is_dir():
        raise InputError(source, None, "is a folder, not a campaign file")
    if not source.is_file():
        raise InputError(path, None, "no such campaign file (a path, or a bundled campaign: "
                         "dlc12_quick, dlc12_130m)")
    try:
        return source, tomllib.loads(source.read_text())
    except tomllib.TOMLDecodeError as err:
        raise InputError(source, None, f"not valid TOML ({err})") from None


def _system_path(source: Path, text: str) -> Path:
    for candidate in (source.parent / text, bundled_path("systems", text)):
        if candidate.is_dir() or (candidate.is_file() and candidate.suffix == ".ssd"):
            return candidate.resolve()
    raise InputError(source, "campaign.system",
                     f"{text!r}: no such system folder or .ssd (relative to the campaign file) "
                     "nor a bundled system (floating_vawt, floating_vawt_waves)")


def _fmu_parameters(source: Path, system: Path, duration: float, step_size):
    """Plan the system once (its FMUs' variables, its .ssv values): errors name campaign.system."""
    from vawt_cosim.checks import plan_run
    from vawt_cosim.errors import SystemDescriptionError
    from vawt_cosim.ssp import load_system

    try:
        return plan_run(load_system(system, (fmu_dir(),)), duration, step_size, "jacobi", None,
                        None, None)
    except SystemDescriptionError as err:
        hint = " (build the FMUs: vawt build-fmus)" if "does not exist" in str(err) else ""
        raise InputError(source, "campaign.system", f"{system}: {err}{hint}") from None


def _format(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def case_name(values) -> str:
    """File-safe case name from ``(key, value)`` pairs: ``U08.0_s1_SurgePlatform.mass-5e+06``."""
    parts = []
    for key, value in values:
        if key == "wind_speed":
            parts.append(f"U{value:04.1f}")
        elif key == "seed":
            parts.append(f"s{value}")
        elif key == "turbulence_intensity":
            parts.append(f"TI{value:g}")
        else:
            parts.append(f"{key}-{_format(value)}".replace("/", "_").replace(" ", "_"))
    return "_".join(parts)


def _campaign_table(source, raw):
    check = Checker(source, raw.get("campaign", {}), "campaign.")
    check.unknown(list(KEYS["campaign"]))
    for key, (required, _) in KEYS["campaign"].items():
        if required and key not in check.table:
            check.fail(key, f"required: {KEYS['campaign'][key][1]}")
    system = _system_path(source, check.text("system", required=True))
    duration = check.number("duration", required=True, low=0.0, low_open=True)
    transient = check.number("transient", 0.0, low=0.0)
    if transient >= duration:
        check.fail("transient", f"{transient:g} s must be shorter than duration {duration:g} s")
    step = check.number("step_size", None, low=0.0, low_open=True)
    if step is not None:
        n = duration / step
        if abs(n - round(n)) > 1e-9 * n:
            check.fail("step_size", f"{step:g} s must divide duration {duration:g} s")
    channels = check.table["channels"]
    if not isinstance(channels, list) or not channels:
        check.fail("channels", "a non-empty list of Component.variable outputs")
    if len(set(channels)) != len(channels):
        check.fail("channels", "channels repeated")
    return check, system, duration, transient, step, channels


def _check_channels(check: Checker, plan, channels, power):
    outputs = {v.key for comp in plan.variables.values() for v in comp.values()
               if v.causality == "output" and v.type in ("Real", "Integer", "Boolean")}
    for key in channels + ([power] if power else []):
        if not isinstance(key, str) or key not in outputs:
            check.fail("channels" if key in channels else "power_channel",
                       f"{key!r} is no output of the system's FMUs (outputs: "
                       f"{', '.join(sorted(outputs))})")


def _fatigue(source, raw, channels, wind_speeds):
    check = Checker(source, raw.get("fatigue", {}), "fatigue.")
    check.unknown(list(KEYS["fatigue"]))
    exponents = check.table.get("wohler_exponent", {})
    if not isinstance(exponents, dict):
        check.fail("wohler_exponent", "a table channel -> Wohler exponent")
    wohler = {}
    for key, value in exponents.items():
        if key not in channels:
            check.fail(f"wohler_exponent.{key}", f"not a recorded channel (campaign.channels: "
                       f"{', '.join(channels)})")
        wohler[key] = check.check_number(f"wohler_exponent.{key}", value, 0.0, 50.0, True)
    distribution = check.text("distribution", "rayleigh", DISTRIBUTIONS)
    if distribution == "rayleigh":
        for key in ("scale", "shape"):
            if key in check.table:
                check.fail(key, "only with distribution = 'weibull'")
        if "iec_class" in check.table and "mean_wind_speed" in check.table:
            check.fail("iec_class", "give iec_class or mean_wind_speed, not both")
        iec = check.text("iec_class", None, tuple(IEC_WIND_CLASSES))
        mean = IEC_WIND_CLASSES[iec] if iec else check.number(
            "mean_wind_speed", 10.0, 0.0, MAX_WIND_SPEED, True)
        from vawt_campaigns.loads import rayleigh_scale

        scale, shape = rayleigh_scale(mean), 2.0
    else:
        for key in ("mean_wind_speed", "iec_class"):
            if key in check.table:
                check.fail(key, "only with distribution = 'rayleigh'")
        scale = check.number("scale", required=True, low=0.0, low_open=True)
        shape = check.number("shape", required=True, low=0.0, high=20.0, low_open=True)
    width = check.number("bin_width", None, 0.0, MAX_WIND_SPEED, True)
    if width is None and len(wind_speeds) < 2:
        check.fail("bin_width", "required with a single wind speed")
    return Fatigue(
        wohler, check.number("equivalent_frequency", 1.0, 0.0, low_open=True),
        check.number("reference_cycles", None, 0.0, low_open=True),
        check.number("lifetime", 20.0, 0.0, 200.0, True), distribution, scale, shape, width)


def _turbulence(source, raw):
    check = Checker(source, raw.get("turbulence", {}), "turbulence.")
    check.unknown(list(KEYS["turbulence"]))
    model = check.text("model", "mann", TURBULENCE_MODELS)
    if "category" in check.table and "turbulence_intensity" in check.table:
        check.fail("category", "give category or turbulence_intensity, not both")
    settings = dict(
        model=model,
        category=check.text("category", None, tuple(IEC_TURBULENCE_CATEGORIES)),
        turbulence_intensity=check.number("turbulence_intensity", None, 0.0, 1.0, True),
        length_scale=check.number("length_scale", 33.6, 0.0, 1000.0, True),
        gamma=check.number("gamma", 3.9, 0.0, 10.0),
        ti_scaling=check.text("ti_scaling", "spectrum", ("spectrum", "box")),
        high_frequency_compensation=check.number("high_frequency_compensation", 1, 0, 2,
                                                 integer=True),
    )
    cache = check.text("cache", None)
    settings["cache"] = None if cache is None else (source.parent / cache).resolve()
    return check, settings


def _matrix(source, raw, plan):
    check = Checker(source, raw.get("matrix", {}), "matrix.")
    check.unknown(list(MATRIX_NAMES), is_parameter_key)
    if "wind_speed" not in check.table:
        check.fail("wind_speed", "required: the mean wind speeds [m/s]")
    axes = {}
    for key in check.table:
        if key == "wind_speed":
            axes[key] = check.values(key, lambda k, v: check.check_number(
                k, v, 0.0, MAX_WIND_SPEED, True))
        elif key == "seed":
            axes[key] = check.values(key, lambda k, v: check.check_number(
                k, v, 0, 2**31 - 1, integer=True))
        elif key == "turbulence_intensity":
            axes[key] = check.values(key, lambda k, v: check.check_number(k, v, 0.0, 1.0, True))
        elif key == "length_scale":
            axes[key] = check.values(key, lambda k, v: check.check_number(k, v, 0.0, 1000.0, True))
        elif key == "gamma":
            axes[key] = check.values(key, lambda k, v: check.check_number(k, v, 0.0, 10.0))
        else:
            variable, md = fmu_variable(check, key, plan)
            axes[key] = check.values(key, lambda k, v, a=variable, b=md: check_fmu_value(
                check, k, a, b, v))
    axes.setdefault("seed", [1])
    return check, axes


def _wind_table(check: Checker, key: str, table: dict, variable, md):
    """A Real parameter that follows the wind speed: ``{wind_speed = [...], value = [...]}``."""
    if set(table) != {"wind_speed", "value"} or variable.type != "Real":
        check.fail(key, "a value, or for a Real parameter the table {wind_speed = [..], "
                   "value = [..]} (linear in the case's wind speed, held outside)")
    winds, values = table["wind_speed"], table["value"]
    if not (isinstance(winds, list) and isinstance(values, list) and winds
            and len(winds) == len(values)):
        check.fail(key, "wind_speed and value must be lists of the same, non-zero length")
    winds = [check.check_number(f"{key}.wind_speed", w, 0.0, MAX_WIND_SPEED) for w in winds]
    if any(b <= a for a, b in zip(winds, winds[1:], strict=False)):
        check.fail(f"{key}.wind_speed", "must increase strictly")
    values = [check_fmu_value(check, f"{key}.value", variable, md, v) for v in values]
    return ("wind_table", tuple(winds), tuple(values))


def _fixed_parameters(source, raw, plan, matrix_keys):
    check = Checker(source, raw.get("parameters", {}), "parameters.")
    check.unknown([], is_parameter_key)
    fixed = {}
    for key, value in check.table.items():
        if key in matrix_keys:
            check.fail(key, "also a matrix key: give it in one table only")
        variable, md = fmu_variable(check, key, plan)
        if isinstance(value, dict):
            fixed[key] = (variable.type, _wind_table(check, key, value, variable, md))
        else:
            fixed[key] = (variable.type, check_fmu_value(check, key, variable, md, value))
    return fixed


def _value_at(value, wind_speed: float):
    if isinstance(value, tuple) and value and value[0] == "wind_table":
        return float(np.interp(wind_speed, value[1], value[2]))
    return value


def _case_turbulence_intensity(values, turbulence, check):
    if turbulence["model"] == "none":
        return None
    if "turbulence_intensity" in values:
        return values["turbulence_intensity"]
    if turbulence["turbulence_intensity"] is not None:
        return turbulence["turbulence_intensity"]
    if turbulence["category"] is None:
        check.fail("category", "give the IEC category (A+, A, B, C), turbulence_intensity, "
                   "matrix.turbulence_intensity, or model = 'none'")
    ref = IEC_TURBULENCE_CATEGORIES[turbulence["category"]]
    return float(iec_turbulence_intensity(values["wind_speed"], ref))


def _wiring(check: Checker, plan, rotor: str, wind: str, model: str):
    """Check that the components the campaign drives have the parameters it sets."""
    needed = [(wind, "wind_component", ("mode", "wind_speed_start"))]
    if model == "mann":
        needed.append((rotor, "rotor_component", ("turbulence_file", "turbine",
                                                  "rotor_center_height")))
    for component, key, names in needed:
        have = plan.variables.get(component, {})
        missing = [n for n in names if n not in have or have[n].causality != "parameter"]
        if missing:
            check.fail(key, f"{component!r} must be a component with the parameters "
                       f"{', '.join(names)} (missing: {', '.join(missing)})")


def load_campaign(path) -> Campaign:
    """Read and validate a campaign file; expand its matrix into cases.

    Parameters
    ----------
    path : str or os.PathLike
        The campaign file, or the name of a bundled one (``dlc12_quick``).

    Returns
    -------
    Campaign

    Raises
    ------
    InputError
        For any problem, before anything runs: the message names the file and the key.
    """
    source, raw = read_campaign_file(path)
    top = Checker(source, raw, "")
    top.unknown(list(KEYS) + ["parameters"])
    for table in list(KEYS) + ["parameters"]:
        if not isinstance(raw.get(table, {}), dict):
            top.fail(table, "must be a table")
    check, system, duration, transient, step, channels = _campaign_table(source, raw)
    plan = _fmu_parameters(source, system, duration, step)
    step = plan.step_size
    power = check.text("power_channel", None)
    _check_channels(check, plan, channels, power)
    rotor = check.text("rotor_component", "VawtRotor")
    wind = check.text("wind_component", "WindSource")
    seed_keys = check.table.get("seed_parameters", [])
    if not isinstance(seed_keys, list):
        check.fail("seed_parameters", "a list of Component.parameter")
    for key in seed_keys:
        if not (isinstance(key, str) and is_parameter_key(key)):
            check.fail("seed_parameters", f"{key!r} is not Component.parameter")
        variable, _ = fmu_variable(check, key, plan)
        if variable.type != "Integer":
            check.fail("seed_parameters", f"{key} is a {variable.type}, not an Integer")
    tcheck, turbulence = _turbulence(source, raw)
    _wiring(check, plan, rotor, wind, turbulence["model"])
    mcheck, axes = _matrix(source, raw, plan)
    fixed = _fixed_parameters(source, raw, plan, axes)
    fatigue = _fatigue(source, raw, channels, axes["wind_speed"])
    keys = tuple(axes)
    cases = []
    for combo in itertools.product(*(axes[k] for k in keys)):
        values = dict(zip(keys, combo, strict=True))
        ti = _case_turbulence_intensity(values, turbulence, tcheck)
        params = {k: (t, _value_at(v, values["wind_speed"])) for k, (t, v) in fixed.items()}
        for key in keys:
            if key not in MATRIX_NAMES:
                params[key] = (plan.variables[key.split(".")[0]][key.split(".")[1]].type,
                               values[key])
        for key in seed_keys:
            params[key] = ("Integer", values["seed"])
        params[f"{wind}.mode"] = ("String", "constant")
        params[f"{wind}.wind_speed_start"] = ("Real", float(values["wind_speed"]))
        box = None
        if turbulence["model"] == "mann":
            def value(name, p=params):
                got = p.get(f"{rotor}.{name}")
                return got[1] if got else system_value(plan, rotor, name)

            box = BoxSpec(float(values["wind_speed"]), float(ti),
                          float(values.get("length_scale", turbulence["length_scale"])),
                          float(values.get("gamma", turbulence["gamma"])), int(values["seed"]),
                          duration,
                          str(value("turbine")), float(value("rotor_center_height") or 0.0),
                          turbulence["ti_scaling"], turbulence["high_frequency_compensation"])
        parameters = tuple((k.split(".")[0], k.split(".")[1], t, v)
                           for k, (t, v) in sorted(params.items()))
        cases.append(Case(case_name(list(values.items())), tuple(values.items()),
                          float(values["wind_speed"]), int(values["seed"]), ti, parameters, box))
    return Campaign(
        name=check.text("name", source.stem), source=source, system=system, duration=duration,
        transient=transient, step_size=step, channels=tuple(channels), power_channel=power,
        rotor_component=rotor, matrix_keys=keys, cases=tuple(cases), fatigue=fatigue,
        box_cache=turbulence["cache"],
        allowed_failures=check.number("allowed_failures", 3, 0, 100, integer=True),
        description=check.text("description", ""),
        units={key: plan.variables[key.split(".")[0]][key.split(".")[1]].unit
               for key in channels})
