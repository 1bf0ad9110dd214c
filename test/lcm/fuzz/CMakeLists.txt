# The unik_lcm libFuzzer target, built with clang (-fsanitize=fuzzer,address)
# in a configuration of its own, since the main build uses GCC. Configured
# and built by the unik_lcm_fuzzer target of the main build (cmake/tests.cmake),
# which passes UNIK_ROOT, UNIK_SOURCES ('|'-separated, relative to UNIK_ROOT),
# UNIK_LCM_GEN and UNIK_LCM_INCLUDE.
cmake_minimum_required(VERSION 3.16)
project(unik_lcm_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
include(${UNIK_ROOT}/cmake/lcm_types.cmake)
unik_lcm_generate(${UNIK_LCM_GEN} ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes fuzz_lcm_types)

string(REPLACE "|" ";" sources "${UNIK_SOURCES}")
list(TRANSFORM sources PREPEND ${UNIK_ROOT}/)
add_executable(unik_lcm_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_team_link.cpp ${sources})
target_include_directories(unik_lcm_fuzz PRIVATE ${UNIK_ROOT}/src/core/include ${UNIK_ROOT}/src/lcm/include)
target_include_directories(unik_lcm_fuzz SYSTEM PRIVATE ${UNIK_LCM_INCLUDE})
target_link_libraries(unik_lcm_fuzz PRIVATE fuzz_lcm_types Eigen3::Eigen PkgConfig::SODIUM)
target_compile_options(unik_lcm_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                                             -fno-omit-frame-pointer -Wall -Wextra)
target_link_options(unik_lcm_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
