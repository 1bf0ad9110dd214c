# Detector library and perception tools.
# unik_perception: OpenCV only (no ROS): the YOLO detector, depth and PFM
# reading, detection -> grid cell -> Measurement, the camera renderer and the
# detector calibration. Nodes only convert ROS messages and wire topics.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn videoio)
find_package(ZLIB REQUIRED)  # a gzip-compressed vtest.avi

set(UNIK_PERCEPTION_SOURCES
  src/perception/calibration.cpp
  src/perception/calibration_report.cpp
  src/perception/camera.cpp
  src/perception/cli_options.cpp
  src/perception/depth.cpp
  src/perception/detector.cpp
  src/perception/measurement_builder.cpp
  src/perception/person_check.cpp
  src/perception/pfm.cpp
  src/perception/pipeline.cpp
  src/perception/renderer.cpp
  src/perception/terrain.cpp
  src/perception/tiling.cpp)

add_library(unik_perception ${UNIK_PERCEPTION_SOURCES})
unik_layer_include_check(perception unik_perception)
target_include_directories(unik_perception PUBLIC ${PROJECT_SOURCE_DIR}/src/perception/include)
target_include_directories(unik_perception SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(unik_perception PUBLIC unik_core ${OpenCV_LIBS} PRIVATE ZLIB::ZLIB)
target_compile_definitions(unik_perception PRIVATE
  UNIK_DEFAULT_MODEL_DIR="${PROJECT_SOURCE_DIR}/.deps/models")
set_target_properties(unik_perception PROPERTIES POSITION_INDEPENDENT_CODE ON)
unik_target_options(unik_perception)

# scripts/run unik_detect --image X.png [--depth X.pfm] [--json]
add_executable(unik_detect src/perception/tools/unik_detect.cpp)
target_link_libraries(unik_detect unik_perception)
unik_target_options(unik_detect)

# scripts/run unik_render --targets 3,40 --cell 0 --heading north --out view.png [--detect]
add_executable(unik_render src/perception/tools/unik_render.cpp)
target_link_libraries(unik_render unik_perception)
unik_target_options(unik_render)

# scripts/run unik_calibrate [--out-dir results/calibration]: fits sigma^2(l)
add_executable(unik_calibrate src/perception/tools/unik_calibrate.cpp)
target_link_libraries(unik_calibrate unik_perception)
target_compile_definitions(unik_calibrate PRIVATE UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
unik_target_options(unik_calibrate)

# scripts/run unik_perception_bench: detection and image -> Measurement latency
find_package(benchmark REQUIRED)
add_executable(unik_perception_bench src/perception/tools/unik_perception_bench.cpp)
target_link_libraries(unik_perception_bench unik_perception benchmark::benchmark)
target_compile_definitions(unik_perception_bench PRIVATE UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
unik_target_options(unik_perception_bench)

# The ROS side of perception, the adapter that joins the two: image
# conversions, detector_node's class, the rendered camera world and the
# simulated world and base nodes that render it (world_node, sim_base_node).
# Only their nodes (and the tests of them) link OpenCV; unik_ros does not.
add_library(unik_perception_ros
  src/perception/ros/camera_world.cpp
  src/perception/ros/detector_node.cpp
  src/perception/ros/image_conversions.cpp
  src/perception/ros/sim_base_node.cpp
  src/perception/ros/world_node.cpp)
target_link_libraries(unik_perception_ros PUBLIC unik_ros unik_perception)
add_dependencies(unik_perception_ros ${PROJECT_NAME}_generate_messages_cpp)
unik_target_options(unik_perception_ros)
target_link_libraries(world_node unik_perception_ros)
target_link_libraries(sim_base_node unik_perception_ros)

# detector_node: RGB-D frames + tf -> this robot's measurements.
add_executable(detector_node src/nodes/detector_node.cpp)
target_link_libraries(detector_node unik_perception_ros)
unik_target_options(detector_node)
list(APPEND UNIK_ROS_NODES detector_node)

# scripts/run unik_detector_bench: detector_node's image -> Measurement latency
add_executable(unik_detector_bench src/perception/tools/unik_detector_bench.cpp)
target_link_libraries(unik_detector_bench unik_perception_ros benchmark::benchmark)
unik_target_options(unik_detector_bench)
