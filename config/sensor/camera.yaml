# The camera sensor of sim_team.launch sensor:=camera: the paper's 90 deg field
# of view up to 5 cells, with detector_node measuring rendered RGB-D views.
# The detection noise below is the calibrated YOLOv3-tiny at 960x544
# (config/perception/detection_noise_camera_960x544.yaml); the launch files load
# the calibration file of the chosen input size after this file, so these two
# lines only matter when this file is loaded alone.
sensor:
  fov_half_angle_deg: 45.0           # [deg]
  max_range_cells: 5.0               # [cells]
  detection_coefficient: 7.276731e-02  # sigma^2(l) = coefficient * l^exponent (960x544 fit)
  detection_exponent: 4.759892e+00
  # [cells] r_u: the box depth is within 0.05 m of the truth and people stand
  # within 0.3 cells of their cell's centre, so detections land in their cell;
  # the filters keep a half-cell location field.
  location_sigma_cells: 0.5
