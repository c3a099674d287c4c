# A vehicle's WLTC (class 3b) from a 20 degC cold start, every preselection of
# the drive cycle simulated as one preselection of the thesis' synchronizer
# under supervisor control (SPEC 10):
#   railcal cycle params/scenarios/wltc_cold_start_cycle.yaml --events
#   railcal cycle params/scenarios/wltc_cold_start_cycle.yaml --vehicles 100
#
# The trace makes 197 preselections in 23.266 km (one per second of the WLTC at
# most). The oil warms from 20 degC towards 90 degC with a 900 s time constant,
# so the first ~200 s are below 30 degC, where the thesis' synchronizer no
# longer synchronizes the 3->2 downshift against the cold clutch drag.
base: downshift_3_2_supervisor.yaml
cycle:
  speed: ../cycles/wltc_class3b.csv   # t_s, v_kmh; relative to this file
  vehicle: {r_dyn: 0.31 m, i_final: 4.1}
  shift: {n_up: 2000 rpm, n_down: 1200 rpm, v_min: 5 km/h, a_pre: 0.1 m/s^2}
  w_oc_ratio: 0.7
  oil: {T_start: 20 degC, T_end: 90 degC, tau: 900 s}
  repeat: 1
  life_km: 250000
spread:
  # parts: drawn once per vehicle; z: per event
  scenario.z: uniform(-pitch/2, pitch/2)
  clutch_drag.h_cd: ±10%
  synchronizer.mu_solid: truncnormal(0.09, 0.005, 0.08, 0.10)
  synchronizer.k_spring: ±15%
