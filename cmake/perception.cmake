# Detector library and perception tools.
