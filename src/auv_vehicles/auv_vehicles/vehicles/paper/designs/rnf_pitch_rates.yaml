# Made by `auv train` (auv_experiments/training.py); do not edit by hand.
made_by: auv train
vehicle: paper
date: '2026-12-24'
command: auv train --vehicle paper --channels pitch --rates
source: commit d5ceb94, 2 cores
seed: 101
duration_s: 600.0
reference: random
excitation:
  samples: 12000
  excitation_rmse: 0.013628052171104441
  stable: true
  saturation_fraction: 0.004649122807017544
rates: true
gyro:
  noise_gyro: 0.001
  gyro_bias: 0.001
