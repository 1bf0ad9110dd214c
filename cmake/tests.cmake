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

# --- LCM (cmake/lcm.cmake): unit tests with memq:// only ---
catkin_add_gtest(unik_lcm_tests
  test/lcm/test_auth_conversions.cpp
  test/lcm/test_durable_log.cpp
  test/lcm/test_packet.cpp
  test/lcm/test_team_link.cpp
  test/test_main.cpp)
target_link_libraries(unik_lcm_tests unik_lcm)
add_dependencies(unik_lcm_tests unik_replay)
target_compile_definitions(unik_lcm_tests PRIVATE UNIK_REPLAY_EXE="$<TARGET_FILE:unik_replay>")
unik_target_options(unik_lcm_tests)
unik_lcm_rpath(unik_lcm_tests)
