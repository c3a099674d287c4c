# Monte-Carlo sweep of the 3-2 downshift preselection (supervisor control):
#   railcal batch params/scenarios/downshift_3_2_sweep.yaml
#
# The nominal downshift is marginal on clutch drag: Liu's drag pulls the open
# shaft towards 2000 rpm and works against the cone once it passes it, so
# +45 % of clutch-oil viscosity alone (mu_cd 0.0457 Pa s) already turns it into
# a SYNC_FAIL (+40 % still engages, in 352 ms instead of 206 ms). The spreads
# below are the everyday variation of a production gearbox. Their worst corners
# do fail: of the 64 corners of mu_cd, h_cd, mu_solid, w_cc, z and J_red, the 4
# with thick oil, a tight gap, a worn cone and a high engine speed together are
# SYNC_FAILs; all others engage, and so do nearly all random samples.
base: downshift_3_2_supervisor.yaml
spread:
  # spline alignment at x_gear: uniform over one pitch (also the default when
  # scenario.z is not named; `scenario.z: none` keeps it at scenario.z)
  scenario.z: uniform(-pitch/2, pitch/2)
  # clutch-oil viscosity: the nominal 0.0315 Pa s is Table 2's value, which the
  # model holds at oil.T_ref = 40 degC (scenario.T_oil: none runs at it, model.md
  # 5.1); for the assumed fluid +-20 % is the oil at about 35-46 degC, not a warm
  # gearbox (80 degC is x0.30: set scenario.T_oil for that). Its thick end stays
  # well short of the +45 % that fails on drag alone
  clutch_drag.mu_cd: ±20%
  # oil gap between the open clutch's plates: tolerance stack and plate wear
  clutch_drag.h_cd: ±10%
  # reduced inertia of the open shaft K2 with its clutch (2nd is an even gear),
  # and of the idler gear 2: a few % from castings and machining
  gearbox.J_red.even: normal(0.105 kg m^2, 0.003 kg m^2)
  gearbox.J_gear.2: normal(0.0009, 0.00003)        # kg m^2
  # detent spring stiffness: +-15 % production tolerance
  synchronizer.k_spring: ±15%
  # cone friction: 0.09 new, dropping with wear of the lining; bounded by a
  # worn-out cone (0.08) and a fresh, rough one (0.10)
  synchronizer.mu_solid: truncnormal(0.09, 0.005, 0.08, 0.10)
  # driving speeds: engine speed in a band of +-5 % around 2000 rpm, the free
  # open shaft within +-50 rpm of 1400 rpm
  scenario.w_cc: uniform(1900 rpm, 2100 rpm)
  scenario.w_oc: uniform(1350 rpm, 1450 rpm)
sampling: {plan: mc, samples: 10000, seed: 1}
