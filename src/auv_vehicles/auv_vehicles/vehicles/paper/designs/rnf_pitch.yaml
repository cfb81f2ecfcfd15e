# Made by `auv train` (auv_experiments/training.py); do not edit by hand.
made_by: auv train
vehicle: paper
date: '2026-12-12'
command: 'auv train --vehicle paper --channels pitch   (then: auv train --defaults)'
source: commit ef54727, 2 cores; re-made bit for bit by `auv train --vehicle` on 2026-12-15
seed: 101
duration_s: 600.0
reference: random
excitation:
  samples: 12000
  excitation_rmse: 0.013628052171104441
  stable: true
  saturation_fraction: 0.004649122807017544
