# Detection noise of YOLOv3-tiny (960x544 input, confidence threshold 0.20, rendered camera 90.00 deg, grid field of view +-45.0 deg) fitted by unik_calibrate
# to paper eq. 1, sigma^2(l) = coefficient * l^exponent, l in cells of 15.0 m, by maximum likelihood
# (one-sided Gaussian; outputs below the threshold censored). Written below: the fits to the rendered target rows (detection_*) and empty rows (empty_detection_*) (the camera world of world_node).
# rendered views (160, seed 1), target rows: coefficient 0.07277, exponent 4.76 (sigma at 1/2/3/5 cells: 0.2698 / 1.404 / 3.685 / 12.43; 479 samples, 479 targets, log-likelihood -139.1)
# rendered views, empty rows: coefficient 0.003817, exponent 0 (sigma at 1/2/3/5 cells: 0.06178 / 0.06178 / 0.06178 / 0.06178; 2482 samples, 0 targets, log-likelihood -2.996); no false alarm in any of them, so no maximum-likelihood fit: the largest constant sigma with 95% confidence
# rendered views, all rows: coefficient 0.05435, exponent 0.6553 (sigma at 1/2/3/5 cells: 0.2331 / 0.2926 / 0.3342 / 0.3951; 2961 samples, 479 targets, log-likelihood -3257)
sensor:
  detection_coefficient: 7.276731e-02  # sigma^2(l) = coefficient * l^exponent, l in cells, of targets (DetectionNoiseModel::coefficient)
  detection_exponent: 4.759892e+00  # DetectionNoiseModel::exponent
  empty_detection_coefficient: 3.816525e-03  # sigma^2(l) of empty cells
  empty_detection_exponent: 0.000000e+00
  report_threshold: 2.000000e-01  # the detector's confidence threshold: readings below it are censored (reported as 0)
