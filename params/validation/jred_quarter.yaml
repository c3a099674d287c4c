# Validation overlay (docs/validation.md, "J_red / 4"): the single-PI 3-2
# downshift with the reduced inertia of the open shaft K2 a quarter of Table 2's
# (0.105 / 4 kg m^2), as in the thesis' runs z = 3.722 and z = 0.871 (section
# 6.3.1: "the moment of inertia almost four times lower").
base: ../scenarios/downshift_3_2_single_pi.yaml
gearbox:
  J_red: {even: 0.02625}    # kg m^2 (Table 2: 0.105)
