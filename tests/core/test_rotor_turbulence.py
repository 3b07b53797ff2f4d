"""The rotor in a turbulence box: a uniform box is uniform inflow; the field is frozen."""

import numpy as np
import pytest

from vawt.errors import InputError
from vawt.io.turbines import load_turbine
from vawt.rotor import build_rotor, initial_state, step
from vawt.rotor_wind import rotor_mean_wind_speed
from vawt.turbulence import TurbulenceBox, uniform_box
from vawt.wind import incoming_surface, incoming_velocity

OMEGA = 33.6 * 2 * np.pi / 60


@pytest.fixture(scope="module")
def sandia():
    return load_turbine("sandia17m")


def test_uniform_box_gives_exactly_the_uniform_result(sandia):
    box = uniform_box(64, 16, 16, 2.0, 2.0, 2.0, 8.0, y0=-15.0, z0=0.0)
    plain = build_rotor(sandia)
    boxed = build_rotor(sandia, field=box, rotor_center_height=13.0)
    a, b = initial_state(plain), initial_state(boxed)
    for _ in range(150):
        a, out_a = step(plain, a, 0.01, 8.0, OMEGA, 0.3, 0.1)
        b, out_b = step(boxed, b, 0.01, 8.0, OMEGA, 0.3, 0.1)
    # Zero fluctuations added to the same mean: bit-identical loads.
    assert out_a.thrust == out_b.thrust
    assert out_a.aero_torque == out_b.aero_torque
    np.testing.assert_array_equal(a.induced_velocity, b.induced_velocity)


def _random_box(seed=3):
    rng = np.random.default_rng(seed)
    shape = (32, 12, 12)
    u, v, w = (rng.normal(size=shape).astype(np.float32) for _ in range(3))
    return TurbulenceBox(u, v, w, 3.0, 2.0, 2.0, 8.0, -11.0, 2.0, "random")


def test_rotor_carried_with_the_wind_sees_a_frozen_field():
    box = _random_box()
    points = np.array([[-3.0, 0.5, 2.0], [1.0, -2.0, 4.5], [0.0, 0.0, 0.0]]).T  # rotor frame
    seen = []
    for t in np.linspace(0.0, 7.3, 11):
        # The platform drifts downwind at the mean wind speed: surge_position = U t.
        v = incoming_velocity(box, points, t, 8.0, 8.0 * t, center_height=13.0)
        seen.append(v)
    for v in seen[1:]:
        # Same box point at every time: identical up to the float32 rounding of the index.
        np.testing.assert_allclose(v, seen[0], atol=1e-5)
    still = incoming_velocity(box, points, 1.0, 8.0, 0.0, center_height=13.0)
    assert np.abs(still - seen[0]).max() > 0.1  # a fixed rotor sees it change


def test_rotor_runs_in_a_random_box(sandia):
    box = _random_box()
    model = build_rotor(sandia, field=box, rotor_center_height=13.0)
    state = initial_state(model)
    thrust = []
    for _ in range(200):
        state, out = step(model, state, 0.01, 8.0, OMEGA)
        thrust.append(out.thrust)
    assert np.isfinite(thrust).all()


def test_elements_outside_the_box_are_an_error(sandia):
    box = _random_box()  # heights 2..24 m; the 17 m rotor centred at 13 m fits, at 3 m not
    model = build_rotor(sandia, field=box, rotor_center_height=3.0)
    with pytest.raises(ValueError, match="outside the box"):
        step(model, initial_state(model), 0.01, 8.0, OMEGA)


def test_sampling_into_the_surface_columns_is_the_checked_sampling_bit_for_bit(sandia):
    # vawt.wind.incoming_surface (one compiled pass: sample, scatter, mean) against
    # incoming_velocity on the same points, for several times and surge positions.
    box = _random_box()
    model = build_rotor(sandia, field=box, rotor_center_height=13.0)
    points, columns = model.sampled_centroid, model.sampled
    for t, surge in ((0.0, 0.0), (1.37, 0.31), (55.5, -1.2)):
        out = np.full((3, model.rows, model.columns), np.nan)
        mean = incoming_surface(box, points, columns, model.frontal_weights, t, 8.0, surge,
                                13.0, out)
        expected = incoming_velocity(box, points, t, 8.0, surge, center_height=13.0)
        np.testing.assert_array_equal(out[:, :, columns], expected)
        others = np.setdiff1d(np.arange(model.columns), columns)
        assert np.isnan(out[:, :, others]).all()  # the downwind columns are left alone
        # The frontal-area mean from the checked samples, summed in another order (a dot
        # product): equal within a few ulp of 8 m/s.
        weights = model.frontal_weights
        assert mean == pytest.approx(float(np.sum(expected[0] * weights)), abs=1e-13)
        assert mean == rotor_mean_wind_speed(model, t, 8.0, surge)  # the same sum, exactly


def test_sampling_outside_the_box_names_the_box_and_the_range(sandia):
    box = _random_box()
    model = build_rotor(sandia, field=box, rotor_center_height=13.0)
    out = np.empty((3, model.rows, model.columns))
    with pytest.raises(InputError, match=r"turbulence box random.*height z from"):
        incoming_surface(box, model.sampled_centroid, model.sampled, model.frontal_weights,
                         0.0, 8.0, 0.0, 40.0, out)  # the rotor 27 m higher: above the box
