# Made by `auv tune` (auv_bringup/tuning.py); do not edit by hand.
provenance:
  made_by: auv tune
  date: '2026-12-15'
  seeds:
  - 101
  - 102
  - 103
  references:
  - sine
  - random
  duration_s: 300.0
  max_evals: 40
  plants:
    rudder:
    - {}
    yaw:
    - {}
    - N_r: 0.8
      N_v: 1.15
    - Y_delta: 1.2
    pitch:
    - {}
    - M_q: 0.8
      M_delta: 0.85
    - M_q: 1.2
      M_delta: 1.15
    depth:
    - {}
    - M_q: 0.8
      M_delta: 0.85
    - M_q: 1.2
      M_delta: 1.15
  objective: mean RMSE of the true output (rad or m) over seeds x references x tuning
    plants, x (1 + fin-rate excess over 20 deg/s); not stable = 10 x amplitude
  objective_values:
    plain:
      rudder: 0.0014292829288719937
      yaw: 0.008123193951052134
      pitch: 0.0057882691155470185
      depth_outer: 0.13873400346579617
    ff:
      rudder: 0.0005275705372776089
      yaw: 0.0065829576703271084
      pitch: 0.006023621228360801
      depth_outer: 0.10837635030505845
    lqi:
      rudder: 9.987545560568468e-05
      yaw: 0.006016728132567537
      pitch: 0.005050885716521874
      depth: 0.05256371550646562
    rnf:
      depth_outer: 0.11306385131373947
  earlier:
  - made_by: auv tune
    date: '2026-12-12'
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 50
    objective: mean RMSE (rad or m) over seeds x references; unstable = 10 x amplitude
    objective_values:
      plain:
        rudder: 0.0017324980643910355
        yaw: 0.018551258452223635
        pitch: 0.012615683502361162
        depth_outer: 0.15910976291579926
      ff:
        rudder: 0.0012997362180305848
        yaw: 0.014506894668587789
        pitch: 0.011475772015370861
        depth_outer: 0.17777704147804888
  - made_by: auv tune
    date: '2026-12-12'
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 50
    objective: mean RMSE (rad or m) over seeds x references; unstable = 10 x amplitude
    objective_values:
      plain:
        yaw: 0.017097374976430556
      ff:
        yaw: 0.013495547726081887
  - made_by: auv tune
    date: '2026-12-12'
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 40
    objective: mean RMSE (rad or m) over seeds x references, x (1 + fin-rate excess
      over 20 deg/s); unstable = 10 x amplitude
    objective_values:
      plain:
        rudder: 0.0017441152562793682
        yaw: 0.023050790120327954
        pitch: 0.012668946502468517
        depth_outer: 0.13943641274096563
      ff:
        rudder: 0.001306875769276583
        yaw: 0.018941169879155062
        pitch: 0.011547740586332275
        depth_outer: 0.2302164821512623
  - made_by: auv tune
    date: '2026-12-12'
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 40
    objective: mean RMSE (rad or m) over seeds x references, x (1 + fin-rate excess
      over 20 deg/s); unstable = 10 x amplitude
    objective_values:
      plain:
        rudder: 0.0017441152562793682
        yaw: 0.006826840280741026
        pitch: 0.006628125896067043
        depth_outer: 0.1378787334919792
      ff:
        rudder: 0.001306875769276583
        yaw: 0.005490170043530599
        pitch: 0.009240184383341152
        depth_outer: 0.2223594253377469
  - made_by: auv tune
    date: '2026-12-12'
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 60
    objective: mean RMSE (rad or m) over seeds x references, x (1 + fin-rate excess
      over 20 deg/s); unstable = 10 x amplitude
    objective_values:
      rnf:
        depth_outer: 0.09926284995578442
  - made_by: auv tune
    date: '2026-12-12'
    seeds:
    - 101
    - 102
    - 103
    references:
    - sine
    - random
    duration_s: 300.0
    max_evals: 60
    objective: mean RMSE (rad or m) over seeds x references, x (1 + fin-rate excess
      over 20 deg/s); unstable = 10 x amplitude
    objective_values:
      rnf:
        depth_outer: 0.10205448060075195
gains:
  plain:
    rudder:
      kp: 1.5003302646318957
      ki: 42.30155391039167
      kd: 0.03927139278314227
    yaw:
      kp: 11.868118220098623
      ki: 0.11519588336244767
      kd: 5.827016661155457
    pitch:
      kp: 32.45754450600928
      ki: 32.64160169545004
      kd: 11.359161649127234
    depth_outer:
      kp: 0.10741425016028905
      ki: 0.16579850507765787
      kd: 0.0018961350457655406
  ff:
    rudder:
      kp: 0.04344959318029323
      ki: 3.3379014207879782
      kd: 0.04551973891864358
      kff_rate: 0.035148767803642886
      preview_steps: 6
    yaw:
      kp: 13.14315022293344
      ki: 0.6548896919726315
      kd: 8.820248393931353
      kff_rate: 0.08947816537310099
      preview_steps: 6
    pitch:
      kp: 29.961652018747664
      ki: 7.655451871465197
      kd: 8.484216812540476
      kff_rate: 0.003942733542036033
      preview_steps: 6
    depth_outer:
      kp: 0.12921348059603105
      ki: 0.11787783219539949
      kd: 0.0006171057289996603
      kff_rate: 0.06423456174199126
      preview_steps: 6
  lqi:
    rudder:
      q_output: 6.689701995506233e-31
      q_integral: 3.1021293003987212e+29
    yaw:
      q_output: 136.10730626295245
      q_rate: 0.06255387820203585
      q_integral: 84.1156174479252
    pitch:
      q_output: 519.4126115150633
      q_rate: 0.16753284354302864
      q_integral: 2452.8047959888645
    depth:
      q_output: 1.6730364314646768
      q_rate: 10.404004339507866
      q_integral: 8.412571953625903
  rnf:
    rudder:
      kp: 1.0
      kd: 0.0
    yaw:
      kp: 7.0
      kd: 7.0
      rho: 0.7
      u_nn_max: 0.17453292519943295
      rate_sat_max: 0.4
    pitch:
      kp: 15.0
      kd: 7.0
    depth_outer:
      kp: 0.2289936854654574
      ki: 0.10252449136816526
      kd: 0.002764777824125192
      kff_rate: 0.002629721063768854
      preview_steps: 6
