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
  max_evals: 50
  objective: mean RMSE (rad or m) over seeds x references; unstable = 10 x amplitude
  objective_values:
    plain:
      yaw: 0.017097374976430556
    ff:
      yaw: 0.013495547726081887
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
gains:
  plain:
    yaw:
      kp: 7.179237943902692
      ki: 0.10599670865097034
      kd: 5.241834242718715
    rudder:
      kp: 2.381476690329737
      ki: 43.40074379156479
      kd: 0.01508569315413237
    pitch:
      kp: 12.301310643005625
      ki: 2.804326267815397
      kd: 0.2286545327004581
    depth_outer:
      kp: 0.24254345200871522
      ki: 0.17118627638850592
      kd: 0.04310779234178762
  ff:
    yaw:
      kp: 6.7467184125306465
      ki: 0.0563061948634837
      kd: 5.957771195131304
      kff_rate: 1.9585178492861857
      preview_steps: 6
    rudder:
      kp: 0.19305639124046178
      ki: 3.378759923704912
      kd: 0.10697812577960908
      kff_rate: 0.05895269818472051
      preview_steps: 6
    pitch:
      kp: 11.596698888378304
      ki: 2.6389062858444126
      kd: 0.4315024305609478
      kff_rate: 0.14042776640189744
      preview_steps: 6
    depth_outer:
      kp: 0.22356875895200948
      ki: 0.13963416114387017
      kd: 0.06638691204751233
      kff_rate: 0.44571171371048046
      preview_steps: 6
