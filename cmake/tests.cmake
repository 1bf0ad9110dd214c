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

# --- build: the unik_core include guard rejects ROS, OpenCV and LCM ---
add_test(NAME core_include_guard
  COMMAND ${PROJECT_SOURCE_DIR}/test/build/core_include_guard_test.sh
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/core_include_guard.xml
    ${CMAKE_CXX_COMPILER} ${UNIK_EIGEN_INCLUDE})
