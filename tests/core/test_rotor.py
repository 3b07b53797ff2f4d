"""The ghost-blade rotor: limits, convergence in N_c and dt, state handling, option values."""

import copy

import numpy as np
import pytest

from vawt.io.turbines import load_turbine
from vawt.performance import settle
from vawt.polars import lookup
from vawt.rotor import build_rotor, initial_state, step

OMEGA = 33.6 * 2 * np.pi / 60  # Sandia 17 m [rad/s]


@pytest.fixture(scope="module")
def sandia():
    return load_turbine("sandia17m")


def test_spinning_rotor_in_zero_wind_gives_only_drag_torque(sandia):
    model = build_rotor(sandia, nominal_wind_speed=0.0, nominal_rotor_speed=OMEGA)
    state = initial_state(model)
    for _ in range(300):
        state, out = step(model, state, 0.01, 0.0, OMEGA)
    blade = model.blade
    speed = OMEGA * blade.radius  # relative speed of an untwisted element without induction
    re = model.air_density * speed * blade.chord / model.dynamic_viscosity
    cd0 = lookup(sandia.polars["naca0012"], np.zeros_like(re), re)[1]
    drag = 0.5 * model.air_density * speed**2 * blade.chord * blade.length * cd0
    expected = -sandia.blades * np.sum(drag * blade.radius)
    # The bounded tangential induction (|V_i| <= 0.05 m/s against Omega r >= 3 m/s) changes
    # the relative speed by < 2 % at the innermost element, much less in the torque sum.
    assert out.aero_torque == pytest.approx(expected, rel=0.01)
    assert out.aero_torque < 0
    # No lift, so no net force: thrust and side force vanish against the drag scale.
    assert abs(out.thrust) < 1e-3 * np.sum(drag) and abs(out.side_force) < 1e-3 * np.sum(drag)


def test_parked_rotor_in_wind_is_finite(sandia):
    model = build_rotor(sandia, nominal_wind_speed=12.0, nominal_rotor_speed=0.0)
    state = initial_state(model, azimuth=0.3)
    for _ in range(500):
        state, out = step(model, state, 0.02, 12.0, 0.0)
        assert np.isfinite([out.thrust, out.side_force, out.aero_torque]).all()
    assert out.thrust > 0  # the wind pushes the parked rotor downwind
    for name in ("separation", "induced_velocity", "inflow_intermediate"):
        assert np.isfinite(getattr(state, name)).all()


@pytest.mark.parametrize("wind", [7.0, 14.0])
def test_loads_converge_with_columns_and_step(sandia, wind):
    def mean_loads(columns, dt):
        model = build_rotor(
            sandia, columns=columns, nominal_wind_speed=wind, nominal_rotor_speed=OMEGA
        )
        p = settle(model, wind, OMEGA, dt)
        assert p.converged
        return np.array([p.aero_torque, p.thrust])

    base = mean_loads(36, 0.01)
    fine_c = mean_loads(72, 0.01)
    fine_t = mean_loads(36, 0.005)
    print(
        f"\n{wind} m/s: N_c 36 vs 72: torque {base[0]:.1f} vs {fine_c[0]:.1f} N m, "
        f"thrust {base[1]:.1f} vs {fine_c[1]:.1f} N; dt vs dt/2: torque {fine_t[0]:.1f} N m"
    )
    # The azimuthal discretisation error of the force mapping is O(dpsi^2), the step error
    # O(Omega dt); measured differences are 0.4 % (N_c) and 0.35 % (dt): allow 1.5 %.
    np.testing.assert_allclose(base, fine_c, rtol=0.015)
    np.testing.assert_allclose(base, fine_t, rtol=0.015)


def test_surge_velocity_is_relative_wind(sandia):
    # A platform moving downwind at u sees the same flow as a fixed rotor in wind U - u.
    model = build_rotor(sandia, nominal_wind_speed=9.0, nominal_rotor_speed=OMEGA)
    a, b = initial_state(model), initial_state(model)
    for _ in range(200):
        a, out_a = step(model, a, 0.01, 9.0, OMEGA, surge_position=0.0, surge_velocity=1.5)
        b, out_b = step(model, b, 0.01, 7.5, OMEGA)
    assert out_a.thrust == out_b.thrust and out_a.aero_torque == out_b.aero_torque


def test_step_leaves_its_input_state_untouched(sandia):
    model = build_rotor(sandia)
    state = initial_state(model)
    for _ in range(20):
        state, _ = step(model, state, 0.01, 8.0, OMEGA)
    saved = copy.deepcopy(state)
    s1, o1 = step(model, state, 0.01, 8.0, OMEGA)
    for name in (
        "separation",
        "stall_flag",
        "inflow_intermediate",
        "induced_velocity",
        "quasi_steady_induced_velocity",
    ):
        np.testing.assert_array_equal(getattr(state, name), getattr(saved, name))
    s2, o2 = step(model, saved, 0.01, 8.0, OMEGA)  # same input, same output: a pure function
    assert o1.thrust == o2.thrust and o1.aero_torque == o2.aero_torque


@pytest.mark.parametrize("dynamic_stall", ["oye", "none"])
@pytest.mark.parametrize("scale", [0.05, 1.0, 20.0])
def test_every_option_value_runs(sandia, dynamic_stall, scale):
    model = build_rotor(sandia, dynamic_stall=dynamic_stall, inflow_time_scale=scale)
    state = initial_state(model)
    for _ in range(50):
        state, out = step(model, state, 0.01, 8.0, OMEGA)
    assert np.isfinite([out.thrust, out.aero_torque, out.induced_velocity_probe]).all()
    if dynamic_stall == "none":
        assert not state.separation.any()  # quasi-steady: no stall state


def test_time_scale_sets_the_induction_lag(sandia):
    # After a start from zero induction, the probe induction builds up faster with the
    # quasi-steady scale (x0.05) than dynamic (x1), and much slower with constant (x20).
    probes = {}
    for scale in (0.05, 1.0, 20.0):
        model = build_rotor(sandia, inflow_time_scale=scale)
        state = initial_state(model)
        for _ in range(100):  # 1 s, of the order of tau1 = 1.1 R / V = 1.1 s at 8 m/s
            state, out = step(model, state, 0.01, 8.0, OMEGA)
        probes[scale] = out.induced_velocity_probe
    assert probes[0.05] < probes[1.0] < probes[20.0] <= 0.0


def test_real_blades_carry_the_loads(sandia):
    # The rotor thrust is the sum over the real blades only: with N_b = 2 and N_c = 36 those
    # are blades 0 and 18 (pi apart).
    model = build_rotor(sandia)
    state = initial_state(model)
    for _ in range(100):
        state, out = step(model, state, 0.01, 8.0, OMEGA)
    assert list(model.real) == [0, 18]
    assert out.thrust == pytest.approx(out.blade_force[0][:, [0, 18]].sum(), rel=1e-12)


def test_settled_state_starts_without_the_induction_transient(sandia):
    from vawt.rotor import settled_state

    model = build_rotor(sandia, nominal_wind_speed=7.0, nominal_rotor_speed=OMEGA)
    reference = settle(model, 7.0, OMEGA, 0.01)  # revolution means once settled
    state = settled_state(model, 7.0, OMEGA, azimuth=0.0, time=5.0)
    assert state.time == 5.0 and state.azimuth == 0.0
    n = int(round(2 * np.pi / OMEGA / 0.01))
    dt = 2 * np.pi / OMEGA / n
    torque = []
    for _ in range(n):  # the very first revolution after the settled start
        state, out = step(model, state, dt, 7.0, OMEGA)
        torque.append(out.aero_torque)
    # Settled with the quasi-steady scale, continued with the dynamic one: in uniform flow the
    # periodic state hardly depends on the scale (0.05 % measured); a start from zero
    # induction is 30 % off in its first revolution.
    assert np.mean(torque) == pytest.approx(reference.aero_torque, rel=0.01)


def test_zero_step_gives_outputs_without_advancing(sandia):
    model = build_rotor(sandia)
    state = initial_state(model)
    for _ in range(30):
        state, _ = step(model, state, 0.01, 8.0, OMEGA)
    same, out = step(model, state, 0.0, 8.0, OMEGA)
    assert same.time == state.time and same.azimuth == state.azimuth
    np.testing.assert_array_equal(same.induced_velocity, state.induced_velocity)
    np.testing.assert_array_equal(same.separation, state.separation)  # exp(-0/tau) = 1
    assert np.isfinite([out.thrust, out.aero_torque]).all()


@pytest.mark.parametrize("dynamic_stall", ["oye", "beddoes_leishman"])
def test_direct_call_of_the_compiled_step_gives_the_dispatchers_result(sandia, dynamic_stall):
    # From a model's second step on, vawt.rotor calls the overload numba's dispatcher chose
    # directly; the dispatcher itself (with its type checks) must give the same outputs.
    from vawt import rotor

    model = build_rotor(sandia, rows=6, columns=8, dynamic_stall=dynamic_stall,
                        nominal_rotor_speed=OMEGA)
    state = initial_state(model)
    for _ in range(5):
        state, _ = step(model, state, 0.01, 8.0, OMEGA)
    assert id(model) in rotor._DIRECT_STEPS  # the direct path is the one under test
    direct = step(model, state, 0.01, 8.0, OMEGA)
    rotor._DIRECT_STEPS.pop(id(model))
    through_dispatcher = step(model, state, 0.01, 8.0, OMEGA)
    for a, b in zip(direct, through_dispatcher, strict=True):
        for name in a.__dataclass_fields__:
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_only_the_rotors_own_array_types_take_the_direct_call(sandia):
    # The direct call skips numba's typing, so any state array numba would type differently
    # (another dtype or layout, read-only, a subclass) must go through the dispatcher.
    from vawt import rotor

    model = build_rotor(sandia, rows=4, columns=4, nominal_rotor_speed=OMEGA)
    state, _ = step(model, initial_state(model), 0.01, 8.0, OMEGA)
    v0 = np.zeros((3, 4, 4))
    assert rotor._state_is_plain(state, v0)
    assert rotor._state_is_plain(initial_state(model), v0)
    frozen = state.separation.copy()
    frozen.flags.writeable = False
    others = {
        "separation": [frozen, np.asfortranarray(np.ones((4, 4))),
                       np.ones((4, 4), dtype=np.float32), np.ones((4, 4)).view(np.matrix),
                       np.ones((4, 8))[:, ::2], np.ones((4, 4), dtype=">f8")],
        "stall_flag": [np.zeros((4, 4), dtype=np.int16)],
        "stall_memory": [np.zeros((4, 4))],
    }
    for field, arrays in others.items():
        for array in arrays:
            changed = copy.copy(state)
            object.__setattr__(changed, field, array)
            assert not rotor._state_is_plain(changed, v0), (field, array.dtype, array.flags)
    assert not rotor._state_is_plain(state, np.zeros((3, 4, 4), dtype=np.float32))


def test_the_steps_records_are_those_of_their_constructors(sandia):
    # vawt.rotor.step builds RotorState and RotorOutputs without their generated __init__
    # (rotor._record): each must hold every field, in order, and stay frozen.
    import dataclasses

    model = build_rotor(sandia, rows=4, columns=4, nominal_rotor_speed=OMEGA)
    state = initial_state(model)
    for _ in range(3):
        state, out = step(model, state, 0.01, 8.0, OMEGA)
    for record in (state, out):
        cls = type(record)
        names = [f.name for f in dataclasses.fields(cls)]
        assert list(vars(record)) == names
        assert "__post_init__" not in vars(cls) and "__slots__" not in vars(cls)
        rebuilt = cls(**vars(record))
        assert all(getattr(rebuilt, n) is getattr(record, n) for n in names)
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(record, names[0], 0.0)


@pytest.mark.parametrize("variant", ["compiled", "python", "mean_wind_frame", "struts"])
def test_step_loads_are_the_steps_outputs(sandia, variant):
    # step_loads (the rotor FMU's step) is step without the output arrays: the same new state
    # and the same scalars, bit for bit, on the compiled path and on the Python path (a model
    # without the compiled stall rows), in the mean-wind frame and with struts and a column.
    import dataclasses

    from vawt import rotor

    turbine = load_turbine("rm2") if variant == "struts" else sandia
    frame = "mean_wind" if variant == "mean_wind_frame" else "fixed"
    model = build_rotor(turbine, rows=6, columns=12, rotor_frame=frame)
    compiled = model
    if variant == "python":
        model = dataclasses.replace(model, stall_rows=None)
    assert (model.drag is not None) == (variant == "struts")
    omega = 2.0 * OMEGA if variant == "struts" else OMEGA
    state = compiled_state = initial_state(model)
    for k in range(20):
        wind, x, v = 8.0 + 0.1 * k, 0.01 * k, 0.2 - 0.02 * k  # inputs that change every step
        full, out = step(model, state, 0.01, wind, omega, x, v)
        lean, loads = rotor.step_loads(model, state, 0.01, wind, omega, x, v)
        assert loads == tuple(getattr(out, name) for name in rotor.LOAD_NAMES)
        assert all(type(value) in (float, np.float64) for value in loads)
        for name in full.__dataclass_fields__:
            np.testing.assert_array_equal(getattr(lean, name), getattr(full, name),
                                          err_msg=name)
        state = full
        if variant == "python":  # the Python path is the compiled one, kernel by kernel
            compiled_state, reference = rotor.step_loads(compiled, compiled_state, 0.01, wind,
                                                         omega, x, v)
            # rtol: the same kernels, called one by one instead of inlined into one compiled
            # step, round differently (1e-15 relative measured after 50 steps)
            np.testing.assert_allclose(loads, reference, rtol=1e-12, atol=1e-12)
