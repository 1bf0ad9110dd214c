# detector_node (robot.launch detector:=true loads the sensor file, the robot
# config (for grid/*), then this file). robot_id and seed come from the launch
# arguments. Paths of model files are relative to model_dir.
detector:
  model_dir: ""                  # empty: the build's .deps/models ($UNIK_MODELS), where scripts/setup puts YOLOv3-tiny
  cfg: yolov3-tiny.cfg           # Darknet network; full YOLOv3: Debian's darknet ships yolov3.cfg
  weights: yolov3-tiny.weights
  names: coco.names
  classes: [person]              # classes of interest (names in `names`)
  input_width: 960               # [px] network input, multiple of 32 (960x544: 1280x720 at 3/4 scale)
  input_height: 544
  confidence_threshold: 0.2      # weaker boxes are dropped (the calibration's censoring threshold)
  nms_threshold: 0.4
  tiles:                         # far sight: the network also runs on enlarged tiles of the horizon band
    enabled: true                # measured better: docs/perception/far_sight.md
    near_cells: 2.0              # [cells] the band holds people from this ground range ...
    far_cells: 5.0               # [cells] ... to this one; its rows follow the camera's height and pitch (tf)
    person_height: 1.75          # [m] the far people's head row
    ground_relief: 0.0           # [m] people stand on ground up to this much above or below the camera's (terrain); 0: flat
    margin: 6                    # [px] added above and below the band
    tile_width: 320              # [px] of the image; tiles span the band's height
    overlap: 48                  # [px] between neighbouring tiles, wider than a far person
    scale: 3.0                   # tiles are enlarged this much for the network (sides rounded up to 32)
    containment_threshold: 0.5   # a box this much inside a stronger one is the same person
  person_check:                  # drop detections (full frame and tiles) that at their depth are no standing person
    enabled: true                # measured better with trees, the same without: docs/perception/far_sight.md
    min_height: 0.0              # [m] box height x depth / fy below this: too short (YOLOv3-tiny often boxes only the torso)
    max_height: 2.6              # [m] above this: too tall (a trunk, a post)
    min_top_height: 0.8          # [m] the box's top lower above the camera's flat ground: no head there (a rock, a bush)
    max_ground_gap: 1.5          # [m] the box's bottom further above or below the camera's flat ground: not standing on it
  depth_kind: planar             # planar (REP 118, AirSim DepthPlanar) | euclidean (distance from the optical centre)
  add_range_noise: false         # paper eq. 2, r_u = sensor/location_sigma_cells: for a perfect simulated depth map
  boot_epoch: -1                 # -1: the wall clock at start [us since 1970] (a restarted detector's measurements are new)
  map_frame: map                 # the grid's frame; the camera pose is looked up from it at each image's stamp
  mode: continuous               # triggered: answer measure_request only (robot.launch sets it on robots)
  max_frame_age: 1.0             # [s] drop a frame older than this when its turn comes; 0: never
  tf_timeout: 0.2                # [s] wait this long for the camera's transform at the image's stamp
  warn_period: 5.0               # [s] at most one warning per reason per period
  no_publisher_warning: 5.0      # [s] after start, warn about camera topics without a publisher
  subscribers:
    # Queues of 1: the newest frame wins while the network runs, none is queued.
    image:       {topic: camera/color/image_raw, queue_size: 1}
    depth:       {topic: camera/aligned_depth_to_color/image_raw, queue_size: 1}
    camera_info: {topic: camera/color/camera_info, queue_size: 1}
  publishers:
    measurements: {topic: measurements, queue_size: 10, latch: false}
