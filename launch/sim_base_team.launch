<launch>
  <!-- The real-robot path with simulated bases, in one ROS master, free-running:
       per robot executive_node + sim_base_node (move_base action, tf, odometry,
       triggered simulated sensor) + estimator + planner + a relay to the team
       topic, and the observer estimator (/team/belief).
       roslaunch unik_search sim_base_team.launch agents:=3 blocked:=5,17 abort_probability:=0.1 -->
  <arg name="agents" default="3" doc="number of robots"/>
  <arg name="targets" default="5"/>
  <arg name="grid" default="16x16" doc="WxH cells"/>
  <arg name="cell_size" default="15.0" doc="[m]"/>
  <arg name="seed" default="0"/>
  <arg name="max_measurements" default="0" doc="per robot (the executive's budget; 0: unlimited)"/>
  <arg name="sensor" default="paper"
       doc="a name in config/sensor/ or a YAML path; camera: each base renders RGB-D frames on request and the
            robot's triggered detector_node measures them"/>
  <arg name="detector_input" default="1280x736"
       doc="sensor:=camera: YOLO input WxH (960x544 or 1280x736); the filters assume
            config/perception/detection_noise_camera_WxH_44deg.yaml"/>
  <arg name="robot_config" default="$(find unik_search)/config/robot/default.yaml"/>
  <arg name="time_scale" default="20.0" doc="simulated s per wall s of the bases"/>
  <arg name="speed" default="2.0" doc="[m/s] simulated base speed"/>
  <arg name="blocked" default="" doc="comma-separated cells (y * width + x) no base can reach"/>
  <arg name="abort_probability" default="0.0" doc="each goal aborted on the way with this probability"/>
  <arg name="team_topic" default="/team_measurements"/>
  <arg name="output" default="log"/>

  <arg name="sensor_file" value="$(eval sensor if sensor.endswith('.yaml') else find('unik_search') + '/config/sensor/' + sensor + '.yaml')"/>
  <arg name="camera" value="$(eval sensor == 'camera')"/>
  <arg name="detection_noise" value="$(eval find('unik_search') + '/config/perception/detection_noise_camera_' + detector_input + '_44deg.yaml' if sensor == 'camera' else '')"/>
  <arg name="grid_width" value="$(eval int(str(grid).split('x')[0]))"/>
  <arg name="grid_height" value="$(eval int(str(grid).split('x')[1]))"/>

  <include file="$(find unik_search)/launch/include/sim_base_robots.launch">
    <arg name="index" value="0"/>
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
    <arg name="detector_input" value="$(eval detector_input if camera else '')"/>
    <arg name="detection_noise" value="$(arg detection_noise)"/>
  </include>

  <group ns="team">
    <node pkg="unik_search" type="estimator_node" name="estimator" output="$(arg output)" required="true">
      <rosparam command="load" file="$(arg sensor_file)"/>
      <rosparam command="load" file="$(arg robot_config)"/>
      <rosparam if="$(arg camera)" command="load" file="$(arg detection_noise)"/>
      <param name="robot_id" value="-1"/>
      <param name="team_size" value="$(arg agents)"/>
      <param name="grid/width" value="$(arg grid_width)"/>
      <param name="grid/height" value="$(arg grid_height)"/>
      <param name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <remap from="team_measurements" to="$(arg team_topic)"/>
    </node>
  </group>
</launch>
