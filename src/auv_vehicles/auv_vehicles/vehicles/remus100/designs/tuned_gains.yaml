# Made by `auv tune` (auv_experiments/tuning.py); do not edit by hand.
provenance:
  made_by: auv tune
  vehicle: remus100
  date: '2026-12-15'
  command: auv tune --vehicle remus100 --channels yaw,depth --variants rnf-pd --max-evals
    30
  source: commit 1a1fdb0 with uncommitted changes, 2 cores
  seeds:
  - 101
  - 102
  - 103
  references:
  - sine
  - random
  duration_s: 300.0
  max_evals: 30
  plants:
    yaw:
    - {}
    - N_r: 0.8
      N_v: 1.15
    - Y_delta: 1.2
    depth:
    - {}
    - M_q: 0.8
      M_delta: 0.85
    - M_q: 1.2
      M_delta: 1.15
  objective: 'mean RMSE of the true output (rad or m) over seeds x references x tuning
    plants, x (1 + fin-rate excess over 20 deg/s); not stable = 10 x amplitude; rnf-pd:
    loop shaping (MIGO, M_s <= 1.6, fin-rate noise <= 25% of the rate limit)'
  objective_values:
    rnf-pd:
      yaw:
        ms: 1.5997570292255594
        fin_rate_noise: 0.10945869891845315
      pitch:
        ms: 1.5979825528793425
        fin_rate_noise: 0.04886062224918518
gains:
  rnf:
    yaw:
      kp: 1.2589254117941675
      kd: 1.7782794100389228
      d_filter_tau: 0.02
    pitch:
      kp: 2.23872113856834
      kd: 1.5848931924611132
      d_filter_tau: 0.02
