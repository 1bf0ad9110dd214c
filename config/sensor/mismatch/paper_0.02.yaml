# The paper's sensor (paper.yaml) with sigma^2(l) = 0.02 l^2: twice the
# 0.01 l^2 of the Bayes-limit runs' ground truth (docs/results.md, "Bayes
# limit"), as the agents' believed sensor (--agent-sensor).
sensor:
  fov_half_angle_deg: 45.0     # [deg] cells within +-this of the heading
  max_range_cells: 5.0         # [cells]
  detection_coefficient: 0.02  # sigma^2(l) = coefficient * l^exponent, l in cells
  detection_exponent: 2.0
  location_sigma_cells: 1.0    # [cells] r_u, perceived range = true range + N(0, r_u^2)
