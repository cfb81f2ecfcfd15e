# Made by `auv tune` (auv_experiments/tuning.py); do not edit by hand.
provenance:
  made_by: auv tune
  vehicle: remus100
  date: '2026-12-15'
  command: auv tune --vehicle remus100 --channels depth --variants
    rnf --max-evals 13
  source: commit f405c54 with uncommitted changes, 2 cores
  seeds:
  - 101
  - 102
  - 103
  references:
  - sine
  - random
  duration_s: 300.0
  max_evals: 13
  moment_margin: 1.15
  plants:
    depth:
    - {}
    - M_q: 0.8
      M_delta: 0.85
    - M_q: 1.2
      M_delta: 1.15
  objective: 'mean RMSE of the true output (rad or m) over seeds x references x tuning
    plants, x (1 + fin-rate excess over 20 deg/s); not stable = 10 x amplitude; rnf-pd:
    loop shaping (MIGO, M_s <= 1.6, fin-rate noise <= 25% of the rate limit); cascade-ff:
    the capacity''s depth acceleration over u0'
  objective_values:
    rnf:
      depth_outer: 0.0651940267207497
  earlier:
  - made_by: auv tune
    vehicle: remus100
    date: '2026-12-15'
    command: auv tune --vehicle remus100 --channels yaw,depth
      --variants rnf-pd,cascade-ff --max-evals 60
    source: commit f405c54, 2 cores
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 60
    moment_margin: 1.15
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
      rnf-pd: loop shaping (MIGO, M_s <= 1.6, fin-rate noise <= 25% of the rate limit);
      cascade-ff: the capacity''s depth acceleration over u0'
    objective_values:
      rnf-pd:
        yaw:
          ms: 1.5997570292255594
          fin_rate_noise: 0.10945869891845315
        pitch:
          ms: 1.5979825528793425
          fin_rate_noise: 0.04886062224918518
      cascade-ff:
        depth:
          ff_rate_max_deg_s: 1.350540216086435
  - made_by: auv tune
    vehicle: remus100
    date: '2026-12-15'
    command: auv tune --vehicle remus100 --channels yaw,depth
      --variants plain,ff,lqi --max-evals 13
    source: commit f405c54 with uncommitted changes, 2 cores
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 13
    moment_margin: 1.15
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
      rnf-pd: loop shaping (MIGO, M_s <= 1.6, fin-rate noise <= 25% of the rate limit);
      cascade-ff: the capacity''s depth acceleration over u0'
    objective_values:
      plain:
        yaw: 0.019940828942336626
        pitch: 0.014118273371446591
        depth_outer: 0.05852726568721914
      ff:
        yaw: 0.020911384390451235
        pitch: 0.01457920550660876
        depth_outer: 0.05970387817347121
      lqi:
        yaw: 0.01571086510472262
        depth: 0.0342162791322704
gains:
  rnf:
    depth_outer:
      kp: 0.7854198432451125
      ki: 0.15671186146557348
      kd: 0.0024837156241469746
      kff_rate: 0.10606601717798217
      derivative_filter: 10.0
      preview_steps: 6
    yaw:
      kp: 1.2589254117941675
      kd: 1.7782794100389228
      d_filter_tau: 0.02
      r_decay: 0.0
    pitch:
      kp: 2.23872113856834
      kd: 1.5848931924611132
      d_filter_tau: 0.02
      r_decay: 0.0
    cascade:
      ff_rate_max: 0.023571373451303976
  plain:
    yaw:
      kp: 2.5252386772319437
      ki: 0.7023541242900312
      kd: 2.4344830661542933
      derivative_filter: 99.76311574844394
    pitch:
      kp: 4.084880674248457
      ki: 1.965925431144049
      kd: 1.9356234062283082
      derivative_filter: 99.76311574844394
    depth_outer:
      kp: 0.43134136152910546
      ki: 0.17185589612390276
      kd: 0.00014581612994701436
      derivative_filter: 10.0
  ff:
    yaw:
      kp: 2.404313462905406
      ki: 0.2072811676276019
      kd: 2.9466555547538125
      kff_rate: 0.7212940388716215
      derivative_filter: 99.76311574844394
      preview_steps: 6
    pitch:
      kp: 3.6139997458439193
      ki: 1.6268265625517087
      kd: 1.9658794180420096
      kff_rate: 0.3416365904270075
      derivative_filter: 99.76311574844394
      preview_steps: 6
    depth_outer:
      kp: 0.5767029604955234
      ki: 0.18236948885279627
      kd: 0.0007879904225539443
      kff_rate: 0.08919053362520411
      derivative_filter: 10.0
      preview_steps: 6
    cascade:
      ff_rate_max: 0.023571373451303976
  lqi:
    yaw:
      q_output: 44.72135954999583
      q_rate: 0.2806155120773433
      q_integral: 7.099073319511138
    depth:
      q_output: 8.408964152537147
      q_rate: 1.3348398541700344
      q_integral: 1.3348398541700344
    cascade:
      ff_rate_max: 0.023571373451303976
