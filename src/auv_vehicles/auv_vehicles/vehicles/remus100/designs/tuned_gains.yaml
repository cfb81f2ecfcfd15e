# Made by `auv tune` (auv_experiments/tuning.py); do not edit by hand.
provenance:
  made_by: auv tune
  vehicle: remus100
  date: '2026-12-15'
  command: auv tune --vehicle remus100 --channels depth --variants
    rnf --max-evals 15
  source: commit 4e3fa95 with uncommitted changes, 2 cores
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
  objective: 'mean RMSE of the true output (rad or m) over seeds x references x tuning
    plants, x (1 + fin-rate excess over 20 deg/s); not stable = 10 x amplitude; rnf-pd:
    loop shaping (MIGO, M_s <= 1.6, fin-rate noise <= 25% of the rate limit)'
  objective_values:
    rnf:
      depth_outer: 0.07780567739809971
  earlier:
  - made_by: auv tune
    vehicle: remus100
    date: '2026-12-15'
    command: auv tune --vehicle remus100 --channels yaw,depth
      --variants rnf-pd --max-evals 60
    source: commit 4e3fa95, 2 cores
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
    command: auv tune --vehicle remus100 --channels yaw,depth
      --variants plain,ff,lqi --max-evals 15
    source: commit 4e3fa95 with uncommitted changes, 2 cores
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
        yaw: 0.018058616110600258
        pitch: 0.01371636602484769
        depth_outer: 0.05839779120475105
      ff:
        yaw: 0.015587170748078022
        pitch: 0.01515002597127521
        depth_outer: 0.08433002399091674
      lqi:
        yaw: 0.00990287084136468
        depth: 0.08607174009311275
gains:
  rnf:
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
      kp: 5.495161437908806
      ki: 0.14322693887105317
      kd: 2.8177054665783317
      derivative_filter: 99.76311574844394
    pitch:
      kp: 5.590467112405546
      ki: 3.2571353274404506
      kd: 2.8367492258849007
      derivative_filter: 99.76311574844394
    depth_outer:
      kp: 0.36690401349131724
      ki: 0.2638327799773285
      kd: 0.00013970870565340672
      derivative_filter: 10.0
  ff:
    yaw:
      kp: 4.076535984310952
      ki: 0.1325978880779695
      kd: 2.3472205848825656
      kff_rate: 0.5141916743789774
      derivative_filter: 99.76311574844394
      preview_steps: 6
    pitch:
      kp: 4.841558091443989
      ki: 2.6773587273258577
      kd: 1.903032015942001
      kff_rate: 0.3529190974950843
      derivative_filter: 99.76311574844394
      preview_steps: 6
    depth_outer:
      kp: 0.23246914021610499
      ki: 0.07635331322210058
      kd: 0.0017093377631004604
      kff_rate: 0.07299654065922127
      derivative_filter: 10.0
      preview_steps: 6
  lqi:
    yaw:
      q_output: 58.55745837561857
      q_rate: 0.06750373368076913
      q_integral: 29.511109774313802
    depth:
      q_output: 0.8606391635463914
      q_rate: 1.4697344922755988
      q_integral: 0.10843373985160148
