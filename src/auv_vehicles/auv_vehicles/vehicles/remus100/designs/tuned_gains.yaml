# Made by `auv tune` (auv_experiments/tuning.py); do not edit by hand.
provenance:
  made_by: auv tune
  vehicle: remus100
  date: '2026-12-15'
  command: auv tune --vehicle remus100 --channels depth --variants
    rnf --max-evals 20
  source: commit 95ac580, 2 cores
  seeds:
  - 101
  - 102
  - 103
  references:
  - sine
  - random
  duration_s: 300.0
  max_evals: 20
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
    source: commit 98eec09, 2 cores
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
      --variants plain,ff,lqi --max-evals 20
    source: commit a98045c, 2 cores
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 20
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
        yaw: 0.013402283337457336
        pitch: 0.01076743065690086
        depth_outer: 0.5501534944435341
      ff:
        yaw: 0.012457069842907075
        pitch: 0.008853379121435455
        depth_outer: 0.14440106603612443
      lqi:
        yaw: 0.00990287084136468
        depth: 0.07607997616582735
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
      kp: 4.649631214006529
      ki: 0.16736988320926133
      kd: 2.5530834158057494
      derivative_filter: 99.76311574844394
    pitch:
      kp: 8.100147935353247
      ki: 3.285127446723152
      kd: 2.0202399901354138
      derivative_filter: 99.76311574844394
    depth_outer:
      kp: 0.02844655218773273
      ki: 0.025592900202095266
      kd: 0.0007101387510821403
      derivative_filter: 10.0
  ff:
    yaw:
      kp: 4.101446507639612
      ki: 0.16355684881870933
      kd: 2.5822859040422146
      kff_rate: 0.5595924753571342
      derivative_filter: 99.76311574844394
      preview_steps: 6
    pitch:
      kp: 7.2335058125066025
      ki: 11.376372113476178
      kd: 4.691924231906762
      kff_rate: 0.07238762759341626
      derivative_filter: 99.76311574844394
      preview_steps: 6
    depth_outer:
      kp: 0.06928535505881507
      ki: 0.0403921733396841
      kd: 0.006085892075635312
      kff_rate: 0.014148416508688325
      derivative_filter: 10.0
      preview_steps: 6
  lqi:
    yaw:
      q_output: 58.55745837561857
      q_rate: 0.06750373368076913
      q_integral: 29.511109774313802
    depth:
      q_output: 0.4221134250744316
      q_rate: 4.23785237743718
      q_integral: 0.2387834122400083
