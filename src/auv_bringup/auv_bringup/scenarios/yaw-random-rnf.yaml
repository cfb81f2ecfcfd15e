name: yaw-random-rnf
channel: yaw
reference: {kind: random, amplitude: 0.349, hold_min: 15.0, hold_max: 45.0, omega_n: 0.3}
controller:
  kind: rnf            # every other key is an RnfConfig setting (docs/rnf.md); these are the defaults
  kp: 10.0             # eq. 6
  kd: 7.0
  r_decay: 1.0e-4
  nn_period: 2         # NN at 0.1 s
  d: 3                 # y_r(k+d), 0.3 s ahead
  rho: 0.8             # reference model e(k+d) = rho e(k)
  online_iters: 1      # iRprop+ iterations per control step
  window: 300          # NN samples in the online window
vehicle:
  set: paper
disturbance:
  yaw_moment_sigma: 10.0
  pitch_moment_sigma: 10.0
  current_speed: 0.3
  current_speed_sigma: 0.1
  current_direction_sigma: 0.3
  vertical_current_sigma: 0.05
  noise_yaw: 0.00035
  noise_pitch: 0.00017
  noise_depth: 0.02
  noise_fins: 0.001
duration: 600.0
sample_times: {plant: 0.01, control: 0.05}
seed: 1
metrics: {settle_time: 30.0}
