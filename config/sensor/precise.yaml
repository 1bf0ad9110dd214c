# A better sensor than the paper's: a tenth of its detection variance and a
# quarter of its location noise (for debugging plans and launch files).
sensor:
  fov_half_angle_deg: 45.0
  max_range_cells: 5.0
  detection_coefficient: 0.0005
  detection_exponent: 2.0
  location_sigma_cells: 0.25
