<launch>
  <!-- A simulated team in one ROS master: world_node (ground truth, motion, sensing),
       J robots (estimator + planner + a relay to the shared team topic) and an
       observer estimator (/team/belief) that hears every measurement.
       roslaunch unik_search sim_team.launch agents:=4 targets:=5 grid:=16x16 seed:=0 -->
  <arg name="agents" default="4" doc="number of robots"/>
  <arg name="targets" default="5" doc="number of targets (unknown to the robots)"/>
  <arg name="grid" default="16x16" doc="WxH cells"/>
  <arg name="cell_size" default="15.0" doc="[m] side of a cell"/>
  <arg name="seed" default="0" doc="world, start cells, sensing and planning all derive from it"/>
  <arg name="max_measurements" default="800" doc="the team's measurement budget (0: unlimited)"/>
  <arg name="sensor" default="paper"
       doc="sensor model: a name in config/sensor/ (paper, precise) or a path to a YAML file; camera:
            the world renders RGB-D views and each robot's detector_node measures them"/>
  <arg name="detector_input" default="1280x736"
       doc="sensor:=camera: YOLO input WxH (960x544 or 1280x736, the calibrated sizes); the filters
            assume config/perception/detection_noise_camera_WxH_44deg.yaml"/>
  <arg name="detector_tiles" default="true"
       doc="sensor:=camera: far sight, the detectors also run on enlarged tiles of the horizon band; the
            filters then assume config/perception/detection_noise_camera_WxH_44deg_tiled.yaml (false: the
            full frame alone and the _44deg file; measured over 8 seeds in docs/perception/far_sight.md)"/>
  <arg name="trees" default="0"
       doc="sensor:=camera: trees per hectare in the rendered world (and bushes, rocks, posts), by the seed"/>
  <arg name="terrain" default="0"
       doc="sensor:=camera: [m] amplitude of the rendered ground's undulation, by the seed; 0: flat"/>
  <arg name="robot_config" default="$(find unik_search)/config/robot/default.yaml"/>
  <arg name="world_config" default="$(find unik_search)/config/world/sim.yaml"/>
  <arg name="time_scale" default="0.0" doc="simulated s per wall s; 0: as fast as the team computes"/>
  <arg name="start_delay" default="0.0" doc="[s] wall time before the first event"/>
  <arg name="team_topic" default="/team_measurements" doc="topic the robots share measurements on"/>
  <arg name="rviz" default="false" doc="start RViz with launch/rviz/unik.rviz"/>
  <arg name="output" default="log" doc="log or screen"/>

  <arg name="sensor_file" value="$(eval sensor if sensor.endswith('.yaml') else find('unik_search') + '/config/sensor/' + sensor + '.yaml')"/>
  <arg name="camera" value="$(eval sensor == 'camera')"/>
  <arg name="detection_noise" value="$(eval find('unik_search') + '/config/perception/detection_noise_camera_' + detector_input + '_44deg' + ('_tiled' if str(detector_tiles).lower() == 'true' else '') + '.yaml' if sensor == 'camera' else '')"/>
  <arg name="grid_width" value="$(eval int(str(grid).split('x')[0]))"/>
  <arg name="grid_height" value="$(eval int(str(grid).split('x')[1]))"/>

  <node pkg="unik_search" type="world_node" name="world" output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg sensor_file)"/>
    <rosparam command="load" file="$(arg world_config)"/>
    <rosparam if="$(arg camera)" command="load" file="$(find unik_search)/config/world/camera.yaml"/>
    <param name="agents" value="$(arg agents)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="grid/width" value="$(arg grid_width)"/>
    <param name="grid/height" value="$(arg grid_height)"/>
    <param name="grid/cell_size" type="double" value="$(arg cell_size)"/>
    <param name="world/targets" value="$(arg targets)"/>
    <param name="world/max_measurements" value="$(arg max_measurements)"/>
    <param name="world/time_scale" type="double" value="$(arg time_scale)"/>
    <param name="world/start_delay" type="double" value="$(arg start_delay)"/>
    <param if="$(arg camera)" name="world/camera/trees" type="double" value="$(arg trees)"/>
    <param if="$(arg camera)" name="world/camera/terrain" type="double" value="$(arg terrain)"/>
  </node>

  <include file="$(find unik_search)/launch/include/team.launch">
    <arg name="index" value="0"/>
    <arg name="agents" value="$(arg agents)"/>
    <arg name="robot_config" value="$(arg robot_config)"/>
    <arg name="sensor_file" value="$(arg sensor_file)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="grid_width" value="$(arg grid_width)"/>
    <arg name="grid_height" value="$(arg grid_height)"/>
    <arg name="cell_size" value="$(arg cell_size)"/>
    <arg name="team_topic" value="$(arg team_topic)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="detector" value="$(arg camera)"/>
    <arg name="detector_input" value="$(eval detector_input if camera else '')"/>
    <arg name="detection_noise" value="$(arg detection_noise)"/>
    <!-- Lockstep hands a detector one frame at a time and waits: no frame goes stale,
         and a frame the world sends again keeps its stamp. -->
    <arg name="detector_max_frame_age" value="$(eval '0.0' if camera else '')"/>
    <arg name="detector_tiles" value="$(eval detector_tiles if camera else '')"/>
    <!-- The world's terrain amplitude is the band's relief, as unik_render and unik_calibrate default it. -->
    <arg name="detector_ground_relief" value="$(eval terrain if camera else '')"/>
  </include>

  <group ns="team">
    <node pkg="unik_search" type="estimator_node" name="estimator" output="$(arg output)" required="true">
      <rosparam command="load" file="$(arg sensor_file)"/>
      <rosparam if="$(arg camera)" command="load" file="$(arg detection_noise)"/>
      <rosparam command="load" file="$(arg robot_config)"/>
      <param name="robot_id" value="-1"/>
      <param name="team_size" value="$(arg agents)"/>
      <param name="grid/width" value="$(arg grid_width)"/>
      <param name="grid/height" value="$(arg grid_height)"/>
      <param name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <remap from="team_measurements" to="$(arg team_topic)"/>
    </node>
  </group>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find unik_search)/launch/rviz/unik.rviz"/>
</launch>
