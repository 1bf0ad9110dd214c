# Unit tests (gtest, no ROS master) and integration tests (rostest). Every
# test writes JUnit XML under build/test_results; scripts/test counts them.

# --- core: analytic results, golden values and statistics (no ROS) ---
catkin_add_gtest(unik_core_tests
  test/core/test_fov.cpp
  test/core/test_noise.cpp
  test/core/test_unik.cpp
  test/core/test_nats.cpp
  test/core/test_planner.cpp
  test/core/test_team_sim.cpp
  test/core/test_experiment.cpp
  test/test_main.cpp)
target_link_libraries(unik_core_tests unik_core)
target_compile_definitions(unik_core_tests PRIVATE
  UNIK_SIM_EXECUTABLE="${CATKIN_DEVEL_PREFIX}/lib/unik_search/unik_sim")
unik_target_options(unik_core_tests)
add_dependencies(unik_core_tests unik_sim)

# --- perception: detector, PFM, geometry, renderer, calibration (no ROS) ---
# Inputs outside git (the UE4 images in ../shared/data/ue4_airsim, the
# YOLOv3-tiny model from scripts/setup, vtest.avi from opencv-doc): absent
# ones fail under CI=true and skip elsewhere.
catkin_add_gtest(unik_perception_tests
  test/perception/test_calibration.cpp
  test/perception/test_cli.cpp
  test/perception/test_detector.cpp
  test/perception/test_geometry.cpp
  test/perception/test_pfm.cpp
  test/perception/test_renderer.cpp
  test/test_main.cpp)
target_link_libraries(unik_perception_tests unik_perception)
target_compile_definitions(unik_perception_tests PRIVATE UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UNIK_DETECT_EXECUTABLE="${CATKIN_DEVEL_PREFIX}/lib/unik_search/unik_detect")
unik_target_options(unik_perception_tests)
add_dependencies(unik_perception_tests unik_detect)
