name: paper-literal
description: >
  Table 1 exactly as printed, for the record: every damping derivative positive
  (M_q = N_r = N_v = 300, Y_v = Y_r = 100) and Y_delta = 8047. M_delta is not in the
  paper and is taken equal to N_delta. With these signs the damping terms destabilise
  the model; it is shipped to show why the `paper` set reads the table as it does.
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
  N_vdot:   {value: 10.0,   unit: kg*m,   source: "paper Table 1 (printed as a second 'N_v')"}
  N_rdot:   {value: -30.0,  unit: kg*m^2, source: "paper Table 1"}
  Y_v:      {value: 100.0,  unit: N*s/m,  source: "paper Table 1, as printed"}
  Y_r:      {value: 100.0,  unit: N*s,    source: "paper Table 1, as printed"}
  N_v:      {value: 300.0,  unit: N*s,    source: "paper Table 1, as printed"}
  N_r:      {value: 300.0,  unit: N*m*s,  source: "paper Table 1, as printed"}
  Y_delta:  {value: 8047.0, unit: N/rad,  source: "paper Table 1, as printed"}
  N_delta:  {value: -76.0,  unit: N*m/rad, source: "paper Table 1"}
  M_qdot:   {value: -30.0,  unit: kg*m^2, source: "paper Table 1"}
  M_q:      {value: 300.0,  unit: N*m*s,  source: "paper Table 1, as printed"}
  M_delta:  {value: -76.0,  unit: N*m/rad, source: "not in the paper; = N_delta"}
fins:
  max_angle: {value: 25.0, unit: deg,   source: "paper (±25°)"}
  max_rate:  {value: 30.0, unit: deg/s, source: "DESIGN.md §5"}
  time_constant: {value: 0.1, unit: s,  source: "DESIGN.md §5"}
