cmake_minimum_required(VERSION 3.16)
project(unik_search CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The dense linear algebra of UnIK and TS-UnIK gains 2-4x from the host's
# vector units; set UNIK_MARCH to "" (or x86-64-v3, armv8-a, ...) to build
# for other machines.
set(UNIK_MARCH "native" CACHE STRING "-march value for the project's code (empty: compiler default)")
set(UNIK_WARNINGS -Wall -Wextra -Wpedantic)
set(UNIK_ARCH_FLAGS "")
if(UNIK_MARCH)
  set(UNIK_ARCH_FLAGS "-march=${UNIK_MARCH}")
  # GCC 12 warns inside its own avx512fintrin.h when Eigen's AVX-512 kernels
  # are inlined (GCC bug 105593, fixed in 13): a false positive in a system
  # header, silenced for that compiler only.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    list(APPEND UNIK_WARNINGS -Wno-maybe-uninitialized)
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# One dependency list feeds find_package(catkin) and catkin_package().
set(UNIK_CATKIN_DEPS
  roscpp std_msgs geometry_msgs sensor_msgs nav_msgs visualization_msgs
  diagnostic_msgs diagnostic_updater tf2 tf2_ros tf2_geometry_msgs
  std_srvs actionlib actionlib_msgs move_base_msgs)
find_package(catkin REQUIRED COMPONENTS ${UNIK_CATKIN_DEPS} message_generation)

include(cmake/messages.cmake)

# Each layer's headers live beside its sources (docs/architecture.md, Layers).
catkin_package(
  INCLUDE_DIRS src/core/include src/lcm/include src/perception/include src/ros/include
  LIBRARIES unik_core
  CATKIN_DEPENDS ${UNIK_CATKIN_DEPS} message_runtime)

# Applies the project's warning and architecture flags to a target.
function(unik_target_options target)
  target_compile_options(${target} PRIVATE ${UNIK_WARNINGS} ${UNIK_ARCH_FLAGS})
endfunction()

# Before <target> (the library of src/<layer>) compiles, the build refuses
# any of the layer's files that includes a layer it must not see
# (cmake/check_layer_includes.cmake; docs/architecture.md, Layers).
function(unik_layer_include_check layer target)
  file(GLOB checked CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${layer}/*.cpp
    ${PROJECT_SOURCE_DIR}/src/${layer}/include/unik_search/${layer}/*.hpp)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/${target}_includes.stamp)
  add_custom_command(
    OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DLAYER=${layer} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DSTAMP=${stamp}
      -P ${PROJECT_SOURCE_DIR}/cmake/check_layer_includes.cmake
    DEPENDS ${checked} ${PROJECT_SOURCE_DIR}/cmake/check_layer_includes.cmake
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "Checking that ${target} includes no layer it must not see")
  add_custom_target(${target}_include_check DEPENDS ${stamp})
  add_dependencies(${target} ${target}_include_check)
endfunction()

include(cmake/core.cmake)
include(cmake/ros.cmake)
include(cmake/lcm.cmake)
include(cmake/perception.cmake)
include(cmake/tools.cmake)
include(cmake/install.cmake)
if(CATKIN_ENABLE_TESTING)
  include(cmake/tests.cmake)
endif()
