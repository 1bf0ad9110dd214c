# Far sight: full frame plus enlarged tiles of the horizon band (unik_calibrate --tiles on --views 100 --fov-half-angle 44 --input-size 1280x736).
# Detection noise of YOLOv3-tiny (1280x736 input, confidence threshold 0.20, rendered camera 90.00 deg, grid field of view +-44.0 deg) fitted by unik_calibrate
# to paper eq. 1, sigma^2(l) = coefficient * l^exponent, l in cells of 15.0 m, by maximum likelihood
# (one-sided Gaussian; outputs below the threshold censored). Written below: the fit to the rendered target rows (the camera world of world_node).
# rendered views (100, seed 1), target rows: coefficient 0.008601, exponent 1.178 (sigma at 1/2/3/5 cells: 0.09274 / 0.1395 / 0.1771 / 0.2393; 282 samples, 282 targets, log-likelihood 285.3)
# rendered views, all rows: coefficient 0.006261, exponent 0.6743 (sigma at 1/2/3/5 cells: 0.07912 / 0.09995 / 0.1146 / 0.1361; 1347 samples, 282 targets, log-likelihood 100)
sensor:
  detection_coefficient: 8.601203e-03  # sigma^2(l) = coefficient * l^exponent, l in cells (DetectionNoiseModel::coefficient)
  detection_exponent: 1.178021e+00  # DetectionNoiseModel::exponent
  report_threshold: 2.000000e-01  # the detector's confidence threshold: readings below it are censored (reported as 0)
