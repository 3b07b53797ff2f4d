"""Beddoes-Leishman (González) against the OpenFAST baseline, through +-180 deg, sign changes."""

import copy
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

from vawt.beddoes_leishman import (
    MEMORY_NAMES,
    MEMORY_SIZE,
    beddoes_leishman_parameters,
    beddoes_leishman_update,
)
from vawt.dynamic_stall import MODELS
from vawt.io.section import load_section
from vawt.io.turbines import load_turbine
from vawt.polars import AirfoilTable, build_polar, lookup
from vawt.rotor import build_rotor, initial_state, step
from vawt.stall_driver import PitchingMotion, pitching_kinematics, run_pitching

DATA = Path(__file__).parent.parent / "data" / "openfast_ua_redfreq"
#: The ua_redfreq case (UA2.dvr): U, c, 1 Hz, speed of sound, Re.
U, CHORD, FREQ, SOUND, RE = 40.0, 3.5, 1.0, 340.29, 1.0e6
MOTION = PitchingMotion(
    alpha_mean=math.radians(7.5), alpha_amplitude=math.radians(2.0),
    reduced_frequency=math.pi * FREQ * CHORD / U,  # k = pi f c / U (definition)
    chord=CHORD, speed=U, pitch_axis=0.5, cycles=1, steps_per_cycle=60,
)


@pytest.fixture(scope="module")
def du21():
    return load_section(DATA / "DU21_A17.dat")


@pytest.fixture(scope="module")
def baseline():
    """Time, Alpha [deg], Vrel, Cn, Cc, Cl, Cd, Cm of OpenFAST's UA2.out (one cycle)."""
    return np.loadtxt(DATA / "UA2_ua_redfreq_BL-Gonzalez_cols1-8.txt")


def test_driver_kinematics_match_openfast(baseline):
    t, alpha, speed = pitching_kinematics(MOTION)
    # The baseline prints 6 significant figures: 1e-5 deg and 1e-4 m/s cover its rounding.
    np.testing.assert_allclose(t, baseline[:, 0], atol=1e-6)
    np.testing.assert_allclose(np.degrees(alpha), baseline[:, 1], atol=1e-5)
    np.testing.assert_allclose(speed, baseline[:, 2], atol=1e-4)


def test_gonzalez_through_the_driver_matches_the_openfast_baseline(du21, baseline):
    run = run_pitching(du21, "beddoes_leishman", MOTION, reynolds=RE, mach=U / SOUND)
    cl, cd, cm = baseline[:, 5], baseline[:, 6], baseline[:, 7]
    rms = {k: float(np.sqrt(np.mean((getattr(run, k) - ref) ** 2)))
           for k, ref in (("cl", cl), ("cd", cd), ("cm", cm))}
    assert rms["cl"] < 0.05  # the acceptance figure
    # The same discrete recurrences as OpenFAST: what is left is the baseline's print rounding
    # (6 significant figures: 1e-5 on C_L ~ 1.3, 1e-7 on C_D ~ 0.01, 1e-6 on C_M ~ 0.1), plus
    # its 5e-6 deg rounding of alpha (dC_L/dalpha ~ 6/rad: 5e-7).
    assert rms["cl"] < 1e-5 and np.max(np.abs(run.cl - cl)) < 2e-5, rms
    assert rms["cd"] < 1e-7 and np.max(np.abs(run.cd - cd)) < 2e-7, rms
    assert rms["cm"] < 1e-6 and np.max(np.abs(run.cm - cm)) < 2e-6, rms
    # The loop differs from the static polar (else this could pass with the model off).
    static = lookup(du21, run.angle_of_attack, np.full(60, RE))[0]
    assert np.max(np.abs(run.cl - static)) > 0.1


def _symmetric_section():
    """An odd-lift, even-drag, odd-moment section (NACA 0018 at Re 1e6, mirrored)."""
    naca = load_turbine("merz2012_130m").polars["naca0018"]
    grid = np.radians(np.arange(0.0, 180.01, 0.5))
    cl, cd, cm = lookup(naca, grid, np.full(grid.shape, 1e6))
    cm = -0.05 * np.sin(grid) * (grid > np.radians(10))  # a moment that changes with stall
    alpha = np.concatenate([-grid[:0:-1], grid])
    table = AirfoilTable(
        1e6, alpha, np.concatenate([-cl[:0:-1], cl]), np.concatenate([cd[:0:-1], cd]),
        np.concatenate([-cm[:0:-1], cm]),
        unsteady={"alpha0": 0.0, "C_nalpha": 6.3, "Cn1": 1.2, "Cn2": -1.2, "Cd0": float(cd[0]),
                  "Cm0": 0.0},
    )
    return build_polar("sym", "symmetric section", [table], np.inf)


def _blade_pass(polar, tsr, revolutions=3, steps=360, sign=1.0):
    """Angle of attack and speed of a VAWT blade in uniform flow: alpha = atan2(sin, tsr + cos)."""
    psi = np.arange(revolutions * steps) * 2 * np.pi / steps
    alpha = sign * np.arctan2(np.sin(psi), tsr + np.cos(psi))
    speed = 10.0 * np.hypot(np.sin(psi), tsr + np.cos(psi))
    chord, omega = 0.5, tsr * 10.0 / 5.0  # R = 5 m
    dt = 2 * np.pi / (omega * steps)
    p = beddoes_leishman_parameters({polar.name: polar}, (polar.name,), np.array([1e6]),
                                    chord=np.array([chord]))
    s, flag, mem = np.zeros((1, 1)), np.zeros((1, 1), np.int8), np.zeros((MEMORY_SIZE, 1, 1))
    out, static = [], []
    for a, v in zip(alpha, speed, strict=True):
        a2, v2 = np.full((1, 1), a), np.full((1, 1), v)
        q = lookup(polar, a2, np.full((1, 1), 1e6))
        s, flag, mem, cl, cd, cm = beddoes_leishman_update(p, s, flag, mem, a2, v2, *q, None, dt)
        out.append((cl[0, 0], cd[0, 0], cm[0, 0]))
        static.append(q[:, 0, 0])
    return alpha, np.array(out), np.array(static), p


def test_sign_changes_on_a_symmetric_section_give_mirrored_loads():
    # Fast sign changes of the upwind/downwind passes (TSR 2.5: alpha +-24 deg, into stall on
    # both sides). For a symmetric section the mirrored motion must give -C_L, C_D, -C_M: the
    # vortex lift acts in negative stall too (deviation 1; OpenFAST's C_n^v >= 0 breaks this).
    polar = _symmetric_section()
    alpha, up, static, _ = _blade_pass(polar, 2.5)
    _, down, _, _ = _blade_pass(polar, 2.5, sign=-1.0)
    assert alpha.max() > math.radians(20) and alpha.min() < -math.radians(20)
    # Round-off of the mirrored table look-ups only (the grid is symmetric to 1e-16 rad).
    np.testing.assert_allclose(down[:, 0], -up[:, 0], atol=1e-9)
    np.testing.assert_allclose(down[:, 1], up[:, 1], atol=1e-9)
    np.testing.assert_allclose(down[:, 2], -up[:, 2], atol=1e-9)
    # Dynamic stall did act on both sides: a lift overshoot beyond the static one, both signs.
    assert up[:, 0].max() > static[:, 0].max() + 0.1
    assert up[:, 0].min() < static[:, 0].min() - 0.1


def test_reverse_flow_through_180_deg(du21):
    # TSR 0.6: the blade sees reverse flow, alpha runs through +-180 deg twice a revolution.
    alpha, out, static, p = _blade_pass(du21, 0.6, revolutions=3)
    assert np.isfinite(out).all()
    assert np.abs(alpha).max() > math.radians(179)
    cut = p.value("UACutout")[0]
    beyond = np.abs(alpha) >= cut
    # Beyond the cut-out (45 deg) the coefficients are the static ones exactly.
    np.testing.assert_array_equal(out[beyond], static[beyond])
    # The chain restarts beyond the cut-out (deviation 2): each revolution repeats the last,
    # so nothing of the +-180 deg wrap is remembered (to the round-off of sin/cos of
    # psi + 2 pi k against psi, 1e-14).
    n = 360
    np.testing.assert_allclose(out[n:2 * n], out[2 * n:], rtol=0, atol=1e-12)
    # Continuous at the blend into the static polar: no step larger than the static
    # polar's own steepest step plus the dynamic increment's (1 deg per step here).
    jump = np.max(np.abs(np.diff(out[:, 0])))
    assert jump < 2.0 * np.max(np.abs(np.diff(static[:, 0]))) + 0.05, jump
    # and the model was active inside the cut-out (else the test could not fail).
    inside = ~beyond
    assert np.max(np.abs(out[inside, 0] - static[inside, 0])) > 0.05


def test_zero_step_returns_the_last_coefficients(du21):
    p = beddoes_leishman_parameters({du21.name: du21}, (du21.name,), np.array([RE]),
                                    chord=np.array([CHORD]))
    a, v = np.full((1, 1), 0.15), np.full((1, 1), 40.0)
    q = lookup(du21, a, np.full((1, 1), RE))
    s, flag, mem = np.zeros((1, 1)), np.zeros((1, 1), np.int8), np.zeros((MEMORY_SIZE, 1, 1))
    for k in range(5):
        a = np.full((1, 1), 0.15 + 0.01 * k)
        q = lookup(du21, a, np.full((1, 1), RE))
        s, flag, mem, cl, cd, cm = beddoes_leishman_update(p, s, flag, mem, a, v, *q, None, 0.01)
    s2, flag2, mem2, cl2, cd2, cm2 = beddoes_leishman_update(p, s, flag, mem, a, v, *q, None, 0.0)
    np.testing.assert_array_equal(mem2, mem)
    assert (cl2, cd2, cm2) == (cl, cd, cm)
    assert flag.all() and MEMORY_NAMES[-3:] == ("cl", "cd", "cm")


def test_elements_are_independent_across_blocks_and_rows(du21):
    """Each element of a (2, 70) array, more than one block of the chain's loop (64), with angles
    through +-180 deg, the blend bands and low speeds, steps as it does alone: the memory stored
    by channel and the blocks must not mix elements. Bit for bit: the same operations per element
    (no fused multiply-adds), whether an element falls in a vector or in the scalar remainder."""
    rows, nc = 2, 70
    p = beddoes_leishman_parameters({du21.name: du21}, (du21.name,) * rows, np.full(rows, RE),
                                    chord=np.array([CHORD, 0.5 * CHORD]))
    rng = np.random.default_rng(12)
    base = rng.uniform(-np.pi, np.pi, (rows, nc))
    base[0, :6] = np.radians([41.0, 43.0, 44.5, -42.0, 179.0, -179.5])  # blend band, wrap
    speed = rng.uniform(0.0, 60.0, (rows, nc))
    speed[1, :4] = [0.005, 0.3, 0.9, 1.5]  # below, in and above the low-speed blend band
    s, flag, mem = np.zeros((rows, nc)), np.zeros((rows, nc), np.int8), np.zeros(
        (MEMORY_SIZE, rows, nc))
    alone = {(i, b): (np.zeros((1, 1)), np.zeros((1, 1), np.int8), np.zeros((MEMORY_SIZE, 1, 1)))
             for i in range(rows) for b in range(nc)}
    for k in range(4):
        a = base + 0.05 * k * np.sin(base + k)
        a = np.where(a > np.pi, a - 2 * np.pi, a)
        q = lookup(du21, a, np.full(a.shape, RE))
        s, flag, mem, cl, cd, cm = beddoes_leishman_update(p, s, flag, mem, a, speed, *q, None,
                                                           0.01)
        for (i, b), (s1, f1, m1) in alone.items():
            p1 = type(p)(p.values[i:i + 1], p.tables[i:i + 1])
            one = (a[i:i + 1, b:b + 1], speed[i:i + 1, b:b + 1])
            q1 = tuple(x[i:i + 1, b:b + 1] for x in q)
            s1, f1, m1, cl1, cd1, cm1 = beddoes_leishman_update(p1, s1, f1, m1, *one, *q1, None,
                                                                0.01)
            alone[i, b] = (s1, f1, m1)
            assert (cl1[0, 0], cd1[0, 0], cm1[0, 0], s1[0, 0]) == (
                cl[i, b], cd[i, b], cm[i, b], s[i, b]), (k, i, b)
            np.testing.assert_array_equal(m1[:, 0, 0], mem[:, i, b])
    assert flag.all() and np.abs(mem).max() > 0


def test_a_memory_of_the_former_layout_is_refused(du21):
    """The memory is stored by channel, (MEMORY_SIZE, N_r, N_c); the former element-by-element
    layout (N_r, N_c, MEMORY_SIZE) must not be read as if it were the new one."""
    p = beddoes_leishman_parameters({du21.name: du21}, (du21.name,), np.array([RE]),
                                    chord=np.array([CHORD]))
    a, v = np.full((1, 3), 0.1), np.full((1, 3), 40.0)
    q = lookup(du21, a, np.full((1, 3), RE))
    with pytest.raises(ValueError, match="MEMORY_SIZE, N_r, N_c"):
        beddoes_leishman_update(p, np.zeros((1, 3)), np.ones((1, 3), np.int8),
                                np.zeros((1, 3, MEMORY_SIZE)), a, v, *q, None, 0.01)


def test_rotor_runs_with_beddoes_leishman_and_its_state_round_trips():
    turbine = load_turbine("sandia17m")
    model = build_rotor(turbine, dynamic_stall="beddoes_leishman", nominal_rotor_speed=3.52)
    state = initial_state(model)
    assert state.stall_memory.shape == (MEMORY_SIZE, model.rows, model.columns)
    for _ in range(40):
        state, out = step(model, state, 0.01, 7.0, 3.52)
    assert np.isfinite([out.thrust, out.aero_torque]).all()
    assert state.stall_flag.all() and np.abs(state.stall_memory).max() > 0
    # The FMU saves the state by deep copy; a pickled state continues identically too.
    for saved in (copy.deepcopy(state), pickle.loads(pickle.dumps(state))):
        a, out_a = step(model, state, 0.01, 7.5, 3.52)
        b, out_b = step(model, saved, 0.01, 7.5, 3.52)
        assert out_a.thrust == out_b.thrust and out_a.aero_torque == out_b.aero_torque
        np.testing.assert_array_equal(a.stall_memory, b.stall_memory)
    # B-L changes the loads against Oye (else the option would do nothing).
    oye = build_rotor(turbine, dynamic_stall="oye", nominal_rotor_speed=3.52)
    s_oye = initial_state(oye)
    for _ in range(40):
        s_oye, out_oye = step(oye, s_oye, 0.01, 7.0, 3.52)
    assert out_oye.aero_torque != out.aero_torque


def test_cactus_leishman_beddoes_fields_are_used():
    # The NACA 0018 file gives, at Re 4e4, a lift slope of 5.363 per rad and critical lift
    # coefficients +-0.7 (its lines 221-223); the zero-lift angle 0 comes from its header.
    polar = load_turbine("merz2012_130m").polars["naca0018"]
    p = beddoes_leishman_parameters({"f": polar}, ("f",), np.array([4e4]), chord=np.array([1.0]))
    assert p.value("C_nalpha")[0] == 5.363
    assert (p.value("Cn1")[0], p.value("Cn2")[0], p.value("alpha0")[0]) == (0.7, -0.7, 0.0)


def test_missing_moment_column_is_named(tmp_path):
    text = (DATA / "DU21_A17.dat").read_text().splitlines()
    k = next(i for i, line in enumerate(text) if "NumAlf" in line)
    rows = [" ".join(line.split()[:3]) if i > k and line.strip() and not line.startswith("!")
            else line for i, line in enumerate(text)]
    path = tmp_path / "no_cm.dat"
    path.write_text("\n".join(rows) + "\n")
    polar = load_section(path)
    assert not polar.has_moment
    with pytest.raises(ValueError) as err:
        MODELS["beddoes_leishman"].parameters({"a": polar}, ("a",), np.array([RE]),
                                              chord=np.array([1.0]))
    assert "no_cm.dat" in str(err.value) and "Cm" in str(err.value)
    # Oye needs no moment: the same polar works there.
    MODELS["oye"].parameters({"a": polar}, ("a",), np.array([RE]), chord=np.array([1.0]))


def test_no_ua_block_and_a_short_table_is_named(tmp_path):
    path = tmp_path / "short.dat"
    path.write_text(
        "Title: short\nThickness to Chord Ratio: 0.18\nZero Lift AOA (deg): 0.0\n"
        "Reverse Camber Direction: 0\n\nReynolds Number: 1e6\nAOA (deg) CL CD Cm25\n"
        "-180\t0\t0.02\t0\n-20\t-0.8\t0.2\t0\n0\t0\t0.01\t0\n20\t0.8\t0.2\t0\n180\t0\t0.02\t0\n"
    )
    polar = load_section(path)
    with pytest.raises(ValueError) as err:
        beddoes_leishman_parameters({"a": polar}, ("a",), np.array([1e6]), chord=np.array([1.0]))
    message = str(err.value)
    assert "short.dat" in message and "table 1" in message and "UA block" in message


