# The colder operating point of downshift_3_2_blockout_tune.yaml: the same
# calibration and spreads, the clutch oil 11 % more viscous (more drag): with
# Table 2's 0.0315 Pa s held at oil.T_ref = 40 degC, about 37 degC oil for the
# assumed fluid (model.md 5.1); only mu_cd changes, not mu_oil as T_oil would.
base: downshift_3_2_blockout_tune.yaml
clutch_drag:
  mu_cd: 0.035               # Pa s (0.0315 in the warm point)
