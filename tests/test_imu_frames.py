"""The ENU/FLU to NED/FRD rule of auv_graph.imu_frames, against references it does not share code
with: scipy's Rotation (its own quaternion algebra and Euler decomposition), MAVROS's own chain
(``NED_ENU_Q · q · AIRCRAFT_BASELINK_Q`` of its ftf, rebuilt with scipy), cases derived by hand
(heading north, east; nose up; starboard down), and the hydrostatic closed form; every refusal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from auv_graph.contract import step_ns
from auv_graph.imu_frames import (
    DEPTH_LIMITS,
    ENU_TO_NED,
    FLU_TO_FRD,
    Attitude,
    HeldDepth,
    OnePerPeriod,
    Position,
    Refusal,
    Refusals,
    attitude_from_imu,
    depth_from_position,
    depth_from_pressure,
    enu_quaternion,
    euler_zyx,
    frame_problem,
    frd_rates,
    ned_attitude,
    pressure_depth,
    quaternion,
    rates_from_imu,
    rotation_matrix,
)

NED_ENU_Q = Rotation.from_euler("ZYX", [math.pi / 2, 0.0, math.pi])
"""MAVROS's ftf ``quaternion_from_rpy(M_PI, 0.0, M_PI_2)``: Eigen's AngleAxis(yaw, Z)·(pitch, Y)·(roll, X)."""
AIRCRAFT_BASELINK_Q = Rotation.from_euler("ZYX", [0.0, 0.0, math.pi])
"""MAVROS's ftf ``quaternion_from_rpy(M_PI, 0.0, 0.0)``."""
GOOD_COV = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
"""MAVROS's orientation_covariance with its default orientation_stdev 1.0."""

angles = st.tuples(st.floats(-math.pi + 1e-6, math.pi - 1e-6),     # roll
                   st.floats(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3),  # pitch (away from gimbal lock)
                   st.floats(-math.pi + 1e-6, math.pi - 1e-6))     # yaw


def mavros_enu(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The sensor_msgs/Imu orientation (x, y, z, w) MAVROS publishes for an autopilot's NED/FRD attitude."""
    q_ned = Rotation.from_euler("ZYX", [yaw, pitch, roll])
    return (NED_ENU_Q * q_ned * AIRCRAFT_BASELINK_Q).as_quat()


def enu_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """An ENU/FLU orientation from REP-103 roll, pitch, yaw about FLU's axes (intrinsic Z-Y-X)."""
    return Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_quat()


def same_angle(a: float, b: float, tol: float = 1e-9) -> bool:
    return abs(math.remainder(a - b, 2 * math.pi)) < tol


def assert_attitude(att: Attitude, roll: float, pitch: float, yaw: float, tol: float = 1e-9) -> None:
    assert isinstance(att, Attitude), att
    assert same_angle(att.roll, roll, tol) and att.pitch == pytest.approx(pitch, abs=tol)
    assert same_angle(att.yaw, yaw, tol), att


@pytest.mark.parametrize("enu_yaw_deg, ned_yaw_deg", [
    (90.0, 0.0),     # ENU yaw +90° faces north: NED yaw 0
    (0.0, 90.0),     # ENU yaw 0 faces east: NED yaw +90° (clockwise from north, seen from above)
    (180.0, -90.0),  # facing west
    (-90.0, 180.0),  # facing south
    (45.0, 45.0),    # north-east is the same in both
])
def test_a_level_heading_maps_by_hand(enu_yaw_deg, ned_yaw_deg):
    q = enu_from_rpy(0.0, 0.0, math.radians(enu_yaw_deg))
    assert_attitude(ned_attitude(q), 0.0, 0.0, math.radians(ned_yaw_deg))


def test_nose_up_is_positive_pitch_and_starboard_down_positive_roll():
    # Nose up facing north: the body's forward axis points north and up. In ENU/FLU that is a
    # rotation about the left axis (y) that tips x towards +z: a negative REP-103 pitch.
    nose_up = enu_from_rpy(0.0, -math.radians(10.0), math.pi / 2)
    forward_enu = Rotation.from_quat(nose_up).apply([1.0, 0.0, 0.0])
    assert forward_enu[1] > 0 and forward_enu[2] > 0  # north and up
    assert_attitude(ned_attitude(nose_up), 0.0, math.radians(10.0), 0.0)
    # Starboard down facing north: the FLU left axis (y) goes up, a positive rotation about x.
    starboard_down = enu_from_rpy(math.radians(20.0), 0.0, math.pi / 2)
    left_enu = Rotation.from_quat(starboard_down).apply([0.0, 1.0, 0.0])
    assert left_enu[2] > 0  # the port side up
    assert_attitude(ned_attitude(starboard_down), math.radians(20.0), 0.0, 0.0)


@settings(max_examples=300, deadline=None)
@given(angles)
def test_the_attitude_undoes_what_mavros_does_to_an_autopilots_attitude(rpy):
    assert_attitude(ned_attitude(mavros_enu(*rpy)), *rpy, tol=1e-9)


@settings(max_examples=300, deadline=None)
@given(angles)
def test_ned_to_enu_to_ned_round_trips_and_the_inverse_is_mavros_up_to_sign(rpy):
    q = np.array(enu_quaternion(*rpy))
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
    assert_attitude(ned_attitude(q), *rpy, tol=1e-9)
    ref = mavros_enu(*rpy)
    assert min(np.abs(q - ref).max(), np.abs(q + ref).max()) < 1e-9  # q and −q: one rotation


@pytest.mark.filterwarnings("ignore:Gimbal lock detected")
@settings(max_examples=200, deadline=None)
@given(st.tuples(*[st.floats(-1.0, 1.0)] * 4).filter(lambda q: 0.5 < np.linalg.norm(q)))
def test_any_orientation_matches_scipys_euler_angles_of_the_frd_body_in_ned(raw):
    q = np.array(raw) / np.linalg.norm(raw)
    # Independent: scipy composes the frames as rotations, decomposes ZYX itself.
    r_ned = NED_ENU_Q.inv() * Rotation.from_quat(q) * AIRCRAFT_BASELINK_Q.inv()
    yaw, pitch, roll = r_ned.as_euler("ZYX")
    att = ned_attitude(q)
    assert att.pitch == pytest.approx(pitch, abs=1e-7)
    if abs(abs(pitch) - math.pi / 2) > 1e-3:  # at gimbal lock only roll ± yaw is defined
        assert same_angle(att.roll, roll, 1e-7) and same_angle(att.yaw, yaw, 1e-7)


def test_body_rates_flu_to_frd():
    # A yaw rate turning to port in FLU (+z up) is a negative r in FRD; pitching nose down in FLU
    # (+y left) is a negative q (nose up is +q in FRD); rolling is the same.
    assert frd_rates((0.1, 0.2, 0.3)) == (0.1, -0.2, -0.3)
    omega = np.array([0.3, -0.7, 1.1])
    ref = AIRCRAFT_BASELINK_Q.inv().apply(omega)  # MAVROS rotates FRD gyro rates by this into FLU
    assert np.allclose(frd_rates(omega), ref)
    assert rates_from_imu((0.1, 0.2, 0.3), [0.0] * 9) == (0.1, -0.2, -0.3)


@pytest.mark.parametrize("pressure, atmospheric, density", [
    (101_325.0, 101_325.0, 1025.0), (201_325.0, 101_325.0, 1025.0), (5e6, 101_325.0, 1025.0),
    (150_000.0, 98_000.0, 997.0),
])
def test_pressure_to_depth_is_hydrostatic(pressure, atmospheric, density):
    g = 9.80665
    expect = (pressure - atmospheric) / (density * g)  # p = p_atm + ρ g d
    assert pressure_depth(pressure, atmospheric, density, g) == pytest.approx(expect, rel=1e-12)
    assert depth_from_pressure(pressure, atmospheric, density, g) == Position(0.0, 0.0, pytest.approx(expect))


def test_ten_metres_of_sea_water():
    # 10 m of sea water is 1.005 bar over the surface (1025 kg/m³ · 9.80665 m/s² · 10 m).
    assert depth_from_pressure(101_325.0 + 100_518.16).depth == pytest.approx(10.0, abs=1e-6)


def test_a_position_in_enu_or_ned():
    assert depth_from_position(3.0, 4.0, -12.5, "enu") == Position(4.0, 3.0, 12.5)  # ArduSub: z up
    assert depth_from_position(4.0, 3.0, 12.5, "ned") == Position(4.0, 3.0, 12.5)


@pytest.mark.parametrize("orientation, cov, frame, kind", [
    ((0, 0, 0, 1), [-1.0] + [0.0] * 8, "base_link", "no_orientation"),    # MAVROS's imu/data_raw
    ((math.nan, 0, 0, 1), GOOD_COV, "base_link", "not_finite"),
    ((0, 0, math.inf, 1), GOOD_COV, "base_link", "not_finite"),
    ((0, 0, 0, 0), GOOD_COV, "base_link", "not_unit"),                      # an unset quaternion
    ((0, 0, 0, 1.02), GOOD_COV, "base_link", "not_unit"),
    ((0.5, 0.5, 0.5, 0.6), GOOD_COV, "base_link", "not_unit"),
    ((0, 0, 0, 1), GOOD_COV, "base_link_frd", "frame"),
    ((0, 0, 0, 1), GOOD_COV, "aircraft", "frame"),
    ((0, 0, 0, 1), GOOD_COV, "imu_ned", "frame"),
])
def test_an_imu_is_refused_with_a_reason(orientation, cov, frame, kind):
    result = attitude_from_imu(orientation, cov, frame)
    assert isinstance(result, Refusal) and result.kind == kind and result.reason


def test_a_quaternion_within_the_tolerance_is_normalised():
    q = np.array(enu_from_rpy(0.1, -0.2, 0.3))
    assert_attitude(attitude_from_imu(q * 1.005, GOOD_COV, "base_link"), *ned_attitude(q))
    assert isinstance(attitude_from_imu(q * 1.005, GOOD_COV, "base_link", tolerance=0.001), Refusal)
    assert isinstance(attitude_from_imu(q, [], "base_link"), Attitude)  # no covariance given: fine


@pytest.mark.parametrize("call, kind", [
    (lambda: depth_from_pressure(math.nan), "not_finite"),
    (lambda: depth_from_pressure(1013.25), "pressure_range"),   # hPa sent as Pa
    (lambda: depth_from_pressure(0.0), "pressure_range"),
    (lambda: depth_from_pressure(-5.0), "pressure_range"),
    (lambda: depth_from_pressure(1e9), "pressure_range"),       # 99 km
    (lambda: depth_from_position(0.0, 0.0, math.nan), "not_finite"),
    (lambda: depth_from_position(0.0, 0.0, 20.0, "enu"), "depth_range"),  # 20 m in the air
    (lambda: depth_from_position(0.0, 0.0, 7000.0, "ned"), "depth_range"),
    (lambda: rates_from_imu((math.nan, 0.0, 0.0), [0.0] * 9), "not_finite"),
    (lambda: rates_from_imu((0.0, 0.0, 0.0), [-1.0] + [0.0] * 8), "no_rates"),
])
def test_a_depth_or_a_rate_is_refused_with_a_reason(call, kind):
    result = call()
    assert isinstance(result, Refusal) and result.kind == kind and result.reason


def test_the_depth_limits_are_the_edges():
    lo, hi = DEPTH_LIMITS
    assert depth_from_position(0.0, 0.0, lo, "ned").depth == lo
    assert depth_from_position(0.0, 0.0, hi, "ned").depth == hi


def test_refusals_are_counted_by_kind():
    counts = Refusals()
    assert counts.add(Refusal("not_unit", "a")) == 1
    assert counts.add(Refusal("not_unit", "b")) == 2
    assert counts.add(Refusal("frame", "c")) == 1
    assert counts.total == 3 and counts.last == {"not_unit": "b", "frame": "c"}


def test_one_sample_per_control_period():
    grid = OnePerPeriod(step_ns(0.05))
    stamps = [int(t * 1e9) for t in (0.0, 0.01, 0.02, 0.049, 0.06, 0.1, 0.124, 0.126, 0.2)]
    assert [grid.keep(s) for s in stamps] == [True, False, False, True, False, True, False, True, True]
    assert all(OnePerPeriod(0).keep(s) for s in (1, 1, 1))
    assert grid.keep(int(0.2e9)) and not grid.keep(int(0.21e9))  # a resend (the same stamp) passes again


def test_the_held_depth_goes_out_with_the_attitudes_stamp_while_fresh():
    held = HeldDepth(step_ns(0.5))
    assert held.at(0).kind == "no_depth"
    held.hold(step_ns(1.0), Position(0.0, 0.0, 12.0))
    assert held.at(step_ns(1.2)) == Position(0.0, 0.0, 12.0)
    assert held.at(step_ns(0.9)) == Position(0.0, 0.0, 12.0)  # a depth newer than the attitude
    assert held.at(step_ns(1.6)).kind == "stale_depth"


@pytest.mark.parametrize("q", [
    (0.0, math.sqrt(0.2), -math.sqrt(0.4), math.sqrt(0.4)),   # x = 0, R01 = 0.8
    (0.0, math.sqrt(0.2), math.sqrt(0.4), math.sqrt(0.4)),    # x = 0, R10 = 0.8
    (math.sqrt(0.4), 0.0, math.sqrt(0.2), math.sqrt(0.4)),    # y = 0, R21 = 0.8
])
def test_a_rotation_whose_largest_entry_is_off_the_diagonal_round_trips(q):
    # An off-diagonal entry (0.8) is the matrix's largest, but the component its row would pick is 0
    # (x² = (1 + R00 − R11 − R22)/4, y² likewise), so that branch would divide by 0; the largest of
    # the trace and the diagonal (here 0.6) picks a safe one. Reference: scipy's matrix of q.
    q = np.array(q)
    R = Rotation.from_quat(q).as_matrix()
    off = np.abs(R - np.diag(np.diag(R))).max()
    assert off == pytest.approx(0.8) and off > max(np.trace(R), *np.diag(R))
    att = euler_zyx(ENU_TO_NED @ R @ FLU_TO_FRD)  # the attitude this orientation is ...
    assert np.allclose(quaternion(R), q, atol=1e-12)
    assert min(np.abs(np.array(enu_quaternion(*att)) - s * q).max() for s in (1, -1)) < 1e-12  # ... and back


def test_a_norm_exactly_at_the_tolerance_is_within_it():
    # |(0, 0, 0, 1.5)| − 1 = 0.5 exactly: within a tolerance of 0.5, so normalised to the identity
    # (ENU/FLU level facing east: NED yaw +90°); a hair more is refused.
    assert_attitude(attitude_from_imu((0.0, 0.0, 0.0, 1.5), GOOD_COV, "base_link", tolerance=0.5),
                    0.0, 0.0, math.pi / 2)
    assert attitude_from_imu((0.0, 0.0, 0.0, 1.5000001), GOOD_COV, "base_link", tolerance=0.5).kind == "not_unit"


def test_a_pressure_depth_at_either_limit_is_accepted_with_the_gravity_given():
    # With ρ g = 1 (density 1, gravity 1) a pressure over the surface is its depth: the limits exactly.
    lo, hi = DEPTH_LIMITS
    assert depth_from_pressure(100.0 + lo, 100.0, 1.0, 1.0) == Position(0.0, 0.0, lo)
    assert depth_from_pressure(100.0 + hi, 100.0, 1.0, 1.0) == Position(0.0, 0.0, hi)
    assert depth_from_pressure(100.0 + hi + 1.0, 100.0, 1.0, 1.0).kind == "pressure_range"
    assert depth_from_pressure(101_325.0 + 2 * 1025.0 * 9.81, density=1025.0, gravity=9.81).depth == \
        pytest.approx(2.0, rel=1e-12)


def test_a_position_is_enu_by_default():
    assert depth_from_position(3.0, 4.0, -12.5) == Position(4.0, 3.0, 12.5)


@pytest.mark.parametrize("frame, refused", [
    ("imu_link_frd/", True), ("/base_link_NED", True), ("Aircraft", True),
    ("/base_link/", False), ("aircraftX", False), ("frd_link", False),
])
def test_only_a_frame_whose_name_ends_in_an_frd_mark_is_refused(frame, refused):
    # The mark must end the name once slashes are stripped (case does not matter).
    assert (frame_problem(frame) is not None) == refused


def test_the_reasons_say_what_the_driver_sent():
    no_att = attitude_from_imu((0, 0, 0, 1), [-1.0] + [0.0] * 8, "base_link")
    assert no_att.reason.startswith("orientation_covariance[0] = -1: the driver gives no orientation")
    assert no_att.reason.endswith(" (an imu/data_raw topic?)")
    no_rates = rates_from_imu((0.0, 0.0, 0.0), [-1.0] + [0.0] * 8)
    assert no_rates.reason.startswith("angular_velocity_covariance[0] = -1: the driver gives no angular")
    assert no_rates.reason.endswith("velocity")


def test_a_held_depth_at_its_age_limit_is_used_and_a_stale_one_says_how_stale():
    held = HeldDepth(117_187_500)  # 15/128 s: an exact binary fraction, so its printed digits are exact
    assert held.at(0) == Refusal("no_depth", "no depth sample yet")
    held.hold(1_000_000_000, Position(0.0, 0.0, 12.0))
    assert held.at(1_117_187_500) == Position(0.0, 0.0, 12.0)  # exactly the limit: not older than it
    stale = held.at(2_375_000_000)  # 1.375 s old: exact too, a tie that .3g rounds to even
    assert stale == Refusal("stale_depth", "the newest depth is 1.38 s older than the attitude (more than "
                            "0.117188 s)")


@settings(max_examples=100, deadline=None)
@given(st.tuples(*[st.floats(-1.0, 1.0)] * 4).filter(lambda q: 0.5 < np.linalg.norm(q)))
def test_the_rotation_matrix_of_a_quaternion_is_scipys(raw):
    q = np.array(raw) / np.linalg.norm(raw)
    assert np.allclose(rotation_matrix(*q), Rotation.from_quat(q).as_matrix(), atol=1e-12)


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("degrees", [-170.0, -90.0, 30.0, 170.0])
def test_a_matrix_quaternion_is_the_half_angle_one_with_w_positive(axis, degrees):
    # A rotation by a about a unit axis n is q = (n sin(a/2), cos(a/2)); |a| < 180°, so w > 0. At
    # −170° the largest square is the axis's diagonal entry, whose branch finds w < 0 and flips it.
    a = math.radians(degrees)
    n = np.eye(3)[axis]
    expect = (*(n * math.sin(a / 2)), math.cos(a / 2))
    assert np.allclose(quaternion(Rotation.from_rotvec(n * a).as_matrix()), expect, atol=1e-12)


def test_the_two_frame_flips_are_half_turns_with_w_zero():
    # 180° about x (FLU to FRD) and about the north-east bisector (ENU to NED): w = cos 90° = 0,
    # which the w ≥ 0 convention leaves with the axis as it comes, x > 0.
    assert quaternion(FLU_TO_FRD) == (1.0, 0.0, 0.0, 0.0)
    assert np.allclose(quaternion(ENU_TO_NED), (math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0), atol=1e-15)
    assert quaternion(ENU_TO_NED)[0] > 0


@pytest.mark.parametrize("r20, pitch", [(np.nextafter(1.0, 2.0), -math.pi / 2), (np.nextafter(-1.0, -2.0), math.pi / 2)])
def test_a_vertical_nose_survives_rounding_past_one(r20, pitch):
    # Nose straight down (or up): R20 = −sin θ = ∓1, which a product of rotations may round a hair past.
    R = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [r20, 0.0, 0.0]])
    assert euler_zyx(R).pitch == pitch
