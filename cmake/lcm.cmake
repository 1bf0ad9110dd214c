# LCM types and the inter-robot bridge.
#
# LCM: upstream 1.5.3 from .deps/lcm (scripts/setup installs it from the
# project's own manylinux wheel) first; Debian's liblcm 1.3.1 only as a
# fallback, since it lacks upstream's fixes for out-of-order fragments and a
# subscription-queue off-by-one.
set(UNIK_LCM_PREFIX ${PROJECT_SOURCE_DIR}/.deps/lcm)
find_package(lcm CONFIG QUIET PATHS ${UNIK_LCM_PREFIX}/lib/lcm/cmake NO_DEFAULT_PATH)
if(lcm_FOUND)
  set(UNIK_LCM_VERSION ${LCM_VERSION})
  get_target_property(UNIK_LCM_GEN lcm-gen IMPORTED_LOCATION_RELEASE)
  set(UNIK_LCM_LIBRARY lcm)
  set(UNIK_LCM_LIBRARY_DIR ${UNIK_LCM_PREFIX}/lib)
  set(UNIK_LCM_INCLUDE_DIR ${UNIK_LCM_PREFIX}/include)
else()
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(UNIK_SYSTEM_LCM REQUIRED IMPORTED_TARGET lcm)
  find_program(UNIK_LCM_GEN lcm-gen REQUIRED)
  set(UNIK_LCM_VERSION ${UNIK_SYSTEM_LCM_VERSION})
  set(UNIK_LCM_LIBRARY PkgConfig::UNIK_SYSTEM_LCM)
  set(UNIK_LCM_LIBRARY_DIR ${UNIK_SYSTEM_LCM_LIBDIR})
  set(UNIK_LCM_INCLUDE_DIR ${UNIK_SYSTEM_LCM_INCLUDEDIR})
  message(WARNING "LCM 1.5.3 not found in ${UNIK_LCM_PREFIX} (run scripts/setup); using the "
                  "system's LCM ${UNIK_LCM_VERSION}, which lacks upstream's fixes for "
                  "out-of-order fragments and a subscription-queue off-by-one.")
endif()
message(STATUS "unik_search: LCM ${UNIK_LCM_VERSION} (lcm-gen ${UNIK_LCM_GEN})")

find_package(PkgConfig REQUIRED)
pkg_check_modules(UNIK_SODIUM REQUIRED IMPORTED_TARGET libsodium)

include(${CMAKE_CURRENT_LIST_DIR}/lcm_types.cmake)
unik_lcm_generate(${UNIK_LCM_GEN} ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes unik_lcm_types)
unik_lcm_generate_python(${UNIK_LCM_GEN} ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes/python unik_lcm_python_types)

# Binaries find liblcm in .deps/lcm/lib without LD_LIBRARY_PATH (Debian's
# liblcm.so.1 has the same soname and must not be picked up instead).
function(unik_lcm_rpath target)
  set_target_properties(${target} PROPERTIES BUILD_RPATH "${UNIK_LCM_LIBRARY_DIR}"
                                             INSTALL_RPATH "${UNIK_LCM_LIBRARY_DIR}")
endfunction()

# unik_lcm: checks, authentication, conversions, the team link and the
# durable log; no ROS.
# The sources that need no liblcm (only its header-only coretypes) are also
# what the fuzzer compiles.
set(UNIK_LCM_PURE_SOURCES
  src/lcm/auth.cpp
  src/lcm/boot_epoch.cpp
  src/lcm/conversions.cpp
  src/lcm/operator_command.cpp
  src/lcm/packet.cpp
  src/lcm/sequence_set.cpp
  src/lcm/team_link.cpp)
add_library(unik_lcm ${UNIK_LCM_PURE_SOURCES}
  src/lcm/durable_log.cpp
  src/lcm/lcm_transport.cpp)
unik_layer_include_check(lcm unik_lcm)
target_include_directories(unik_lcm PUBLIC ${PROJECT_SOURCE_DIR}/src/lcm/include)
target_link_libraries(unik_lcm PUBLIC unik_core unik_lcm_types ${UNIK_LCM_LIBRARY}
                               PRIVATE PkgConfig::UNIK_SODIUM ${CMAKE_DL_LIBS})
set_target_properties(unik_lcm PROPERTIES POSITION_INDEPENDENT_CODE ON)
unik_target_options(unik_lcm)
unik_lcm_rpath(unik_lcm)

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# scripts/run unik_replay --log FILE [--until N] --out DIR
add_executable(unik_replay src/lcm/tools/unik_replay.cpp)
target_link_libraries(unik_replay unik_lcm opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(unik_replay SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
unik_target_options(unik_replay)
unik_lcm_rpath(unik_replay)

# scripts/run unik_keygen team|mission|robot|roster FILE: team key, mission, robot key and roster files.
add_executable(unik_keygen src/lcm/tools/unik_keygen.cpp)
target_link_libraries(unik_keygen unik_lcm)
unik_target_options(unik_keygen)
unik_lcm_rpath(unik_keygen)

# scripts/run unik_lcm_tool keygen|send|listen|flood ...
add_executable(unik_lcm_tool src/lcm/tools/unik_lcm_tool.cpp)
target_link_libraries(unik_lcm_tool unik_lcm)
unik_target_options(unik_lcm_tool)
unik_lcm_rpath(unik_lcm_tool)

# scripts/run unik_lcm_bench: receive -> validate -> MAC -> signature -> decode -> hand-off
# throughput (Google Benchmark); the target is >= 5,000 measurements/s per core.
find_package(benchmark REQUIRED)
add_executable(unik_lcm_bench test/lcm/bench_team_link.cpp)
target_link_libraries(unik_lcm_bench unik_lcm PkgConfig::UNIK_SODIUM benchmark::benchmark)
unik_target_options(unik_lcm_bench)
unik_lcm_rpath(unik_lcm_bench)

# The ROS side of the team channel: lcm_bridge_node (node class, parameters,
# the hand-off bookkeeping) and the estimator's durable log
# (DurableLogJournal); unik_ros provides messages and parameter reading.
add_library(unik_lcm_ros
  src/lcm/ros/bridge_params.cpp
  src/lcm/ros/delivery_tracker.cpp
  src/lcm/ros/lcm_bridge_node.cpp
  src/lcm/ros/durable_log_journal.cpp)
target_link_libraries(unik_lcm_ros PUBLIC unik_ros unik_lcm)
unik_target_options(unik_lcm_ros)
unik_lcm_rpath(unik_lcm_ros)

# estimator_node (cmake/ros.cmake) gets its durable log from here.
target_link_libraries(estimator_node unik_lcm_ros)
unik_lcm_rpath(estimator_node)

add_executable(lcm_bridge_node src/nodes/lcm_bridge_node.cpp)
target_link_libraries(lcm_bridge_node unik_lcm_ros)
unik_target_options(lcm_bridge_node)
unik_lcm_rpath(lcm_bridge_node)

# scripts/run unik_operator --lcm-url URL --key FILE COMMAND: one signed
# operator command (docs/operator.md).
add_executable(unik_operator src/lcm/tools/unik_operator.cpp)
target_link_libraries(unik_operator unik_lcm)
unik_target_options(unik_operator)
unik_lcm_rpath(unik_operator)
