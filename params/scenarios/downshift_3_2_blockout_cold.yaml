# The colder operating point of downshift_3_2_blockout_tune.yaml: the same
# calibration and spreads, the clutch oil 11 % more viscous (more drag).
base: downshift_3_2_blockout_tune.yaml
clutch_drag:
  mu_cd: 0.035               # Pa s (0.0315 in the warm point)
