# The camera sensor of sim_team.launch sensor:=camera: detector_node measures
# rendered RGB-D views (YOLOv3-tiny, 90 deg camera). The field of view is the
# paper's up to 5 cells but +-44 deg: the cells exactly on the +-45 deg edges
# (the diagonals) are half outside a 90 deg camera, and a person standing in
# the outer half is never seen, which would read as strong evidence of no
# target. The detection noise below is the calibration at 1280x736 and +-44 deg
# (config/perception/detection_noise_camera_1280x736_44deg.yaml): targets fade
# with distance, empty cells never read above the detector's threshold (their
# sigma is the 95% bound of that; docs/sensor_model.md). The launch files load
# the calibration of the chosen input size after this file, so these four
# lines only matter when this file is loaded alone (or by unik_sim --sensor).
sensor:
  fov_half_angle_deg: 44.0             # [deg]
  max_range_cells: 5.0                 # [cells]
  detection_coefficient: 1.828647e-02  # sigma^2(l) = coefficient * l^exponent (1280x736, +-44 deg fit)
  detection_exponent: 3.271921e+00
  empty_detection_coefficient: 4.126722e-03  # empty cells: constant sigma 0.064
  empty_detection_exponent: 0.0
  # [cells] r_u: the box depth is within 0.05 m of the truth and people stand
  # within 0.3 cells of their cell's centre, so detections land in their cell;
  # the filters keep a half-cell location field.
  location_sigma_cells: 0.5
  # YOLO reports no box below its confidence threshold (detector/
  # confidence_threshold, 0.20): a cell read 0 says only "below 0.20", and the
  # occupancy filter reads it as that probability (docs/occupancy.md).
  report_threshold: 0.2
