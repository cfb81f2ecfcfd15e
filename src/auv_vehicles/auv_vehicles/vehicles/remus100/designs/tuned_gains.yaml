# Made by `auv tune` (auv_experiments/tuning.py); do not edit by hand.
provenance:
  made_by: auv tune
  vehicle: remus100
  date: '2026-12-15'
  command: auv tune --vehicle remus100 --channels depth --variants cascade-ff --max-evals
    60
  source: commit 017f290 with uncommitted changes, 2 cores
  seeds:
  - 101
  - 102
  - 103
  references:
  - sine
  - random
  duration_s: 300.0
  max_evals: 60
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
    cascade-ff:
      depth:
        ff_rate_max_deg_s: 1.350540216086435
  earlier:
  - made_by: auv tune
    vehicle: remus100
    date: '2026-12-15'
    command: auv tune --vehicle remus100 --channels yaw,depth --variants rnf-pd --max-evals
      60
    source: commit c5b3d69, 2 cores
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 60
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
  - made_by: auv tune
    vehicle: remus100
    date: '2026-12-15'
    command: auv tune --vehicle remus100 --channels yaw,depth --variants plain,ff,lqi
      --max-evals 15
    source: commit c5b3d69, 2 cores
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 15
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
      plain:
        yaw: 0.017332158085039337
        pitch: 0.014422376468908695
        depth_outer: 0.0581627269365533
      ff:
        yaw: 0.01842892938819553
        pitch: 0.01730321580462028
        depth_outer: 0.0787462557650364
      lqi:
        yaw: 0.00990287084136468
        depth: 0.08607174009311275
  - made_by: auv tune
    vehicle: remus100
    date: '2026-12-15'
    command: auv tune --vehicle remus100 --channels depth --variants rnf --max-evals
      15
    source: commit c5b3d69, 2 cores
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 15
    plants:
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
      rnf:
        depth_outer: 0.07780567739809971
gains:
  ff:
    cascade:
      ff_rate_max: 0.023571373451303976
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
      kp: 0.3261561434963963
      ki: 0.12043306741215037
      kd: 0.0014325194105065304
      kff_rate: 0.04511140307525423
      derivative_filter: 10.0
      preview_steps: 6
  rnf:
    cascade:
      ff_rate_max: 0.023571373451303976
    depth_outer:
      kp: 0.9140125961615253
      ki: 0.1823694888527958
      kd: 0.0007879904225539443
      kff_rate: 0.08919053362520411
      derivative_filter: 10.0
      preview_steps: 6
    yaw:
      kp: 1.2589254117941675
      kd: 1.7782794100389228
      d_filter_tau: 0.02
    pitch:
      kp: 2.23872113856834
      kd: 1.5848931924611132
      d_filter_tau: 0.02
  plain:
    yaw:
      kp: 2.8649669941652576
      ki: 0.4194129637708824
      kd: 2.3275314319830644
      derivative_filter: 99.76311574844394
    pitch:
      kp: 4.1392919669347235
      ki: 3.1066495211156164
      kd: 2.468868436813161
      derivative_filter: 99.76311574844394
    depth_outer:
      kp: 0.46190478627348874
      ki: 0.3321457911777588
      kd: 0.0001397087056534072
      derivative_filter: 10.0
  lqi:
    yaw:
      q_output: 58.55745837561857
      q_rate: 0.06750373368076913
      q_integral: 29.511109774313802
    depth:
      q_output: 0.8606391635463914
      q_rate: 1.4697344922755988
      q_integral: 0.10843373985160148
