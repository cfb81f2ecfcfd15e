# Made by `auv tune` (auv_bringup/tuning.py); do not edit by hand.
provenance:
  made_by: auv tune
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
gains:
  rnf:
    depth_outer:
      kp: 0.30030451854126566
      ki: 0.07511781068528876
      kd: 0.005028031217004551
      kff_rate: 0.0016939357243786943
      preview_steps: 6
  plain:
    rudder:
      kp: 2.356452931701474
      ki: 40.92191523896855
      kd: 0.006004773623803765
    yaw:
      kp: 13.44385230606511
      ki: 0.31278801222981256
      kd: 3.6974149493268316
    pitch:
      kp: 16.825267640068667
      ki: 8.961952651633023
      kd: 4.640715985344545
    depth_outer:
      kp: 0.1295114799291293
      ki: 0.15635578099689285
      kd: 0.006928332443249044
  ff:
    rudder:
      kp: 0.1776954793141908
      ki: 3.4919210122182
      kd: 0.09366760748697082
      kff_rate: 0.057982700216451834
      preview_steps: 6
    yaw:
      kp: 15.633923991409192
      ki: 0.43264757563660555
      kd: 9.00069875678043
      kff_rate: 0.06040071643144804
      preview_steps: 6
    pitch:
      kp: 13.669396930787016
      ki: 3.020559180276021
      kd: 0.44949108274613325
      kff_rate: 0.145074289338058
      preview_steps: 6
    depth_outer:
      kp: 0.2264380014290579
      ki: 0.16409106694353615
      kd: 0.11683051916564745
      kff_rate: 0.39264143632190646
      preview_steps: 6
