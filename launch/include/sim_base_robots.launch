<launch>
  <!-- Robots index .. agents-1 of sim_base_team.launch (roslaunch has no loops):
       robot.launch (estimator, planner, team relay) and executive.launch
       (executive + sim base) for robot <index>, then itself for the next. -->
  <arg name="index"/>
  <arg name="agents"/>
  <arg name="robot_config"/>
  <arg name="sensor_file"/>
  <arg name="seed"/>
  <arg name="targets"/>
  <arg name="grid_width"/>
  <arg name="grid_height"/>
  <arg name="cell_size"/>
  <arg name="team_topic"/>
  <arg name="time_scale"/>
  <arg name="speed"/>
  <arg name="blocked"/>
  <arg name="abort_probability"/>
  <arg name="max_measurements"/>
  <arg name="output"/>
  <arg name="camera" default="false"/>
  <arg name="detector_input" default=""/>
  <arg name="detection_noise" default=""/>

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
    <arg name="detector" value="$(arg camera)"/>
    <arg name="detector_input" value="$(arg detector_input)"/>
    <arg name="detection_noise" value="$(arg detection_noise)"/>
  </include>
  <include file="$(find unik_search)/launch/include/executive.launch">
    <arg name="id" value="$(arg index)"/>
    <arg name="team_size" value="$(arg agents)"/>
    <arg name="grid_width" value="$(arg grid_width)"/>
    <arg name="grid_height" value="$(arg grid_height)"/>
    <arg name="cell_size" value="$(arg cell_size)"/>
    <arg name="base_frame" value="robot_$(arg index)/base_link"/>
    <!-- Wall-clock executive, simulated base: the base looks time_scale times faster. -->
    <arg name="expected_speed" value="$(eval float(arg('speed')) * float(arg('time_scale')))"/>
    <arg name="settle_time" value="0.05"/>
    <arg name="max_measurements" value="$(arg max_measurements)"/>
    <arg name="sim_base" value="true"/>
    <arg name="sensor" value="$(arg sensor_file)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="targets" value="$(arg targets)"/>
    <arg name="time_scale" value="$(arg time_scale)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="blocked" value="$(arg blocked)"/>
    <arg name="abort_probability" value="$(arg abort_probability)"/>
    <arg name="publish_ground_truth" value="$(eval arg('index') == 0)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="base_sensor" value="$(eval 'camera' if camera else 'simulated')"/>
  </include>

  <include if="$(eval index + 1 &lt; agents)" file="$(dirname)/sim_base_robots.launch">
    <arg name="index" value="$(eval index + 1)"/>
    <arg name="agents" value="$(arg agents)"/>
    <arg name="robot_config" value="$(arg robot_config)"/>
    <arg name="sensor_file" value="$(arg sensor_file)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="targets" value="$(arg targets)"/>
    <arg name="grid_width" value="$(arg grid_width)"/>
    <arg name="grid_height" value="$(arg grid_height)"/>
    <arg name="cell_size" value="$(arg cell_size)"/>
    <arg name="team_topic" value="$(arg team_topic)"/>
    <arg name="time_scale" value="$(arg time_scale)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="blocked" value="$(arg blocked)"/>
    <arg name="abort_probability" value="$(arg abort_probability)"/>
    <arg name="max_measurements" value="$(arg max_measurements)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="detector_input" value="$(arg detector_input)"/>
    <arg name="detection_noise" value="$(arg detection_noise)"/>
  </include>
</launch>
