# Monte-Carlo sweep of the 3-2 downshift preselection over the oil temperature
# (SPEC 3.8), from a cold start to a hot gearbox:
#   railcal batch params/scenarios/downshift_3_2_cold_sweep.yaml
#
# scenario.T_oil scales both oil viscosities (clutch_drag.mu_cd and
# synchronizer.mu_oil) from their Table 2 values at oil.T_ref = 40 degC by
# Walther's equation: x2.37 at 20 degC, x1.50 at 30 degC, x0.30 at 80 degC.
# Cold oil drags the open shaft towards engine speed, against the cone: with
# the nominal drag the downshift stops synchronizing just above 30 degC
# (SYNC_FAIL at 30 degC, 448 ms at 31 degC, 206 ms at 40 degC), so the cold end
# of this band holds the failures; the report's block-out and failure rates by
# T_oil bin show where.
base: downshift_3_2_supervisor.yaml
spread:
  # spline alignment at x_gear: uniform over one pitch
  scenario.z: uniform(-pitch/2, pitch/2)
  # oil temperature: bare numbers are degC; "303.15 K" works too
  scenario.T_oil: uniform(30 degC, 110 degC)
sampling: {plan: mc, samples: 10000, seed: 1}
