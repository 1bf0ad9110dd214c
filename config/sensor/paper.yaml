# The sensing model of the paper (Section II): a 90 deg field of view up to
# 5 cells ahead, detection noise sigma^2(l) = 0.005 l^2 (eq. 1) and radial
# location noise r_u = 1 cell (eq. 2). world_node simulates it; the robots'
# filters model the noise the same way.
sensor:
  fov_half_angle_deg: 45.0     # [deg] cells within +-this of the heading
  max_range_cells: 5.0         # [cells]
  detection_coefficient: 0.005 # sigma^2(l) = coefficient * l^exponent, l in cells
  detection_exponent: 2.0
  location_sigma_cells: 1.0    # [cells] r_u, perceived range = true range + N(0, r_u^2)
