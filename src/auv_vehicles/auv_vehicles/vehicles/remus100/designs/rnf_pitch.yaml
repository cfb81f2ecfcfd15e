# Made by `auv train` (auv_experiments/training.py); do not edit by hand.
made_by: auv train
vehicle: remus100
date: '2026-12-15'
command: auv train --vehicle remus100 --channels pitch
source: commit f405c54 with uncommitted changes, 2 cores
seed: 101
duration_s: 600.0
reference: random
excitation:
  samples: 12000
  excitation_rmse: 0.03672564234590873
  stable: true
  saturation_fraction: 0.0
