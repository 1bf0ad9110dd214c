# `make install` (catkin's install space, or any CMAKE_INSTALL_PREFIX): the
# package installs like any ROS package, so `roslaunch unik_search ...` and
# `rosrun unik_search <tool>` work from the install space without the source
# tree. test/build/install_tree_test.sh installs into a scratch prefix and
# checks what a robot needs is there.
set(UNIK_INSTALLED_LIBRARIES unik_core unik_ros unik_lcm unik_lcm_ros unik_perception unik_perception_ros)
set(UNIK_INSTALLED_PROGRAMS ${UNIK_ROS_NODES} lcm_bridge_node detector_node
  unik_sim unik_bench unik_geo unik_status unik_replay unik_keygen unik_lcm_tool unik_operator
  unik_detect unik_render unik_calibrate)
install(TARGETS ${UNIK_INSTALLED_LIBRARIES}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS ${UNIK_INSTALLED_PROGRAMS} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# Each layer's headers live beside its sources (src/<layer>/include/unik_search/<layer>)
# and install into the one catkin include tree, as a single header tree would.
foreach(layer core lcm perception ros)
  install(DIRECTORY src/${layer}/include/unik_search/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
    FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(DIRECTORY launch config lcmtypes DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The Python tools a user runs beside the nodes (belief maps, GeoJSON, plots)
# and the harness package they import.
catkin_install_python(PROGRAMS
  scripts/belief_geojson.py scripts/plot_belief.py scripts/plot_figures.py
  scripts/plot_calibration.py scripts/plot_reliability.py scripts/figure_stats.py
  scripts/regime_tables.py scripts/seed_stats.py scripts/measurement_latency.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY scripts/unik_harness DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
  PATTERN "test_*" EXCLUDE PATTERN "__pycache__" EXCLUDE)
# The detector's network (scripts/setup puts it in .deps/models): installed
# beside the package's share files; robots running from the install space set
# detector/model_dir (or UNIK_MODELS) to $(find unik_search)/models.
if(EXISTS ${PROJECT_SOURCE_DIR}/.deps/models)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/.deps/models/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/models)
endif()
