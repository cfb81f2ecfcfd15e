name: paper
description: >
  Table 1 of the paper with the usual hydrodynamic signs (damping derivatives negative),
  Y_delta read as 80.47 N/rad (8047 reads as a lost decimal point: with it the sway force
  of the rudder dominates and the yaw control effect flips sign), and M_delta = N_delta
  (not in the paper; a cruciform tail has equal rudder and stern-plane authority).
parameters:
  m:        {value: 250.0,  unit: kg,     source: "paper Table 1"}
  g:        {value: 9.81,   unit: m/s^2,  source: "paper Table 1"}
  u0:       {value: 2.0,    unit: m/s,    source: "paper Table 1"}
  x_G:      {value: -0.15,  unit: m,      source: "paper Table 1"}
  z_G:      {value: 0.03,   unit: m,      source: "paper Table 1"}
  z_B:      {value: 0.0,    unit: m,      source: "paper Table 1"}
  I_z:      {value: 140.0,  unit: kg*m^2, source: "paper Table 1 (I_zz)"}
  I_y:      {value: 150.0,  unit: kg*m^2, source: "paper Table 1 (I_yy)"}
  W:        {value: 2452.5, unit: N,      source: "m*g; neutrally buoyant (W = B), not in the paper"}
  Y_vdot:   {value: -250.0, unit: kg,     source: "paper Table 1"}
  Y_rdot:   {value: 10.0,   unit: kg*m,   source: "paper Table 1"}
  N_vdot:   {value: 10.0,   unit: kg*m,   source: "paper Table 1 (printed as a second 'N_v', 10 kg.m)"}
  N_rdot:   {value: -30.0,  unit: kg*m^2, source: "paper Table 1"}
  Y_v:      {value: -100.0, unit: N*s/m,  source: "paper Table 1 |100|, sign: damping (Fossen)"}
  Y_r:      {value: 100.0,  unit: N*s,    source: "paper Table 1 (100), sign as printed"}
  N_v:      {value: -300.0, unit: N*s,    source: "paper Table 1 |300|, sign: Munk-moment-like, usual"}
  N_r:      {value: -300.0, unit: N*m*s,  source: "paper Table 1 |300|, sign: damping (Fossen)"}
  Y_delta:  {value: 80.47,  unit: N/rad,  source: "paper Table 1 '8047' read as 80.47 (lost decimal point)"}
  N_delta:  {value: -76.0,  unit: N*m/rad, source: "paper Table 1"}
  M_qdot:   {value: -30.0,  unit: kg*m^2, source: "paper Table 1"}
  M_q:      {value: -300.0, unit: N*m*s,  source: "paper Table 1 |300|, sign: damping (Fossen)"}
  M_delta:  {value: -76.0,  unit: N*m/rad, source: "not in the paper; = N_delta (cruciform tail)"}
fins:
  max_angle: {value: 25.0, unit: deg,   source: "paper (±25°)"}
  max_rate:  {value: 30.0, unit: deg/s, source: "typical AUV fin servo (DESIGN.md §5)"}
  time_constant: {value: 0.1, unit: s,  source: "first-order servo lag (DESIGN.md §5)"}
