# A lawn-mower survey: heading and depth at once (vehicle mode), absolute setpoints.
# Headings in NED [rad] (0 north, pi/2 east), depths in metres below the surface (>= 0).
# Each setpoint jumps; the controller's governor shapes it from where the vehicle is,
# within the vehicle's turn and depth rates (docs/interfaces.md, "Absolute references").
name: vehicle-lawnmower-rnf
channel: [yaw, depth]
reference:
  yaw:
    kind: mission
    legs:                    # [duration s, heading rad]
      - [120.0, 0.0]         # north
      - [60.0, 1.5708]       # 90 deg turn: the crossing leg, east
      - [120.0, 3.1416]      # 90 deg turn: south
      - [60.0, 1.5708]       # east again
      - [120.0, 0.0]         # north
      - [120.0, 3.1416]      # a 180 deg turn
  depth:
    kind: mission
    legs:                    # [duration s, depth m]
      - [120.0, 5.0]
      - [120.0, 15.0]
      - [120.0, 10.0]
      - [120.0, 20.0]
      - [120.0, 5.0]
controller:
  yaw: {kind: rnf}
  depth: {kind: rnf}
vehicle:
  set: paper
initial: {psi: 0.3, z: 2.0}  # rad, m: where the vehicle is when the loop starts
disturbance:
  yaw_moment_sigma: 10.0     # N·m, Gauss–Markov, tau 5 s
  pitch_moment_sigma: 10.0   # N·m
  current_speed: 0.3         # m/s mean
  current_speed_sigma: 0.1   # m/s
  current_direction_sigma: 0.3  # rad
  vertical_current_sigma: 0.05  # m/s, positive down
  noise_yaw: 0.00035         # rad (INS grade)
  noise_pitch: 0.00017       # rad
  noise_depth: 0.02          # m
duration: 600.0              # s
sample_times: {plant: 0.01, control: 0.05}   # s
seed: 1
metrics: {settle_time: 30.0}  # s
