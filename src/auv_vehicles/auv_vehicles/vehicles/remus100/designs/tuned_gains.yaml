# Made by `auv tune` (auv_experiments/tuning.py); do not edit by hand.
provenance:
  made_by: auv tune
  vehicle: remus100
  date: '2026-12-15'
  command: auv tune --vehicle remus100 --channels yaw,depth --variants plain,ff --max-evals
    30
  source: commit 06d034e with uncommitted changes, 2 cores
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
    plain:
      depth_outer: 0.17439
      pitch: 0.0096158
      yaw: 0.011574
    ff:
      depth_outer: 0.2017
      pitch: 0.0082368
      yaw: 0.011313
  note: the best point of each loop's Nelder-Mead search, taken from the log of `auv
    tune --vehicle remus100 --channels yaw,depth --variants plain,ff,lqi --max-evals
    30` (17 min), which then stopped at its lqi step on an error since fixed (the
    LQI's candidate weights needed a tuned design to stand on)
  earlier:
  - made_by: auv tune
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
    objective: 'mean RMSE of the true output (rad or m) over seeds x references x
      tuning plants, x (1 + fin-rate excess over 20 deg/s); not stable = 10 x amplitude;
      rnf-pd: loop shaping (MIGO, M_s <= 1.6, fin-rate noise <= 25% of the rate limit)'
    objective_values:
      rnf-pd:
        yaw:
          ms: 1.5997570292255594
          fin_rate_noise: 0.10945869891845315
        pitch:
          ms: 1.5979825528793425
          fin_rate_noise: 0.04886062224918518
gains:
  plain:
    depth_outer:
      derivative_filter: 10.0
      kd: 0.0001573217585879135
      ki: 0.10052685658600306
      kp: 0.06406560843873747
    pitch:
      derivative_filter: 99.76311574844394
      kd: 2.6607800332946536
      ki: 3.9830664115655687
      kp: 8.427348432651552
    yaw:
      derivative_filter: 99.76311574844394
      kd: 2.44960790093432
      ki: 0.27880672752968655
      kp: 5.4367663139980404
  ff:
    depth_outer:
      derivative_filter: 10.0
      kd: 0.0018135615175651288
      kff_rate: 0.0919997132906866
      ki: 0.04836710893376268
      kp: 0.039561045730512355
      preview_steps: 6
    pitch:
      derivative_filter: 99.76311574844394
      kd: 4.495292776392226
      kff_rate: 0.03962541084906422
      ki: 11.339057935481113
      kp: 9.016242992092822
      preview_steps: 6
    yaw:
      derivative_filter: 99.76311574844394
      kd: 3.6470547445696684
      kff_rate: 0.34708102215406034
      ki: 0.23865455229138516
      kp: 4.592178418462229
      preview_steps: 6
  rnf:
    yaw:
      kp: 1.2589254117941675
      kd: 1.7782794100389228
      d_filter_tau: 0.02
    pitch:
      kp: 2.23872113856834
      kd: 1.5848931924611132
      d_filter_tau: 0.02
