# Unit tests (gtest, no ROS master) and integration tests (rostest). Every
# test writes JUnit XML under build/test_results; scripts/test counts them.

# --- core: analytic results, golden values and statistics (no ROS) ---
catkin_add_gtest(unik_core_tests
  test/core/test_fov.cpp
  test/core/test_noise.cpp
  test/core/test_unik.cpp
  test/core/test_nats.cpp
  test/core/test_occupancy.cpp
  test/core/test_exact_posterior.cpp
  test/core/test_robust.cpp
  test/core/test_declaration.cpp
  test/core/test_calibrated.cpp
  test/core/test_planner.cpp
  test/core/test_search_method.cpp
  test/core/test_team_sim.cpp
  test/core/test_team_view.cpp
  test/core/test_experiment.cpp
  test/core/test_sensor_model.cpp
  test/core/test_operator_observation.cpp
  test/core/test_intake.cpp
  test/core/test_sim_base.cpp
  test/core/test_sim_world.cpp
  test/core/test_scenery.cpp
  test/core/test_visibility.cpp
  test/test_main.cpp)
target_link_libraries(unik_core_tests unik_core)
target_compile_definitions(unik_core_tests PRIVATE
  UNIK_SIM_EXECUTABLE="${CATKIN_DEVEL_PREFIX}/lib/unik_search/unik_sim"
  UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
unik_target_options(unik_core_tests)
add_dependencies(unik_core_tests unik_sim)

# The mission executive's state machine and the planners' excluded cells
# (injected clock, no ROS).
catkin_add_gtest(unik_executive_tests
  test/core/test_mission_executive.cpp
  test/test_main.cpp)
target_link_libraries(unik_executive_tests unik_core)
unik_target_options(unik_executive_tests)

# Maps and the Earth: search cells an occupancy grid blocks, UTM <-> WGS84.
catkin_add_gtest(unik_core_map_tests
  test/core/test_map_blocking.cpp
  test/core/test_geo.cpp
  test/test_main.cpp)
target_link_libraries(unik_core_map_tests unik_core)
unik_target_options(unik_core_map_tests)

# scripts/belief_geojson.py: WGS84 corners, yaw, selection, paths, bad input.
add_test(NAME belief_geojson
  COMMAND ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/tools-belief_geojson.xml tools belief_geojson --timeout 120 --
    ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/tools/test_belief_geojson.py)

# scripts/check_docs.py: the docs' statements of the robots' default method
# agree with config/robot/default.yaml, and every relative link resolves.
add_test(NAME docs_agree
  COMMAND ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/tools-docs_agree.xml tools docs_agree --timeout 120 --
    ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/tools/test_check_docs.py)

# scripts/plot_belief.py: belief.png's legend, blocked and unreachable cells, paths.
add_test(NAME plot_belief
  COMMAND ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/tools-plot_belief.xml tools plot_belief --timeout 120 --
    ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/tools/test_plot_belief.py)

# scripts/unik_harness: LCM logs read through the generated Python types.
add_test(NAME harness_lcm_logs
  COMMAND ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/tools-harness_lcm_logs.xml tools harness_lcm_logs --timeout 60 --
    ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/unik_harness/test_lcm_logs.py)
set_tests_properties(harness_lcm_logs PROPERTIES ENVIRONMENT "UNIK_BUILD=${CMAKE_BINARY_DIR}")

# scripts/unik_harness: flag parsers, process supervision, scenario events and
# key setup, with no root, network or build (small shell commands, synthetic state).
add_test(NAME harness_units
  COMMAND ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/tools-harness_units.xml tools harness_units --timeout 120 --
    ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/unik_harness/test_harness.py)

# The field test cases' groups (unik_field_group below) hold every case once.
add_test(NAME field_groups
  COMMAND ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/tools-field_groups.xml tools field_groups --timeout 60 --
    ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/test_field_groups.py)

# scripts/belief_geojson.py --topic on a live Belief (rostest, python test node).
find_package(rostest REQUIRED)
add_rostest(test/tools/belief_geojson_live.test DEPENDENCIES unik_geo ${PROJECT_NAME}_generate_messages_py)

# --- build: the unik_core include guard rejects ROS, OpenCV and LCM ---
add_test(NAME core_include_guard
  COMMAND ${PROJECT_SOURCE_DIR}/test/build/core_include_guard_test.sh
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/core_include_guard.xml
    ${CMAKE_CXX_COMPILER} ${UNIK_EIGEN_INCLUDE})

# --- build: make install into a scratch prefix gives a runnable ROS package ---
add_test(NAME install_tree
  COMMAND ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py
    ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/build-install_tree.xml build install_tree --timeout 300 --
    ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/build/test_install_tree.py ${CMAKE_BINARY_DIR})

# --- LCM (cmake/lcm.cmake): unit tests with memq:// only ---
catkin_add_gtest(unik_lcm_tests
  test/lcm/test_auth_conversions.cpp
  test/lcm/test_durable_log.cpp
  test/lcm/test_packet.cpp
  test/lcm/test_operator_command.cpp
  test/lcm/test_team_link.cpp
  test/lcm/test_visibility_wire.cpp
  test/test_main.cpp)
target_link_libraries(unik_lcm_tests unik_lcm)
add_dependencies(unik_lcm_tests unik_replay unik_operator)
target_compile_definitions(unik_lcm_tests PRIVATE UNIK_REPLAY_EXE="$<TARGET_FILE:unik_replay>"
                                                  UNIK_OPERATOR_EXE="$<TARGET_FILE:unik_operator>")
unik_target_options(unik_lcm_tests)
unik_lcm_rpath(unik_lcm_tests)

# LCM fuzzing: the seed-corpus generator (GCC, this build) and the libFuzzer
# target (clang with ASan/UBSan, its own configuration in build/lcm_fuzz,
# built by `make tests`). ctest runs it for 30 s on the generated seeds.
add_executable(unik_lcm_fuzz_corpus test/lcm/fuzz/make_corpus.cpp)
target_link_libraries(unik_lcm_fuzz_corpus unik_lcm)
unik_target_options(unik_lcm_fuzz_corpus)
unik_lcm_rpath(unik_lcm_fuzz_corpus)
add_dependencies(tests unik_lcm_fuzz_corpus)
find_program(UNIK_CLANGXX NAMES clang++ clang++-14)
if(UNIK_CLANGXX)
  set(UNIK_FUZZ_DIR ${CMAKE_CURRENT_BINARY_DIR}/lcm_fuzz)
  string(REPLACE ";" "|" unik_fuzz_sources "${UNIK_CORE_SOURCES};${UNIK_LCM_PURE_SOURCES}")
  add_custom_target(unik_lcm_fuzzer
    COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}/test/lcm/fuzz -B ${UNIK_FUZZ_DIR}
            -DCMAKE_CXX_COMPILER=${UNIK_CLANGXX} -DUNIK_ROOT=${PROJECT_SOURCE_DIR}
            -DUNIK_SOURCES=${unik_fuzz_sources} -DUNIK_LCM_GEN=${UNIK_LCM_GEN}
            -DUNIK_LCM_INCLUDE=${UNIK_LCM_INCLUDE_DIR} -DEigen3_DIR=${Eigen3_DIR}
    COMMAND ${CMAKE_COMMAND} --build ${UNIK_FUZZ_DIR}
    COMMENT "Building the unik_lcm libFuzzer target with clang"
    VERBATIM)
  add_dependencies(tests unik_lcm_fuzzer)
  set(UNIK_FUZZ_RUN ${CMAKE_CURRENT_BINARY_DIR}/lcm_fuzz_run)
  catkin_run_tests_target(lcm fuzz_smoke lcm-fuzz_smoke.xml
    COMMAND "${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/lcm-fuzz_smoke.xml unik_lcm_fuzz receive_validate_mac_decode --timeout 120 -- sh -c 'rm -rf ${UNIK_FUZZ_RUN} && mkdir -p ${UNIK_FUZZ_RUN}/corpus && $<TARGET_FILE:unik_lcm_fuzz_corpus> ${UNIK_FUZZ_RUN}/seeds && ${UNIK_FUZZ_DIR}/unik_lcm_fuzz -max_total_time=30 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -artifact_prefix=${UNIK_FUZZ_RUN}/ ${UNIK_FUZZ_RUN}/corpus ${UNIK_FUZZ_RUN}/seeds'")
else()
  message(WARNING "clang++ not found: the LCM fuzzer is not built (scripts/setup installs clang)")
endif()

# LCM field test scenarios in network namespaces with the agent backend
# (root; ~150 s): loss, blackout, robot dropout, late joiner, adversary,
# duplicates + reordering, lcm-logplayer, and cleanup when the harness is
# terminated. The ROS backend's run below (lcm_field_test_ros).
# The cases run in groups of about 80 s each (one ctest test per group) so
# that scripts/test can run two groups side by side (the `team` resource).
# A group: NAME CLASS CASE... (CASE: a test method of CLASS).
set(UNIK_FIELD_GROUPS "")
function(unik_field_group name class)
  set(cases "")
  foreach(case ${ARGN})
    list(APPEND cases "${class}.test_${case}")
  endforeach()
  string(REPLACE ";" " " cases "${cases}")
  if(class STREQUAL "FieldTestRos")
    set(deps unik_lcm_tool unik_replay lcm_bridge_node ${UNIK_ROS_NODES} ${PROJECT_NAME}_generate_messages_py)
  else()
    set(deps unik_lcm_tool unik_replay)
  endif()
  catkin_run_tests_target(lcm ${name} lcm-${name}.xml
    COMMAND "${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/test_field_test.py --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/lcm-${name}.xml ${cases}"
    DEPENDENCIES ${deps})
  set(UNIK_FIELD_GROUPS ${UNIK_FIELD_GROUPS} _ctest_${PROJECT_NAME}_lcm_${name} PARENT_SCOPE)
endfunction()
unik_field_group(field_test_agent_1 FieldTest
  beliefs_converge_after_a_thirty_second_blackout another_missions_traffic_with_the_same_key_changes_nothing
  cleans_up_when_terminated)
unik_field_group(field_test_agent_2 FieldTest
  a_late_joiner_catches_up an_adversary_changes_no_belief everything_twice_and_reordered_gives_the_same_posterior
  four_robots_one_killed_the_other_three_recover three_robots_thirty_percent_loss_all_recover
  lcm_logplayer_feeds_a_running_team_member_on_a_separate_url)

# --- perception: detector, PFM, geometry, renderer, calibration (no ROS) ---
# Inputs outside git (the UE4 images in ../shared/data/ue4_airsim, the
# YOLOv3-tiny model from scripts/setup, vtest.avi from opencv-doc): absent
# ones fail under CI=true and skip elsewhere.
catkin_add_gtest(unik_perception_tests
  test/perception/test_calibration.cpp
  test/perception/test_calibration_report.cpp
  test/perception/test_cli.cpp
  test/perception/test_detector.cpp
  test/perception/test_geometry.cpp
  test/perception/test_person_check.cpp
  test/perception/test_pfm.cpp
  test/perception/test_renderer.cpp
  test/perception/test_terrain.cpp
  test/perception/test_tiling.cpp
  test/test_main.cpp)
target_link_libraries(unik_perception_tests unik_perception)
target_compile_definitions(unik_perception_tests PRIVATE UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UNIK_DETECT_EXECUTABLE="${CATKIN_DEVEL_PREFIX}/lib/unik_search/unik_detect")
unik_target_options(unik_perception_tests)
add_dependencies(unik_perception_tests unik_detect)

# --- ROS stack (unik_ros, nodes, launch files, scripts/demo) ---
# Master-free unit tests: message conversions and the ground station's views.
catkin_add_gtest(unik_ros_tests
  test/ros/test_conversions.cpp
  test/ros/test_ground_station.cpp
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
add_rostest(test/ros/team_recovery_occupancy.test DEPENDENCIES unik_team_rostest)
# executive_node against sim_base_node (goals, unreachable cells, operator
# control, bad input).
unik_add_rostest(unik_executive_rostest test/ros/executive.test test/ros/test_executive.cpp)

# scripts/demo end to end (its own master; no rostest).
catkin_add_gtest(unik_demo_tests test/ros/test_demo.cpp test/test_main.cpp)
target_compile_definitions(unik_demo_tests PRIVATE
  UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" UNIK_BUILD_DIR="${CMAKE_BINARY_DIR}")
unik_target_options(unik_demo_tests)
add_dependencies(unik_demo_tests ${UNIK_ROS_NODES})

# --- LCM + ROS (cmake/lcm.cmake: lcm_bridge_node, the estimator's durable log) ---
# Master-free: parameters, conversions, the hand-off bookkeeping, the journal.
catkin_add_gtest(unik_lcm_ros_tests
  test/lcm/test_bridge_units.cpp
  test/test_main.cpp)
target_link_libraries(unik_lcm_ros_tests unik_lcm_ros)
unik_target_options(unik_lcm_ros_tests)
unik_lcm_rpath(unik_lcm_ros_tests)

# The params rostest also loads the bridge's parameters and starts
# lcm_bridge_node with bad ones.
target_link_libraries(unik_params_rostest unik_lcm_ros unik_perception_ros)
add_dependencies(unik_params_rostest lcm_bridge_node)
unik_lcm_rpath(unik_params_rostest)

# lcm_bridge_node as a process on a file:// LCM log (no network, no root).
unik_add_rostest(unik_bridge_rostest test/lcm/bridge_node.test test/lcm/test_bridge_node.cpp)
target_link_libraries(unik_bridge_rostest unik_lcm_ros)
add_dependencies(unik_bridge_rostest lcm_bridge_node)
unik_lcm_rpath(unik_bridge_rostest)

# A respawned estimator continues with the same belief (no LCM, no root).
unik_add_rostest(unik_restart_rostest test/lcm/estimator_restart.test test/lcm/test_estimator_restart.cpp)
target_link_libraries(unik_restart_rostest unik_lcm)  # reads the durable log it checks
unik_lcm_rpath(unik_restart_rostest)

# Field test scenarios with the ROS backend (root; about 4 minutes): a master,
# field_robot.launch and lcm_bridge_node per network namespace.
unik_field_group(field_test_ros_executive FieldTestRos executive_with_blocked_cells_and_aborted_goals)
unik_field_group(field_test_ros_operator FieldTestRos
  operator_pauses_a_robot_marks_no_go_cells_and_rejects_a_cell_under_loss)
unik_field_group(field_test_ros_1 FieldTestRos
  beliefs_converge_after_a_thirty_second_blackout another_missions_traffic_with_the_same_key_changes_nothing
  cleans_up_when_terminated)
unik_field_group(field_test_ros_2 FieldTestRos
  a_late_joiner_catches_up three_robots_thirty_percent_loss_converge
  everything_twice_and_reordered_gives_the_same_posterior)
unik_field_group(field_test_ros_3 FieldTestRos
  four_robots_one_killed_the_other_three_converge a_respawned_estimator_continues_with_the_same_belief
  an_adversary_changes_no_belief lcm_logplayer_feeds_a_running_estimator_on_a_separate_url)

# The ground station as a person sees it (root, Xvfb, RViz, tmux; about 40 s):
# ground_station.launch against a 3-robot field test, a screenshot's pixels
# and unik_status in a tmux pane (test/ground_station/test_ground_station.py).
catkin_run_tests_target(ground_station view ground_station-view.xml
  COMMAND "${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/lcm/junit_run.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/ground_station-view.xml ground_station rviz_and_status_board --timeout 400 -- ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/ground_station/test_ground_station.py"
  DEPENDENCIES unik_lcm_tool unik_keygen lcm_bridge_node unik_status ${UNIK_ROS_NODES} ${PROJECT_NAME}_generate_messages_py)

# --- perception in ROS: detector_node's conversions and frame processing
# (no master), detector_node and world_node's camera mode (rostest) ---
catkin_add_gtest(unik_perception_ros_tests
  test/perception/test_ros_conversions.cpp
  test/perception/test_frame_processor.cpp
  test/test_main.cpp)
target_link_libraries(unik_perception_ros_tests unik_perception_ros)
target_compile_definitions(unik_perception_ros_tests PRIVATE UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
unik_target_options(unik_perception_ros_tests)
unik_add_rostest(unik_detector_rostest test/perception/detector_node.test test/perception/test_detector_node.cpp)
target_link_libraries(unik_detector_rostest unik_perception_ros)
unik_add_rostest(unik_world_camera_rostest test/perception/world_camera.test test/perception/test_world_camera.cpp)
target_link_libraries(unik_world_camera_rostest unik_perception_ros)
# sim_base_node's camera sensor (renders at the base's tf pose on a capture
# request) with a triggered detector_node.
unik_add_rostest(unik_sim_base_camera_rostest test/perception/sim_base_camera.test test/perception/test_sim_base_camera.cpp)
target_link_libraries(unik_sim_base_camera_rostest unik_perception_ros)
# scripts/demo --sensor camera (test/ros/test_demo.cpp) checks for the model and vtest.avi.
target_link_libraries(unik_demo_tests unik_perception)

# --- how scripts/test schedules them (ctest -j) ---
# unit: no ROS master, no network namespace (scripts/test --quick).
# rostest: a private master on a free port each (rostest, the demo's own),
#   safe side by side.
# team: the tests that load the machine (several robots' processes, network
#   namespaces, rendering, RViz): each takes one slot of the `team` resource
#   (test/ctest_resources.json: 2 slots, scripts/test passes it), so at most
#   two run at once whatever -j; COST (about their idle seconds) starts the
#   longest first so the short ones fill the gaps beside them.
set(UNIK_UNIT_TESTS
  _ctest_unik_search_gtest_unik_core_tests _ctest_unik_search_gtest_unik_executive_tests
  _ctest_unik_search_gtest_unik_core_map_tests belief_geojson docs_agree field_groups harness_lcm_logs harness_units
  core_include_guard install_tree plot_belief
  _ctest_unik_search_gtest_unik_lcm_tests _ctest_unik_search_gtest_unik_perception_tests
  _ctest_unik_search_gtest_unik_ros_tests _ctest_unik_search_gtest_unik_lcm_ros_tests
  _ctest_unik_search_gtest_unik_perception_ros_tests)
set_tests_properties(${UNIK_UNIT_TESTS} PROPERTIES LABELS unit)
if(TARGET unik_lcm_fuzzer)
  set_tests_properties(_ctest_unik_search_lcm_fuzz_smoke PROPERTIES LABELS unit COST 32)
endif()
set_tests_properties(
  _ctest_unik_search_rostest_test_tools_belief_geojson_live.test
  _ctest_unik_search_rostest_test_ros_params.test _ctest_unik_search_rostest_test_ros_estimator.test
  _ctest_unik_search_rostest_test_ros_world_sensing.test _ctest_unik_search_rostest_test_ros_team_recovery.test
  _ctest_unik_search_rostest_test_ros_team_recovery_occupancy.test
  _ctest_unik_search_rostest_test_lcm_bridge_node.test _ctest_unik_search_rostest_test_lcm_estimator_restart.test
  _ctest_unik_search_rostest_test_perception_detector_node.test
  _ctest_unik_search_rostest_test_perception_world_camera.test
  _ctest_unik_search_rostest_test_perception_sim_base_camera.test
  _ctest_unik_search_rostest_test_ros_executive.test
  PROPERTIES LABELS rostest)
set_tests_properties(${UNIK_FIELD_GROUPS} _ctest_unik_search_ground_station_view
  _ctest_unik_search_gtest_unik_demo_tests PROPERTIES LABELS team RESOURCE_GROUPS team:1)
set_tests_properties(_ctest_unik_search_lcm_field_test_ros_executive PROPERTIES COST 100)
set_tests_properties(_ctest_unik_search_lcm_field_test_ros_operator _ctest_unik_search_lcm_field_test_ros_1
  _ctest_unik_search_lcm_field_test_ros_2 _ctest_unik_search_lcm_field_test_ros_3
  _ctest_unik_search_lcm_field_test_agent_1 _ctest_unik_search_lcm_field_test_agent_2 PROPERTIES COST 80)
set_tests_properties(_ctest_unik_search_gtest_unik_demo_tests PROPERTIES COST 50)
set_tests_properties(_ctest_unik_search_ground_station_view PROPERTIES COST 40)
set_tests_properties(_ctest_unik_search_rostest_test_ros_executive.test _ctest_unik_search_rostest_test_ros_params.test
  PROPERTIES COST 50)
