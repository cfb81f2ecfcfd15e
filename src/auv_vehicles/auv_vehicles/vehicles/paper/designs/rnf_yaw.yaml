# Made by `auv train` (auv_experiments/training.py); do not edit by hand.
made_by: auv train
vehicle: paper
date: '2026-12-15'
command: 'auv train --vehicle paper --channels yaw   (then: auv train --defaults)'
source: commit 1b4e8d2, 2 cores; re-made bit for bit by `auv train --vehicle` on 2026-12-15
seed: 101
duration_s: 600.0
reference: random
excitation:
  samples: 12000
  excitation_rmse: 0.012029302345876564
  stable: true
  saturation_fraction: 0.0
