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

# --- ROS stack (unik_ros, nodes, launch files, scripts/demo) ---
# Master-free unit tests: conversions, admission, the simulated world.
catkin_add_gtest(unik_ros_tests
  test/ros/test_conversions.cpp
  test/ros/test_intake.cpp
  test/ros/test_sim_world.cpp
  test/test_main.cpp)
target_link_libraries(unik_ros_tests unik_ros)
unik_target_options(unik_ros_tests)

# rostest suites: each .test file starts the nodes under test and a gtest
# node (test/ros/rostest_main.cpp) that checks them; rostest writes the XML.
find_package(rostest REQUIRED)
function(unik_add_rostest target test_file)
  add_executable(${target} EXCLUDE_FROM_ALL ${ARGN} test/ros/rostest_main.cpp)
  target_include_directories(${target} SYSTEM PRIVATE ${GTEST_INCLUDE_DIRS})
  target_link_libraries(${target} unik_ros ${GTEST_LIBRARIES})
  target_compile_definitions(${target} PRIVATE
    UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UNIK_NODE_DIR="${CATKIN_DEVEL_PREFIX}/lib/unik_search")
  unik_target_options(${target})
  add_dependencies(${target} ${UNIK_ROS_NODES})
  add_dependencies(tests ${target})
  add_rostest(${test_file} DEPENDENCIES ${target})
endfunction()
unik_add_rostest(unik_params_rostest test/ros/params.test test/ros/test_params.cpp)
unik_add_rostest(unik_estimator_rostest test/ros/estimator.test test/ros/test_estimator_node.cpp)
unik_add_rostest(unik_world_rostest test/ros/world_sensing.test test/ros/test_world_sensing.cpp)
unik_add_rostest(unik_team_rostest test/ros/team_recovery.test test/ros/test_team_recovery.cpp)

# scripts/demo end to end (its own master; no rostest).
catkin_add_gtest(unik_demo_tests test/ros/test_demo.cpp test/test_main.cpp)
target_compile_definitions(unik_demo_tests PRIVATE
  UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" UNIK_BUILD_DIR="${CMAKE_BINARY_DIR}")
unik_target_options(unik_demo_tests)
add_dependencies(unik_demo_tests ${UNIK_ROS_NODES})
