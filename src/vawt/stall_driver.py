"""A dynamic-stall model on one airfoil in prescribed pitching motion (OpenFAST's UA driver).

The reduced-frequency mode of OpenFAST's UnsteadyAero driver (SimMod 1): the section pitches
sinusoidally, alpha_ref(t) = alpha_mean + A sin(2 pi f t), with pitch rate
theta' = 2 pi f A cos(2 pi f t), about the point at chord fraction x_p, in a uniform stream U.
A point at chord fraction x then moves normal to the chord with theta' c (x - x_p), so that the
section sees

    v_n(x) = U sin(alpha_ref) + theta' c (x - x_p),   v_t = U cos(alpha_ref),

the angle of attack at the quarter chord, alpha = atan2(v_n(1/4), v_t), and the relative speed at
the three-quarter chord, |V| = sqrt(v_n(3/4)^2 + v_t^2) (OpenFAST UA_Dvr_Subs, setUAinputsAlphaSim,
with OscillationAtMidChord and VelocityAt34). The frequency follows from the reduced frequency,
k = pi f c / U. The samples are t_n = n dt, dt = 1 / (f N) for N steps per cycle; the model
starts from its initial state (attached flow) and the sample at t_n is its output after n + 1
updates of length dt (so that the first sample, like OpenFAST's, is the model's first output).

References
----------
OpenFAST, modules/aerodyn/src/UA_Dvr_Subs.f90 (setUAinputsAlphaSim) and the r-test case
modules/unsteadyaero/ua_redfreq (UA2.dvr), Apache-2.0.
"""

import math
from dataclasses import dataclass

import numpy as np

from vawt.beddoes_leishman import MACH_LIMIT, SPEED_OF_SOUND
from vawt.dynamic_inflow import SMALL_VELOCITY
from vawt.dynamic_stall import MODELS
from vawt.errors import InputError
from vawt.polars import Polar, lookup
from vawt.rotor import STALL_TIME_FACTOR

#: Kinematic viscosity of air [m2/s] for the default Reynolds number (ISA sea level,
#: mu = 1.7894e-5 Pa s, rho = 1.225 kg/m3).
KINEMATIC_VISCOSITY = 1.7894e-5 / 1.225
#: Fewest steps per cycle accepted: below about 20 the cycle is not resolved.
MIN_STEPS_PER_CYCLE = 20


@dataclass(frozen=True)
class PitchingMotion:
    """The prescribed motion of :func:`run_pitching`.

    Parameters
    ----------
    alpha_mean, alpha_amplitude : float
        Mean and amplitude of the pitch angle alpha_ref [rad].
    reduced_frequency : float
        k = pi f c / U [-], > 0.
    chord : float
        c [m], > 0.
    speed : float
        Free-stream speed U [m/s], > 0.
    pitch_axis : float
        x_p, chord fraction from the leading edge of the pitch axis [-], in [0, 1].
    cycles, steps_per_cycle : int
        Cycles simulated (>= 1) and steps per cycle (>= 20).
    """

    alpha_mean: float
    alpha_amplitude: float
    reduced_frequency: float
    chord: float
    speed: float
    pitch_axis: float = 0.25
    cycles: int = 1
    steps_per_cycle: int = 60

    def __post_init__(self):
        src = "pitching motion"
        checks = (
            ("alpha_mean", abs(self.alpha_mean) <= math.pi, "must lie in [-180, 180] deg"),
            ("alpha_amplitude", 0.0 <= self.alpha_amplitude <= math.pi,
             "must lie in [0, 180] deg"),
            ("reduced_frequency", 0.0 < self.reduced_frequency < math.inf, "must be > 0"),
            ("chord", 0.0 < self.chord < math.inf, "must be > 0 m"),
            ("speed", 0.0 < self.speed < math.inf, "must be > 0 m/s"),
            ("pitch_axis", 0.0 <= self.pitch_axis <= 1.0,
             "must be a chord fraction in [0, 1]"),
        )
        for name, ok, allowed in checks:
            if not ok:  # also False for NaN
                raise InputError(src, name, f"{allowed}, got {getattr(self, name)}")
        if int(self.cycles) != self.cycles or self.cycles < 1:
            raise InputError(src, "cycles", f"must be an integer >= 1, got {self.cycles}")
        if int(self.steps_per_cycle) != self.steps_per_cycle or (
                self.steps_per_cycle < MIN_STEPS_PER_CYCLE):
            raise InputError(src, "steps_per_cycle", f"must be an integer >= "
                             f"{MIN_STEPS_PER_CYCLE}, got {self.steps_per_cycle}")

    @property
    def frequency(self):
        """f = k U / (pi c) [Hz]."""
        return self.reduced_frequency * self.speed / (math.pi * self.chord)

    @property
    def time_step(self):
        """dt = 1 / (f N) [s]."""
        return 1.0 / (self.frequency * self.steps_per_cycle)


def pitching_kinematics(motion: PitchingMotion):
    """Time, quarter-chord angle of attack and three-quarter-chord speed of the motion.

    Returns
    -------
    tuple of numpy.ndarray
        (t [s], alpha [rad] in (-pi, pi], |V| [m/s]), each of length cycles * steps_per_cycle.
    """
    n = np.arange(int(motion.cycles) * int(motion.steps_per_cycle))
    t = n * motion.time_step
    phase = 2.0 * np.pi * motion.frequency * t
    alpha_ref = motion.alpha_mean + motion.alpha_amplitude * np.sin(phase)
    rate = 2.0 * np.pi * motion.frequency * motion.alpha_amplitude * np.cos(phase)
    u, c, xp = motion.speed, motion.chord, motion.pitch_axis
    v_t = u * np.cos(alpha_ref)
    v_n_quarter = u * np.sin(alpha_ref) + rate * c * (0.25 - xp)
    v_n_three_quarter = u * np.sin(alpha_ref) + rate * c * (0.75 - xp)
    return t, np.arctan2(v_n_quarter, v_t), np.hypot(v_n_three_quarter, v_t)


@dataclass(frozen=True)
class PitchingRun:
    """Result of :func:`run_pitching`: one row per sample.

    Parameters
    ----------
    time, angle_of_attack, speed : numpy.ndarray
        t [s], quarter-chord alpha [rad], three-quarter-chord |V| [m/s].
    cl, cd, cm : numpy.ndarray
        The model's coefficients [-].
    """

    time: np.ndarray
    angle_of_attack: np.ndarray
    speed: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray


def run_pitching(polar: Polar, model: str, motion: PitchingMotion, reynolds=None, mach=None,
                 stop=None):
    """Run a dynamic-stall model of :data:`vawt.dynamic_stall.MODELS` through the motion.

    Parameters
    ----------
    polar : Polar
        The section.
    model : str
        A key of :data:`vawt.dynamic_stall.MODELS`.
    motion : PitchingMotion
        The prescribed motion.
    reynolds : float, optional
        Reynolds number of the polar look-ups and the model's constants; default U c / nu
        with the air of :data:`KINEMATIC_VISCOSITY`.
    mach : float, optional
        Mach number U / a of the free stream (``beddoes_leishman``: fixes the speed of sound);
        in (0, 0.3]; default U / 340.29 m/s.
    stop : object, optional
        Read after each step (its truth value); when true the run ends there and returns the
        steps so far (the command line's Ctrl-C flag).

    Returns
    -------
    PitchingRun
        Every step of the motion, or the steps up to the one after which ``stop`` was true.
    """
    if model not in MODELS:
        raise InputError("stall driver", "model", f"must be one of {sorted(MODELS)}, got {model!r}")
    re = motion.speed * motion.chord / KINEMATIC_VISCOSITY if reynolds is None else reynolds
    if not 0.0 < re < math.inf:
        raise InputError("stall driver", "reynolds", f"must be > 0, got {re}")
    m = motion.speed / SPEED_OF_SOUND if mach is None else mach
    if not 0.0 < m <= MACH_LIMIT:
        raise InputError("stall driver", "mach", f"must lie in (0, {MACH_LIMIT}], got {m}")
    t, alpha, speed = pitching_kinematics(motion)
    stall = MODELS[model]
    extra = {"speed_of_sound": motion.speed / m} if model == "beddoes_leishman" else {}
    params = stall.parameters({polar.name: polar}, (polar.name,), np.array([float(re)]),
                              chord=np.array([motion.chord]), **extra)
    s = np.zeros((1, 1))
    flag = np.zeros((1, 1), dtype=np.int8)
    memory = np.zeros((stall.memory, 1, 1))
    out = np.empty((t.size, 3))
    dt = motion.time_step
    for n in range(t.size):
        a = np.full((1, 1), alpha[n])
        v = np.full((1, 1), speed[n])
        cl_q, cd_q, cm_q = lookup(polar, a, np.full((1, 1), float(re)))
        tau = STALL_TIME_FACTOR * motion.chord / np.maximum(v, SMALL_VELOCITY)  # as the rotor
        s, flag, memory, cl, cd, cm = stall.update(params, s, flag, memory, a, v, cl_q, cd_q,
                                                   cm_q, tau, dt)
        out[n] = cl[0, 0], cd[0, 0], cm[0, 0]
        if stop is not None and stop:
            k = n + 1
            return PitchingRun(t[:k], alpha[:k], speed[:k], out[:k, 0], out[:k, 1], out[:k, 2])
    return PitchingRun(t, alpha, speed, out[:, 0], out[:, 1], out[:, 2])
