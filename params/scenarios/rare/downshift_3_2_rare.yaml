# Rare failures of the 3-2 downshift (railcal rare, docs/rare.md): the shipped
# sweep with a wider clutch-oil viscosity band, +-23 % instead of +-20 % of the
# 40 degC value (the oil at about 34-47 degC: see downshift_3_2_sweep.yaml), so
# that the thick-oil corner with a tight gap and a worn cone
# SYNC_FAILs about once in a thousand preselections:
#   railcal rare params/scenarios/rare/downshift_3_2_rare.yaml --failures SYNC_FAIL
# Plain Monte-Carlo of 10^6 samples (seed 1) measured the failure rate that
# tests/app/rare_reference.txt holds; subset simulation finds it in ~2 % of
# those runs.
base: ../downshift_3_2_sweep.yaml
spread:
  clutch_drag.mu_cd: ±23%
