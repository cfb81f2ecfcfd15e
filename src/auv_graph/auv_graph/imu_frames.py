"""Standard messages into the contract's frames: REP-103/105 ENU/FLU to NED/FRD, as pure code.

The one rule (docs/physics.md, "From ROS's ENU/FLU (REP-103/105) to NED/FRD", says it in words):

* World: ENU (x east, y north, z up) to NED (x north, y east, z down) is the fixed rotation
  ``ENU_TO_NED`` (swap x and y, negate z; a proper rotation, 180° about the north-east
  bisector), its own inverse.
* Body: FLU (x forward, y left, z up; ROS ``base_link``) to FRD (x forward, y right, z down) is
  ``FLU_TO_FRD`` (negate y and z; 180° about x), its own inverse.
* An orientation quaternion from ROS (``sensor_msgs/Imu.orientation``: the rotation taking FLU
  body vectors into ENU world coordinates, v_enu = R_enu_flu · v_flu) becomes
  R_ned_frd = ENU_TO_NED · R_enu_flu · FLU_TO_FRD, and the contract's attitude is its Euler ZYX
  angles: yaw ψ = atan2(R₁₀, R₀₀), pitch θ = −asin(R₂₀), roll φ = atan2(R₂₁, R₂₂).
  So a level vehicle has ψ_ned = π/2 − ψ_enu (ENU yaw 0 faces east, NED yaw 0 north),
  θ_ned = −θ_enu (a positive rotation about FLU's left axis puts the nose down), φ_ned = φ_enu.
  This undoes exactly what MAVROS does to the autopilot's NED/FRD quaternion
  (``NED_ENU_Q · q · AIRCRAFT_BASELINK_Q`` in its ``ftf``).
* Angular velocity (body): (p, q, r) = FLU_TO_FRD · ω_flu = (ω_x, −ω_y, −ω_z).
* A position in ENU: north = y, east = x, depth = −z (MAVROS's local position and ArduSub's
  altitude: z up, negative under water). A position already in NED passes as it is.
* Pressure: depth = (p − p_atm) / (ρ g), hydrostatic, positive down.

The ``*_from_*`` functions take a message's fields and refuse garbage with a :class:`Refusal` (a
kind, counted by the caller, and the reason in words) instead of a number: NaN or infinite values,
a quaternion whose norm is off 1 by more than a tolerance (within it, it is normalised), an
orientation the driver marks unknown (``orientation_covariance[0] == -1``, as sensor_msgs/Imu
defines it), a body frame that says it is FRD, a pressure or a position whose depth is off
:data:`DEPTH_LIMITS`.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from auv_graph.contract import grid_index

ENU_TO_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
"""World axes: a vector in ENU coordinates to NED coordinates (and back: it is its own inverse)."""
FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])
"""Body axes: a vector in FLU (ROS base_link) to FRD (and back)."""
QUATERNION_TOLERANCE = 0.01
"""Default for how far | |q| − 1 | may be before a quaternion is refused (within it: normalised)."""
WATER_DENSITY = 1025.0
"""Sea water [kg/m³] (fresh water: 997)."""
ATMOSPHERIC_PRESSURE = 101_325.0
"""Standard atmosphere [Pa]: the surface pressure a depth is measured from."""
GRAVITY = 9.80665
"""Standard gravity [m/s²]."""
DEPTH_LIMITS = (-2.0, 6000.0)
"""A depth from a pressure [m, down +] is refused outside these: more than 2 m above the surface
is no water pressure (a wrong unit: hPa for Pa, or the wrong ``atmospheric_pressure``; the
weather moves the surface pressure by ±0.5 m at most), and the deepest rated AUVs end at 6000 m
(the contract's gate, ``auv_graph.plausibility.DEPTH_RANGE``)."""
FRD_FRAME_MARKS = ("_frd", "_ned", "aircraft")
"""frame_id endings (and MAVROS's FRD body frame's name) that say a message is in NED/FRD, not
REP-103's FLU: such an Imu would be turned upside down, so it is refused."""
POSITION_FRAMES = ("enu", "ned")
"""The world frames a position depth source may be in: enu (z up: depth = −z) or ned (z down)."""


class Refusal(NamedTuple):
    """A message not used: ``kind`` (the counter it goes to) and the reason, with the value."""

    kind: str
    reason: str


class Attitude(NamedTuple):
    """Roll φ, pitch θ, yaw ψ [rad]: Euler ZYX of the FRD body in NED (the contract's state/attitude)."""

    roll: float
    pitch: float
    yaw: float


class Position(NamedTuple):
    """North, east [m] (0 where unknown) and depth [m, down +]: the contract's state/depth."""

    north: float
    east: float
    depth: float


def rotation_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """The rotation matrix of a unit quaternion (x, y, z, w), Hamilton convention (ROS, Eigen)."""
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w), w ≥ 0, of a rotation matrix (Shepperd's method: the
    largest of the four squares first, so no division by a small number)."""
    t = np.trace(R)
    squares = (t, R[0, 0], R[1, 1], R[2, 2])
    i = int(np.argmax(squares))
    if i == 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4
    elif i == 1:
        s = 2.0 * math.sqrt(1.0 + 2 * R[0, 0] - t)
        q = s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s
    elif i == 2:
        s = 2.0 * math.sqrt(1.0 + 2 * R[1, 1] - t)
        q = (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + 2 * R[2, 2] - t)
        q = (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4, (R[1, 0] - R[0, 1]) / s
    sign = -1.0 if q[3] < 0 else 1.0
    return tuple(float(sign * v) for v in q)


def euler_zyx(R: np.ndarray) -> Attitude:
    """Roll, pitch, yaw of R = Rz(ψ) · Ry(θ) · Rx(φ); pitch in [−π/2, π/2], yaw and roll in (−π, π]."""
    pitch = -math.asin(max(-1.0, min(1.0, float(R[2, 0]))))
    return Attitude(math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0]))


def zyx_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(ψ) · Ry(θ) · Rx(φ): the body-to-world rotation of Euler ZYX angles."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def ned_attitude(q_enu_flu: Sequence[float]) -> Attitude:
    """The contract's attitude of a unit ROS orientation quaternion (x, y, z, w): FLU body in ENU."""
    R = ENU_TO_NED @ rotation_matrix(*q_enu_flu) @ FLU_TO_FRD
    return euler_zyx(R)


def enu_quaternion(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """The inverse of :func:`ned_attitude`: the ROS orientation (x, y, z, w) of NED/FRD Euler angles,
    as a REP-103 driver (MAVROS) would publish it."""
    return quaternion(ENU_TO_NED @ zyx_matrix(roll, pitch, yaw) @ FLU_TO_FRD)


def frd_rates(omega_flu: Sequence[float]) -> tuple[float, float, float]:
    """Body rates (p, q, r) [rad/s] in FRD from an angular velocity in FLU (sensor_msgs/Imu)."""
    p, q, r = FLU_TO_FRD @ np.asarray(omega_flu, dtype=float)
    return float(p), float(q), float(r)


def pressure_depth(pressure: float, atmospheric: float = ATMOSPHERIC_PRESSURE, density: float = WATER_DENSITY,
                   gravity: float = GRAVITY) -> float:
    """Depth [m, down +] under a water column of ``density`` whose top is at ``atmospheric`` [Pa]."""
    return (pressure - atmospheric) / (density * gravity)


def finite_values(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


def frame_problem(frame_id: str) -> str | None:
    """Why a frame id cannot be a REP-103 FLU body frame, or None."""
    name = frame_id.strip("/").lower()
    if any(name.endswith(mark) for mark in FRD_FRAME_MARKS):
        return f"frame_id {frame_id!r} is an FRD/NED frame; this adapter takes REP-103 ENU/FLU (e.g. base_link)"
    return None


def attitude_from_imu(orientation: Sequence[float], orientation_covariance: Sequence[float], frame_id: str,
                      tolerance: float = QUATERNION_TOLERANCE) -> Attitude | Refusal:
    """The contract's attitude of a sensor_msgs/Imu's orientation (x, y, z, w) in ENU/FLU, or why not."""
    if len(orientation_covariance) and orientation_covariance[0] == -1.0:
        return Refusal("no_orientation", "orientation_covariance[0] = -1: the driver gives no orientation "
                       "(an imu/data_raw topic?)")
    why = frame_problem(frame_id)
    if why:
        return Refusal("frame", why)
    if not finite_values(orientation):
        return Refusal("not_finite", f"orientation {tuple(orientation)} is not finite")
    norm = math.sqrt(sum(v * v for v in orientation))
    if abs(norm - 1.0) > tolerance:
        return Refusal("not_unit", f"orientation {tuple(orientation)} has norm {norm:.6g}, off 1 by more "
                       f"than {tolerance:g}")
    return ned_attitude([v / norm for v in orientation])


def rates_from_imu(angular_velocity: Sequence[float], covariance: Sequence[float]) -> tuple[float, float, float] | Refusal:
    """(p, q, r) [rad/s] in FRD of a sensor_msgs/Imu's angular velocity in FLU, or why not."""
    if len(covariance) and covariance[0] == -1.0:
        return Refusal("no_rates", "angular_velocity_covariance[0] = -1: the driver gives no angular velocity")
    if not finite_values(angular_velocity):
        return Refusal("not_finite", f"angular velocity {tuple(angular_velocity)} is not finite")
    return frd_rates(angular_velocity)


def depth_from_pressure(pressure: float, atmospheric: float = ATMOSPHERIC_PRESSURE,
                        density: float = WATER_DENSITY, gravity: float = GRAVITY) -> Position | Refusal:
    """The contract's depth of a sensor_msgs/FluidPressure [Pa] (north and east unknown: 0), or why not."""
    if not math.isfinite(pressure):
        return Refusal("not_finite", f"pressure {pressure} is not finite")
    depth = pressure_depth(pressure, atmospheric, density, gravity)
    lo, hi = DEPTH_LIMITS
    if not lo <= depth <= hi:
        return Refusal("pressure_range", f"pressure {pressure:.6g} Pa gives depth {depth:.4g} m, outside "
                       f"[{lo:g}, {hi:g}] m (Pa expected, surface at {atmospheric:g} Pa)")
    return Position(0.0, 0.0, depth)


def depth_from_position(x: float, y: float, z: float, frame: str = "enu") -> Position | Refusal:
    """The contract's position of a geometry_msgs/Point in ``frame`` (:data:`POSITION_FRAMES`), or why not."""
    if not finite_values((x, y, z)):
        return Refusal("not_finite", f"position {(x, y, z)} is not finite")
    north, east, down = (y, x, -z) if frame == "enu" else (x, y, z)
    lo, hi = DEPTH_LIMITS
    if not lo <= down <= hi:
        return Refusal("depth_range", f"position z {z:g} m ({frame}) gives depth {down:.4g} m, outside "
                       f"[{lo:g}, {hi:g}] m")
    return Position(north, east, down)


class Refusals:
    """Refused messages, counted by kind, each kind's last reason kept (for a log at most once a second)."""

    def __init__(self) -> None:
        self.counts: Counter[str] = Counter()
        self.last: dict[str, str] = {}

    def add(self, refusal: Refusal) -> int:
        """Count one; the number of this kind so far."""
        self.counts[refusal.kind] += 1
        self.last[refusal.kind] = refusal.reason
        return self.counts[refusal.kind]

    @property
    def total(self) -> int:
        return sum(self.counts.values())


class OnePerPeriod:
    """Keeps one sample per control period: the first whose stamp falls on a grid step (``round(stamp
    / period)``) not yet kept, so a driver at 50 Hz gives the controller the contract's one set per
    period (docs/interfaces.md, "Rate"); a period of 0 keeps every sample. A sample with the very
    stamp of the one kept passes again: a resent set (the lockstep plant resends an unanswered one),
    which the controller answers again."""

    def __init__(self, period_ns: int) -> None:
        self.period_ns = period_ns
        self.last: int | None = None
        self.last_stamp: int | None = None

    def keep(self, stamp_ns: int) -> bool:
        if self.period_ns <= 0 or stamp_ns == self.last_stamp:
            return True
        k = grid_index(stamp_ns, self.period_ns)
        if k == self.last:
            return False
        self.last, self.last_stamp = k, stamp_ns
        return True


class HeldDepth:
    """The newest accepted depth, for pairing with the attitude's stamp (``depth_stamp: imu``): the
    controller pairs a set's parts by identical stamps, and a MAVROS driver stamps its pressure and
    its Imu apart. A depth older than ``max_age_ns`` before the attitude's stamp is not used."""

    def __init__(self, max_age_ns: int) -> None:
        self.max_age_ns = max_age_ns
        self.position: Position | None = None
        self.stamp_ns = 0

    def hold(self, stamp_ns: int, position: Position) -> None:
        self.position, self.stamp_ns = position, stamp_ns

    def at(self, stamp_ns: int) -> Position | Refusal:
        """The depth to publish with an attitude stamped ``stamp_ns``, or why there is none."""
        if self.position is None:
            return Refusal("no_depth", "no depth sample yet")
        age = stamp_ns - self.stamp_ns
        if age > self.max_age_ns:
            return Refusal("stale_depth", f"the newest depth is {age / 1e9:.3g} s older than the attitude "
                           f"(more than {self.max_age_ns / 1e9:g} s)")
        return self.position
