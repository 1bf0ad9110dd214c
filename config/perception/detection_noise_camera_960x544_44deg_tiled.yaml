# Far sight: full frame plus enlarged tiles of the horizon band (unik_calibrate --tiles on --views 100 --fov-half-angle 44 --input-size 960x544).
# Detection noise of YOLOv3-tiny (960x544 input, confidence threshold 0.20, rendered camera 90.00 deg, grid field of view +-44.0 deg) fitted by unik_calibrate
# to paper eq. 1, sigma^2(l) = coefficient * l^exponent, l in cells of 15.0 m, by maximum likelihood
# (one-sided Gaussian; outputs below the threshold censored). Written below: the fit to the rendered target rows (the camera world of world_node).
# rendered views (100, seed 1), target rows: coefficient 0.02115, exponent 0.5731 (sigma at 1/2/3/5 cells: 0.1454 / 0.1774 / 0.1992 / 0.2306; 282 samples, 282 targets, log-likelihood 248.2)
# rendered views, all rows: coefficient 0.01219, exponent 0.2149 (sigma at 1/2/3/5 cells: 0.1104 / 0.1189 / 0.1242 / 0.1312; 1347 samples, 282 targets, log-likelihood 34.33)
sensor:
  detection_coefficient: 2.114559e-02  # sigma^2(l) = coefficient * l^exponent, l in cells (DetectionNoiseModel::coefficient)
  detection_exponent: 5.730755e-01  # DetectionNoiseModel::exponent
  report_threshold: 2.000000e-01  # the detector's confidence threshold: readings below it are censored (reported as 0)
