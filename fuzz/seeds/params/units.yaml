base: ../thesis.yaml
synchronizer:
  x_ring: 2.5 mm
  alpha_c: 0.139626 rad
  R_c: 41000 µm
scenario:
  w_cc: 2000 rpm
