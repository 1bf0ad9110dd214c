<launch>
  <!-- The ground station's view of a team in this master: team_view_node under
       team/ (markers and heat map from the team estimator's belief and
       integrated measurements, team_status when an observer bridge publishes
       it) and RViz with launch/rviz/ground_station.rviz. ground_station.launch
       includes it; scripts/demo launches it beside sim_team.launch (its rviz option)
       (whose team/estimator is the observer). docs/ground_station.md -->
  <arg name="team_size" doc="number of robots in the team"/>
  <arg name="config" default="$(find unik_search)/config/robot/default.yaml" doc="the robots' config"/>
  <arg name="sensor" default="$(find unik_search)/config/sensor/paper.yaml" doc="the robots' sensor file"/>
  <arg name="view_config" default="$(find unik_search)/config/ground_station/view.yaml"/>
  <arg name="grid_width" default="" doc="cells: overrides grid/width of the config"/>
  <arg name="grid_height" default="" doc="cells: overrides grid/height of the config"/>
  <arg name="cell_size" default="" doc="[m] overrides grid/cell_size of the config"/>
  <arg name="rviz" default="true" doc="start RViz"/>
  <arg name="rviz_config" default="$(find unik_search)/launch/rviz/ground_station.rviz"/>
  <arg name="rviz_required" default="false" doc="closing RViz stops the launch"/>
  <arg name="output" default="log" doc="log or screen"/>

  <group ns="team">
    <node pkg="unik_search" type="team_view_node" name="view" output="$(arg output)" required="true">
      <rosparam command="load" file="$(arg sensor)"/>
      <rosparam command="load" file="$(arg config)"/>
      <rosparam command="load" file="$(arg view_config)"/>
      <param name="team_size" value="$(arg team_size)"/>
      <param if="$(eval arg('grid_width') != '')" name="grid/width" value="$(arg grid_width)"/>
      <param if="$(eval arg('grid_height') != '')" name="grid/height" value="$(arg grid_height)"/>
      <param if="$(eval arg('cell_size') != '')" name="grid/cell_size" type="double" value="$(arg cell_size)"/>
    </node>
  </group>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" output="$(arg output)"
        args="-d $(arg rviz_config)" required="$(arg rviz_required)"/>
</launch>
