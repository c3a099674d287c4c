# A ppm-level calibration of the 3-2 downshift (railcal rare, docs/rare.md): the
# shipped sweep with the clutch-oil viscosity held to normal(0.0315, 0.0014) Pa s
# (sd 4.4 % of nominal: a regulated oil temperature) instead of +-20 %. Its
# thick-oil tail still meets a tight gap, a worn cone and a high engine speed,
# but only a few times in a million preselections (SYNC_FAIL); plain
# Monte-Carlo would need ~10^8 runs to see it. Estimate:
#   railcal rare params/scenarios/rare/downshift_3_2_ppm.yaml --failures SYNC_FAIL
base: ../downshift_3_2_sweep.yaml
spread:
  clutch_drag.mu_cd: normal(0.0315, 0.0014)   # Pa s
