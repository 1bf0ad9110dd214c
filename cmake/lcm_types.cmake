# Generates C++ headers from lcmtypes/*.lcm with lcm-gen at build time.
# Included by cmake/lcm.cmake and by the fuzzer's own configuration.
set(UNIK_LCM_TYPE_FILES
  ${CMAKE_CURRENT_LIST_DIR}/../lcmtypes/unik_receiver_mac_t.lcm
  ${CMAKE_CURRENT_LIST_DIR}/../lcmtypes/unik_measurement_t.lcm
  ${CMAKE_CURRENT_LIST_DIR}/../lcmtypes/unik_heartbeat_t.lcm
  ${CMAKE_CURRENT_LIST_DIR}/../lcmtypes/unik_request_t.lcm
  ${CMAKE_CURRENT_LIST_DIR}/../lcmtypes/unik_estimator_config_t.lcm
  ${CMAKE_CURRENT_LIST_DIR}/../lcmtypes/unik_operator_command_t.lcm)
# Headers lcm-gen writes for those files (package unik_lcm).
set(UNIK_LCM_TYPE_NAMES receiver_mac_t measurement_t heartbeat_t source_count_t request_t seq_range_t estimator_config_t operator_command_t)

# unik_lcm_generate(<lcm-gen executable> <output dir> <target name>): an
# INTERFACE target whose include directory holds unik_lcm/<type>.hpp.
function(unik_lcm_generate lcm_gen out_dir target)
  set(headers "")
  foreach(name ${UNIK_LCM_TYPE_NAMES})
    list(APPEND headers ${out_dir}/unik_lcm/${name}.hpp)
  endforeach()
  add_custom_command(
    OUTPUT ${headers}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
    COMMAND ${lcm_gen} --cpp --cpp-std c++11 --cpp-hpath ${out_dir} ${UNIK_LCM_TYPE_FILES}
    DEPENDS ${UNIK_LCM_TYPE_FILES}
    COMMENT "Generating C++ LCM types from lcmtypes/"
    VERBATIM)
  add_custom_target(${target}_gen DEPENDS ${headers})
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_gen)
  target_include_directories(${target} SYSTEM INTERFACE ${out_dir})
endfunction()

# unik_lcm_generate_python(<lcm-gen executable> <output dir> <target name>):
# the same types as Python modules (<output dir>/unik_lcm/<type>.py) for the
# scripts' harness (scripts/unik_harness/lcm_logs.py), built with ALL.
function(unik_lcm_generate_python lcm_gen out_dir target)
  set(modules ${out_dir}/unik_lcm/__init__.py)
  foreach(name ${UNIK_LCM_TYPE_NAMES})
    list(APPEND modules ${out_dir}/unik_lcm/${name}.py)
  endforeach()
  add_custom_command(
    OUTPUT ${modules}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
    COMMAND ${lcm_gen} --python --ppath ${out_dir} ${UNIK_LCM_TYPE_FILES}
    DEPENDS ${UNIK_LCM_TYPE_FILES}
    COMMENT "Generating Python LCM types from lcmtypes/"
    VERBATIM)
  add_custom_target(${target} ALL DEPENDS ${modules})
endfunction()
