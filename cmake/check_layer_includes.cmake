# Fails when a file of a layer above the core includes a header of a layer it
# must not see (docs/architecture.md, Layers): each file's own #include lines
# against the layer's allowed prefixes. Project headers are checked where
# they live (the core by check_core_includes.cmake, every layer by this), so
# checking direct includes covers what they pull in. Run by the build before
# the layer's library compiles; test/build/core_include_guard_test.sh tests it.
#   -DLAYER=lcm|perception|ros -DSOURCE_DIR=<tree> -DSTAMP=<file> [-DFILES=<a;b>]
if(LAYER STREQUAL "lcm")
  # core, its own headers (not its ROS adapter's), LCM, the generated types, libsodium.
  set(allowed "^(unik_search/core/|unik_search/lcm/[^/]+$|lcm/|unik_lcm/|Eigen/|sodium\\.h$|sys/|[^/]+$)")
  set(what "unik_lcm may include the core, LCM, its generated types and libsodium (no ROS, OpenCV or perception)")
elseif(LAYER STREQUAL "perception")
  set(allowed "^(unik_search/core/|unik_search/perception/[^/]+$|opencv2/|Eigen/|zlib\\.h$|sys/|[^/]+$)")
  set(what "unik_perception may include the core, OpenCV and zlib (no ROS or LCM)")
elseif(LAYER STREQUAL "ros")
  # ROS's own packages are many: here the layers it must not see are refused.
  set(forbidden "^(unik_search/lcm/|unik_search/perception/|lcm/|unik_lcm/|opencv2?/|sodium\\.h$)")
  set(what "unik_ros may include the core, ROS and its messages (no LCM, libsodium, OpenCV or perception)")
else()
  message(FATAL_ERROR "check_layer_includes.cmake: LAYER must be lcm, perception or ros, got '${LAYER}'")
endif()
if(DEFINED FILES)
  set(layer_files ${FILES})
else()
  file(GLOB layer_files ${SOURCE_DIR}/src/${LAYER}/*.cpp ${SOURCE_DIR}/src/${LAYER}/include/unik_search/${LAYER}/*.hpp)
endif()
set(errors "")
foreach(file ${layer_files})
  file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    if(NOT line MATCHES "#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"]")
      continue()
    endif()
    set(header "${CMAKE_MATCH_1}")
    if((DEFINED allowed AND NOT header MATCHES "${allowed}") OR (DEFINED forbidden AND header MATCHES "${forbidden}"))
      string(APPEND errors "\n  ${file} includes ${header}")
    endif()
  endforeach()
endforeach()
if(errors)
  message(FATAL_ERROR "${what}:${errors}")
endif()
file(WRITE ${STAMP} "ok\n")
