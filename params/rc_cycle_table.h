/* rc_cycle_table.h - the one list of the keys of the cycle: section (SPEC 10).
 *
 * Each row declares a key once:
 *   X(id, key, field, type, unit, def, lo, hi, flags, doc_default, help)
 * id           RC_CK_<id>, the key's index (where[] of rc_cycle_spec)
 * key          key below cycle: ("vehicle.r_dyn" is r_dyn: under vehicle:)
 * field        member of struct rc_cycle_spec that holds the value
 * type         PATH (a file name, resolved against the cycle file's directory),
 *              REAL (a real with an optional unit, stored in the key's unit),
 *              INT (a whole number)
 * unit         the unit of a bare number and of the stored value ("-" none)
 * def          the default, a C expression (the SPEC 10 values); a PATH has none
 *              and is required; NAN: absent (a key beyond the SPEC that then
 *              takes another key's value)
 * lo, hi       range of a number (inclusive unless flags say RC_LO_OPEN /
 *              RC_HI_OPEN)
 * doc_default  the default column of the reference (Markdown)
 * help         the meaning column of the reference (Markdown)
 *
 * The structured entries (oil: none, per_gear:) are read by their own code in
 * params/rc_cycle.c and listed in RC_CYCLE_GROUP_TABLE. Everything else comes
 * from this list: the enum, the fields, the defaults, the reader of each key
 * and the table `railcal params keys cycle` prints (docs/cycle.md). */
#ifndef RC_CYCLE_TABLE_H
#define RC_CYCLE_TABLE_H

#define RC_CYCLE_TABLE(X)                                                                     \
  X(SPEED, "speed", speed, PATH, "-", "", 0, 0, 0, "(required)",                              \
    "the speed trace: a CSV file (relative to the cycle file) with a header `t_s,v_kmh` "     \
    "(t in s, strictly increasing; v in km/h, >= 0), `#` comment lines")                     \
  X(R_DYN, "vehicle.r_dyn", r_dyn, REAL, "m", 0.31, 0, 10, RC_LO_OPEN, "0.31 m",              \
    "dynamic tyre radius")                                                                    \
  X(I_FINAL, "vehicle.i_final", i_final, REAL, "-", 4.1, 0, 100, RC_LO_OPEN, "4.1",           \
    "final drive ratio")                                                                      \
  X(N_UP, "shift.n_up", n_up, REAL, "rad/s", 2000.0 * RC_CYCLE_RPM, 0, 1e4, RC_LO_OPEN,       \
    "2000 rpm", "engine speed above which the gear goes up one (up to 7)")                   \
  X(N_DOWN, "shift.n_down", n_down, REAL, "rad/s", 1200.0 * RC_CYCLE_RPM, 0, 1e4, RC_LO_OPEN, \
    "1200 rpm", "engine speed below which the gear goes down one (down to 1); below n_up")   \
  X(V_MIN, "shift.v_min", v_min, REAL, "m/s", 5.0 / 3.6, 0, 100, 0, "5 km/h",                 \
    "below this speed the car is in 1st and no event is counted")                            \
  X(A_PRE, "shift.a_pre", a_pre, REAL, "m/s^2", 0.1, 0, 100, 0, "0.1 m/s^2",                  \
    "acceleration beyond which the preselection direction turns up (or down below -a_pre)")  \
  X(W_OC_RATIO, "w_oc_ratio", w_oc_ratio, REAL, "-", 0.7, 0, 10, 0, "0.7",                    \
    "open-shaft speed at the command / closed-clutch (engine) speed")                         \
  X(W_OC_RATIO_UP, "w_oc_ratio_up", w_oc_ratio_up, REAL, "-", NAN, 0, 10, 0,                  \
    "absent: w_oc_ratio",                                                                     \
    "beyond SPEC 10: w_oc_ratio of the upshift events (target above the current gear) "       \
    "only; absent, every event takes w_oc_ratio (the SPEC). Below an upshift's ratio step "   \
    "i_target/i_current the gear is sped up as in a downshift; a DCT's dragged open shaft "   \
    "suggests about 1 (docs/cycle.md, Limits)")                                               \
  X(T_START, "oil.T_start", T_start, REAL, "degC", 20.0, -40, 150, 0, "20 degC",              \
    "oil temperature at the start of the first cycle")                                        \
  X(T_END, "oil.T_end", T_end, REAL, "degC", 90.0, -40, 150, 0, "90 degC",                    \
    "warm oil temperature the gearbox tends to")                                              \
  X(TAU, "oil.tau", tau, REAL, "s", 900.0, 0, 1e9, RC_LO_OPEN, "900 s",                       \
    "warm-up time constant: T_oil = T_end - (T_end - T_start) exp(-t/tau)")                 \
  X(REPEAT, "repeat", repeat, INT, "-", 1, 1, 1000, 0, "1",                                   \
    "cycles driven one after the other by each vehicle")                                      \
  X(LIFE_KM, "life_km", life_km, REAL, "km", 250000.0, 0, 1e8, RC_LO_OPEN, "250000 km",       \
    "a vehicle's life, for the extrapolation of the friction work")

/* rows of the reference after the keys: X(key, unit, doc_default, help) */
#define RC_CYCLE_GROUP_TABLE(X)                                                               \
  X("oil", "-", "the oil.* values", "`none`: no warm-up, every event at `scenario.T_oil` "    \
    "(which may then be spread per vehicle)")                                                 \
  X("per_gear.G.KEY", "the key's", "none",                                                    \
    "a parameter for the preselections of target gear G (1-7, R) only, e.g. "                \
    "`per_gear: {1: {synchronizer.R_c: 45 mm}}`; a numeric key, not one the cycle sets "      \
    "nor a spread one")

#endif
