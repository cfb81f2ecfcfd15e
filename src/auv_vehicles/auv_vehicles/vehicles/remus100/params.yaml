name: remus100
description: >
  REMUS 100, Prestero (2001) combined nonlinear coefficients linearised at u0 = 1.5 m/s:
  Y_v = Y_uv u0, Y_r = Y_ur u0, N_v = N_uv u0, N_r = N_ur u0, M_q = M_uq u0,
  Y_delta = Y_uudr u0^2, N_delta = N_uudr u0^2, M_delta = M_uuds u0^2.
  Coefficient values as quoted from Prestero's thesis tables; neutral buoyancy assumed
  (the thesis has B slightly above W).
parameters:
  m:        {value: 30.48,  unit: kg,     source: "Prestero 2001"}
  g:        {value: 9.81,   unit: m/s^2,  source: "standard gravity"}
  u0:       {value: 1.5,    unit: m/s,    source: "Prestero 2001 nominal speed"}
  x_G:      {value: 0.0,    unit: m,      source: "Prestero 2001"}
  z_G:      {value: 0.0196, unit: m,      source: "Prestero 2001"}
  z_B:      {value: 0.0,    unit: m,      source: "Prestero 2001 (origin at centre of buoyancy)"}
  I_z:      {value: 3.45,   unit: kg*m^2, source: "Prestero 2001"}
  I_y:      {value: 3.45,   unit: kg*m^2, source: "Prestero 2001"}
  W:        {value: 299.0,  unit: N,      source: "Prestero 2001 (W = m g)"}
  Y_vdot:   {value: -35.5,  unit: kg,     source: "Prestero 2001"}
  Y_rdot:   {value: 1.93,   unit: kg*m,   source: "Prestero 2001"}
  N_vdot:   {value: 1.93,   unit: kg*m,   source: "Prestero 2001"}
  N_rdot:   {value: -4.88,  unit: kg*m^2, source: "Prestero 2001"}
  Y_v:      {value: -42.9,  unit: N*s/m,  source: "Y_uv = -28.6 kg/m times u0"}
  Y_r:      {value: 7.83,   unit: N*s,    source: "Y_ur = 5.22 kg times u0"}
  N_v:      {value: -36.0,  unit: N*s,    source: "N_uv = -24.0 kg times u0"}
  N_r:      {value: -3.0,   unit: N*m*s,  source: "N_ur = -2.00 kg*m times u0"}
  Y_delta:  {value: 21.69,  unit: N/rad,  source: "Y_uudr = 9.64 kg/(m rad) times u0^2"}
  N_delta:  {value: -13.84, unit: N*m/rad, source: "N_uudr = -6.15 kg/rad times u0^2"}
  M_qdot:   {value: -4.88,  unit: kg*m^2, source: "Prestero 2001"}
  M_q:      {value: -3.0,   unit: N*m*s,  source: "M_uq = -2.00 kg*m times u0"}
  M_delta:  {value: -13.84, unit: N*m/rad, source: "M_uuds = -6.15 kg/rad times u0^2"}
fins:
  max_angle: {value: 20.0, unit: deg,   source: "REMUS fin limit (±20°)"}
  max_rate:  {value: 30.0, unit: deg/s, source: "DESIGN.md §5"}
  time_constant: {value: 0.1, unit: s,  source: "DESIGN.md §5"}
