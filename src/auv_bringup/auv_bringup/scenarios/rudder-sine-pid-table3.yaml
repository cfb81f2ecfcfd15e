name: rudder-sine-pid-table3
channel: rudder
reference: {kind: sine, amplitude: 0.1745, period: 20.0}   # 10 deg; Table 3 in SI: bounded, but it does not follow
controller:
  kind: pid-table3
vehicle:
  set: paper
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
metrics: {settle_time: 30.0}  # s, metrics measured after it
