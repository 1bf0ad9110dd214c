# Unit tests (gtest, no ROS master) and integration tests (rostest). Every
# test writes JUnit XML under build/test_results; scripts/test counts them.

# Core library tests: analytic results, golden values and statistics.
catkin_add_gtest(unik_core_tests
  test/core/test_fov.cpp
  test/core/test_noise.cpp
  test/core/test_unik.cpp
  test/test_main.cpp)
target_link_libraries(unik_core_tests unik_core)
unik_target_options(unik_core_tests)

# Perception tests (detector, PFM, geometry, renderer; real UE4 images from
# ../shared/data/ue4_airsim, the YOLOv3-tiny model from scripts/setup, vtest.avi
# from opencv-doc: absent inputs fail under CI=true and skip elsewhere).
catkin_add_gtest(unik_perception_tests
  test/perception/test_calibration.cpp
  test/perception/test_detector.cpp
  test/perception/test_geometry.cpp
  test/perception/test_pfm.cpp
  test/perception/test_renderer.cpp
  test/test_main.cpp)
target_link_libraries(unik_perception_tests unik_perception)
target_compile_definitions(unik_perception_tests PRIVATE UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
unik_target_options(unik_perception_tests)
