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
gains:
  plain:
    rudder:
      kp: 2.356452931701474
      ki: 40.92191523896855
      kd: 0.006004773623803765
    yaw:
      kp: 7.1359654517901445
      ki: 0.11178989225154491
      kd: 5.202749818245107
    pitch:
      kp: 11.437141326056947
      ki: 3.011218997455416
      kd: 0.3880223420649418
    depth_outer:
      kp: 0.14306552182131171
      ki: 0.24847173680453474
      kd: 0.0033325179775825203
  ff:
    rudder:
      kp: 0.1776954793141908
      ki: 3.4919210122182
      kd: 0.09366760748697082
      kff_rate: 0.057982700216451834
      preview_steps: 6
    yaw:
      kp: 7.030440153119185
      ki: 0.06282105394359278
      kd: 6.496340035704566
      kff_rate: 0.33609240456288936
      preview_steps: 6
    pitch:
      kp: 11.43808761434063
      ki: 2.5112066747930455
      kd: 0.4513170454138114
      kff_rate: 0.2811090686434349
      preview_steps: 6
    depth_outer:
      kp: 0.21160545105011874
      ki: 0.1202299949902105
      kd: 0.03916620825429969
      kff_rate: 0.4183021591518564
      preview_steps: 6
