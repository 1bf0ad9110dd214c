# Detection noise of YOLOv3-tiny (1280x736 input, confidence threshold 0.20, rendered camera 90.00 deg, grid field of view +-44.0 deg) fitted by unik_calibrate
# to paper eq. 1, sigma^2(l) = coefficient * l^exponent, l in cells of 15.0 m, by maximum likelihood
# (one-sided Gaussian; outputs below the threshold censored). Written below: the fits to the rendered target rows (detection_*) and empty rows (empty_detection_*) (the camera world of world_node).
# rendered views (160, seed 1), target rows: coefficient 0.01829, exponent 3.272 (sigma at 1/2/3/5 cells: 0.1352 / 0.4203 / 0.8159 / 1.882; 454 samples, 454 targets, log-likelihood -34.38)
# rendered views, empty rows: coefficient 0.004127, exponent 0 (sigma at 1/2/3/5 cells: 0.06424 / 0.06424 / 0.06424 / 0.06424; 1618 samples, 0 targets, log-likelihood -2.996); no false alarm in any of them, so no maximum-likelihood fit: the largest constant sigma with 95% confidence
# rendered views, all rows: coefficient 0.01248, exponent 1.64 (sigma at 1/2/3/5 cells: 0.1117 / 0.1973 / 0.2751 / 0.4182; 2072 samples, 454 targets, log-likelihood -1694)
sensor:
  detection_coefficient: 1.828647e-02  # sigma^2(l) = coefficient * l^exponent, l in cells, of targets (DetectionNoiseModel::coefficient)
  detection_exponent: 3.271921e+00  # DetectionNoiseModel::exponent
  empty_detection_coefficient: 4.126722e-03  # sigma^2(l) of empty cells
  empty_detection_exponent: 0.000000e+00
  report_threshold: 2.000000e-01  # the detector's confidence threshold: readings below it are censored (reported as 0)
