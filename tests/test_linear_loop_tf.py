"""The linear loop's own ``ss2tf`` against scipy's, and its ``polymul`` against numpy's: the same
numbers, bit for bit, on the loops the controllers fly (the transfer functions feed the margin checks
and the loop-shaping designs)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.signal import ss2tf as scipy_ss2tf

from auv_rnf_controller.linear_loop import plant, polymul, ss2tf
from auv_vehicles.params import load_params


def _random_system(seed: int, n: int, outputs: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, n)), rng.normal(size=(n, 1)), rng.normal(size=(outputs, n))


@pytest.mark.parametrize("seed, n, outputs", [(1, 1, 1), (2, 3, 2), (3, 4, 3), (4, 6, 1)])
def test_ss2tf_is_scipys_bit_for_bit(seed, n, outputs):
    A, B, C = _random_system(seed, n, outputs)
    num, den = ss2tf(A, B, C)
    want_num, want_den = scipy_ss2tf(A, B, C, np.zeros((outputs, 1)))
    np.testing.assert_array_equal(den, want_den)
    np.testing.assert_array_equal(num, want_num)


_COEFFICIENTS = st.lists(st.one_of(st.just(0.0), st.floats(-1e6, 1e6, allow_nan=False)), min_size=0, max_size=7)


@given(_COEFFICIENTS, _COEFFICIENTS)
def test_polymul_is_numpys_bit_for_bit(a, b):
    """Leading zeros (trimmed by numpy), empty and all-zero polynomials included."""
    want = np.polymul(np.array(a, dtype=float), np.array(b, dtype=float))
    got = polymul(np.array(a, dtype=float), np.array(b, dtype=float))
    assert got.dtype == want.dtype
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(polymul(a, b), want)


@pytest.mark.parametrize("vehicle", ["paper", "remus100"])
@pytest.mark.parametrize("channel", ["yaw", "pitch", "depth"])
def test_the_loop_plants_are_a_first_order_servo_times_the_plane(vehicle, channel):
    """A closed form independent of ss2tf: from the command to the fin angle each loop is the
    servo's exact discretisation, (1 − a) / (z − a) with a = e^(−h/T), and its pole is one of the
    loop's."""
    p = load_params(vehicle)
    h = 0.05
    a = np.exp(-h / p.fins.time_constant)
    loop = plant(p, channel, h)
    z = np.exp(1j * np.linspace(0.01, np.pi, 50))
    np.testing.assert_allclose(np.polyval(loop.fin_num, z) / np.polyval(loop.den, z), (1.0 - a) / (z - a),
                               rtol=1e-8)
    assert abs(np.polyval(loop.den, a)) < 1e-9
