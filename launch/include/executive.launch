<launch>
  <!-- One robot's executive_node (robot_<id>/executive), and in simulation its
       sim_base_node (robot_<id>/sim_base) in place of move_base and the camera.
       On a robot: include it beside robot.launch, with move_base serving
       robot_<id>/move_base and tf map -> base_link (see docs/ros_executive.md). -->
  <arg name="id"/>
  <arg name="team_size"/>
  <arg name="grid_width"/>
  <arg name="grid_height"/>
  <arg name="cell_size"/>
  <arg name="config" default="$(find unik_search)/config/executive/default.yaml"/>
  <arg name="base_frame" default="base_link" doc="tf frame of the robot base"/>
  <arg name="expected_speed" default="" doc="[m/s] overrides executive/expected_speed"/>
  <arg name="settle_time" default="" doc="[s] overrides executive/settle_time"/>
  <arg name="max_measurements" default="" doc="overrides executive/max_measurements"/>
  <arg name="stop_at_declaration" default="true" doc="hold (DECLARED) once the robot's belief declares the search complete"/>
  <arg name="sim_base" default="false" doc="also start sim_base_node as this robot's base and sensor"/>
  <arg name="sim_base_config" default="$(find unik_search)/config/executive/sim_base.yaml"/>
  <arg name="sensor" default="$(find unik_search)/config/sensor/paper.yaml" doc="sim base: ground-truth sensor"/>
  <arg name="seed" default="0"/>
  <arg name="targets" default="5"/>
  <arg name="time_scale" default="20.0"/>
  <arg name="speed" default="2.0" doc="[m/s] simulated base speed"/>
  <arg name="blocked" default="" doc="comma-separated cells the sim base cannot reach"/>
  <arg name="abort_probability" default="0.0"/>
  <arg name="publish_ground_truth" default="false"/>
  <arg name="base_sensor" default="simulated"
       doc="sim base: simulated (SimulatedSensor) or camera (renders RGB-D frames for a triggered detector_node)"/>
  <arg name="output" default="log"/>

  <group ns="robot_$(arg id)">
    <node pkg="unik_search" type="executive_node" name="executive" output="$(arg output)" required="true">
      <rosparam command="load" file="$(arg config)"/>
      <param name="robot_id" value="$(arg id)"/>
      <param name="team_size" value="$(arg team_size)"/>
      <param name="grid/width" value="$(arg grid_width)"/>
      <param name="grid/height" value="$(arg grid_height)"/>
      <param name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <param name="executive/frames/base_link" value="$(arg base_frame)"/>
      <param if="$(eval arg('expected_speed') != '')" name="executive/expected_speed" type="double"
             value="$(arg expected_speed)"/>
      <param if="$(eval arg('settle_time') != '')" name="executive/settle_time" type="double"
             value="$(arg settle_time)"/>
      <param if="$(eval arg('max_measurements') != '')" name="executive/max_measurements"
             value="$(arg max_measurements)"/>
      <param name="executive/stop_at_declaration" value="$(arg stop_at_declaration)"/>
    </node>

    <node if="$(arg sim_base)" pkg="unik_search" type="sim_base_node" name="sim_base" output="$(arg output)"
          required="true">
      <rosparam command="load" file="$(arg sensor)"/>
      <rosparam command="load" file="$(arg sim_base_config)"/>
      <param name="robot_id" value="$(arg id)"/>
      <param name="team_size" value="$(arg team_size)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="grid/width" value="$(arg grid_width)"/>
      <param name="grid/height" value="$(arg grid_height)"/>
      <param name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <param name="base/targets" value="$(arg targets)"/>
      <param name="base/time_scale" type="double" value="$(arg time_scale)"/>
      <param name="base/speed" type="double" value="$(arg speed)"/>
      <param name="base/blocked_cells" type="str" value="$(arg blocked)"/>
      <param name="base/abort_probability" type="double" value="$(arg abort_probability)"/>
      <param name="base/frames/base_link" value="$(arg base_frame)"/>
      <param name="base/publish_ground_truth" value="$(arg publish_ground_truth)"/>
      <param name="base/publishers/ground_truth/topic" value="/ground_truth"/>
      <param name="base/sensor" value="$(arg base_sensor)"/>
      <!-- The detector calibration's camera height (config/world/camera.yaml). -->
      <param name="base/camera/z" type="double" value="1.8"/>
      <param name="base/frames/camera" value="robot_$(arg id)/camera_link"/>
      <param name="base/frames/camera_optical" value="robot_$(arg id)/camera_optical_frame"/>
    </node>
  </group>
</launch>
