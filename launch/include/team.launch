<launch>
  <!-- Robots index .. agents-1 of sim_team.launch: roslaunch has no loops, so
       this file launches robot <index> and includes itself for the next one. -->
  <arg name="index"/>
  <arg name="agents"/>
  <arg name="robot_config"/>
  <arg name="sensor_file"/>
  <arg name="seed"/>
  <arg name="grid_width"/>
  <arg name="grid_height"/>
  <arg name="cell_size"/>
  <arg name="team_topic"/>
  <arg name="output"/>
  <arg name="detector" default="false"/>
  <arg name="detector_input" default=""/>
  <arg name="detection_noise" default=""/>
  <arg name="detector_max_frame_age" default=""/>
  <arg name="detector_tiles" default=""/>
  <arg name="detector_ground_relief" default=""/>

  <include file="$(find unik_search)/launch/robot.launch">
    <arg name="id" value="$(arg index)"/>
    <arg name="team_size" value="$(arg agents)"/>
    <arg name="config" value="$(arg robot_config)"/>
    <arg name="sensor" value="$(arg sensor_file)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="grid_width" value="$(arg grid_width)"/>
    <arg name="grid_height" value="$(arg grid_height)"/>
    <arg name="cell_size" value="$(arg cell_size)"/>
    <arg name="team_topic" value="$(arg team_topic)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="detector" value="$(arg detector)"/>
    <arg name="detector_input" value="$(arg detector_input)"/>
    <arg name="detection_noise" value="$(arg detection_noise)"/>
    <arg name="detector_max_frame_age" value="$(arg detector_max_frame_age)"/>
    <!-- world_node's camera mode hands the detector one frame per action. -->
    <arg name="detector_mode" value="continuous"/>
    <arg name="detector_tiles" value="$(arg detector_tiles)"/>
    <arg name="detector_ground_relief" value="$(arg detector_ground_relief)"/>
  </include>

  <include if="$(eval index + 1 &lt; agents)" file="$(dirname)/team.launch">
    <arg name="index" value="$(eval index + 1)"/>
    <arg name="agents" value="$(arg agents)"/>
    <arg name="robot_config" value="$(arg robot_config)"/>
    <arg name="sensor_file" value="$(arg sensor_file)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="grid_width" value="$(arg grid_width)"/>
    <arg name="grid_height" value="$(arg grid_height)"/>
    <arg name="cell_size" value="$(arg cell_size)"/>
    <arg name="team_topic" value="$(arg team_topic)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="detector" value="$(arg detector)"/>
    <arg name="detector_input" value="$(arg detector_input)"/>
    <arg name="detection_noise" value="$(arg detection_noise)"/>
    <arg name="detector_max_frame_age" value="$(arg detector_max_frame_age)"/>
    <arg name="detector_tiles" value="$(arg detector_tiles)"/>
    <arg name="detector_ground_relief" value="$(arg detector_ground_relief)"/>
  </include>
</launch>
