# unik_core: the ROS-free library (Eigen only). Its include path holds the
# project's include/ and Eigen, never catkin's, and a build step rejects any
# header it pulls in from ROS, OpenCV or LCM.
set(UNIK_CORE_SOURCES
  src/core/action.cpp
  src/core/belief_tracker.cpp
  src/core/calibrated_occupancy.cpp
  src/core/calibration.cpp
  src/core/covariance_band.cpp
  src/core/declaration.cpp
  src/core/estimator.cpp
  src/core/exact_posterior.cpp
  src/core/experiment.cpp
  src/core/geo.cpp
  src/core/grid.cpp
  src/core/lockstep_sim.cpp
  src/core/map_blocking.cpp
  src/core/measurement.cpp
  src/core/measurement_ledger.cpp
  src/core/mission_executive.cpp
  src/core/nats.cpp
  src/core/noise.cpp
  src/core/occupancy.cpp
  src/core/occupancy_planner.cpp
  src/core/operator_observation.cpp
  src/core/planner.cpp
  src/core/rng.cpp
  src/core/robot_planner.cpp
  src/core/search_method.cpp
  src/core/scenery.cpp
  src/core/sensor.cpp
  src/core/sensor_file.cpp
  src/core/sim_base.cpp
  src/core/sim_world.cpp
  src/core/team_sim.cpp
  src/core/team_view.cpp
  src/core/terrain.cpp
  src/core/unik.cpp
  src/core/world.cpp)

file(GLOB UNIK_CORE_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/include/unik_search/core/*.hpp)
get_target_property(UNIK_EIGEN_INCLUDE Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(UNIK_CORE_CHECK_STAMP ${CMAKE_CURRENT_BINARY_DIR}/unik_core_includes.stamp)
add_custom_command(
  OUTPUT ${UNIK_CORE_CHECK_STAMP}
  COMMAND ${CMAKE_COMMAND}
    -DCOMPILER=${CMAKE_CXX_COMPILER}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DEIGEN_INCLUDE=${UNIK_EIGEN_INCLUDE}
    -DSTAMP=${UNIK_CORE_CHECK_STAMP}
    -P ${PROJECT_SOURCE_DIR}/cmake/check_core_includes.cmake
  DEPENDS ${UNIK_CORE_SOURCES} ${UNIK_CORE_HEADERS} ${PROJECT_SOURCE_DIR}/cmake/check_core_includes.cmake
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Checking that unik_core includes nothing from ROS, OpenCV or LCM")
add_custom_target(unik_core_include_check DEPENDS ${UNIK_CORE_CHECK_STAMP})

add_library(unik_core ${UNIK_CORE_SOURCES})
add_dependencies(unik_core unik_core_include_check)
target_include_directories(unik_core PUBLIC ${PROJECT_SOURCE_DIR}/src/core/include)
target_link_libraries(unik_core PUBLIC Eigen3::Eigen Threads::Threads)
set_target_properties(unik_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
unik_target_options(unik_core)
