# world_node's camera mode: sim_team.launch sensor:=camera loads this after
# sim.yaml. The world renders each robot's RGB-D view at its action cell for
# the robot's detector_node and publishes no measurement of its own; lockstep
# waits for the detector's.
world:
  sensor: camera               # simulated | camera
  resend_period: 2.0           # [s] longer than one detection (0.2-0.5 s here): a resent frame is answered again
  stall_warning: 30.0          # [s]
  camera:
    z: 1.8                     # [m] camera above base_link: the height unik_calibrate renders from
    width: 1280                # [px] rendered image
    height: 720                # [px]
    hfov: 90.0                 # [deg] horizontal field of view (AirSim's default)
    video: ""                  # pedestrian video to cut people from; empty: opencv-doc's vtest.avi
    model_dir: ""              # YOLO files for check_sprites; empty: the build's .deps/models
    check_sprites: true        # keep only the cut-outs YOLOv3-tiny sees as a person 15 m away
    trees: 0.0                 # [trees per hectare] and as many bushes, half as many rocks, a tenth as many posts,
                               # placed by the world's seed; they hide people in colour and depth. 0: a bare lawn
    lighting_variation: 0.0    # 0: fixed light; 1: brightness 0.8-1.2 and colour tint +-6 % by the world's seed
    terrain: 0.0               # [m] gently undulating ground, heights within +-terrain (wavelengths 20-80 m) by the
                               # world's seed; people, scenery and the robots stand on it (0.5: a rough field). 0: flat
  publishers:
    camera_image: {topic: camera/color/image_raw, queue_size: 1, latch: false}
    camera_depth: {topic: camera/aligned_depth_to_color/image_raw, queue_size: 1, latch: false}
    camera_info:  {topic: camera/color/camera_info, queue_size: 1, latch: false}
