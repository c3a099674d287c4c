base: downshift_3_2_tune.yaml
spread:
  scenario.z: none
  synchronizer.mu_solid: truncnormal(0.09, 0.005, 0.08, 0.1)
tune:
  maxeval: 3
