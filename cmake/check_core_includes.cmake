# Fails when any file of unik_core (src/core, src/core/include/unik_search/core) pulls
# in, directly or through other headers, anything but its own headers, Eigen
# and the C/C++ system headers. Run by the build before unik_core compiles.
# FILES (a ;-list) checks only those files of the tree (the guard's own test
# checks its rejections on the one offending file).
if(DEFINED FILES)
  set(core_files ${FILES})
else()
  file(GLOB core_files ${SOURCE_DIR}/src/core/*.cpp ${SOURCE_DIR}/src/core/include/unik_search/core/*.hpp)
endif()
# System include directories that may appear (libc, libstdc++, compiler).
set(allowed_system_dirs c++ x86_64-linux-gnu aarch64-linux-gnu arm-linux-gnueabihf bits sys
    linux asm asm-generic gnu net netinet arpa)
set(errors "")
foreach(file ${core_files})
  # -M lists every header the file pulls in, system ones included; -MG keeps
  # going past headers that are missing here (they are listed by name).
  execute_process(
    COMMAND ${COMPILER} -std=c++17 -x c++ -M -MG -I${SOURCE_DIR}/src/core/include -isystem ${EIGEN_INCLUDE} ${file}
    OUTPUT_VARIABLE deps ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(APPEND errors "\n  ${file}: preprocessing failed: ${err}")
    continue()
  endif()
  string(REPLACE "\\\n" " " deps "${deps}")
  string(REGEX REPLACE "^[^:]*:" "" deps "${deps}")
  string(REGEX REPLACE "[ \t\r\n]+" ";" deps "${deps}")
  foreach(dep ${deps})
    if(dep STREQUAL "" OR dep STREQUAL file)
      continue()
    endif()
    get_filename_component(dep "${dep}" ABSOLUTE BASE_DIR ${SOURCE_DIR})
    string(FIND "${dep}" "${SOURCE_DIR}/src/core/include/unik_search/core/" in_core_include)
    string(FIND "${dep}" "${SOURCE_DIR}/src/core/" in_core_src)
    string(FIND "${dep}" "${EIGEN_INCLUDE}/" in_eigen)
    if(in_core_include EQUAL 0 OR in_core_src EQUAL 0 OR in_eigen EQUAL 0)
      continue()
    endif()
    if(dep MATCHES "^/usr/lib/gcc/" OR dep MATCHES "^/usr/lib/llvm")
      continue()
    endif()
    if(dep MATCHES "^/usr/include/([^/]+)$")
      continue()  # plain C headers such as /usr/include/stdio.h
    endif()
    if(dep MATCHES "^/usr/include/([^/]+)/")
      list(FIND allowed_system_dirs "${CMAKE_MATCH_1}" allowed)
      if(NOT allowed EQUAL -1)
        continue()
      endif()
    endif()
    string(APPEND errors "\n  ${file} includes ${dep}")
  endforeach()
endforeach()
if(errors)
  message(FATAL_ERROR "unik_core must include only Eigen and the standard library "
                      "(no ROS, OpenCV or LCM):${errors}")
endif()
file(WRITE ${STAMP} "ok\n")
