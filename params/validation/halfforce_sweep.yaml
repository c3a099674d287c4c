# Validation overlay (docs/validation.md, "Half-force override, Monte-Carlo"):
# the everyday spread of the 3-2 downshift (downshift_3_2_sweep.yaml: z over one
# pitch, oil, gaps, inertias, spring, cone wear, driving speeds) with the
# thesis' second-set override at half the force maximum (0.525 A -> 4 bar ->
# 280 N) behind a weak INDEX PI (P only), so that the override does the work on
# a bad alignment.
base: ../scenarios/downshift_3_2_sweep.yaml
controller:
  index: {Kp: 60, Ki: 0}            # A/m, A/(m s) (defaults 150, 20000)
  override: {I_override: 0.525}     # A: 4 bar, half the 8 bar line limit
