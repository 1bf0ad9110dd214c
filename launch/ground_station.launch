<launch>
  <!-- The ground station: a laptop on the team's LAN with its own ROS master.
       Under the namespace team/: lcm_bridge_node as an observer (robot_id -1:
       receives and checks everything, sends nothing), the team estimator
       (robot_id -1, the robots' method from the same config), team_view_node
       (markers and heat map) and RViz with launch/rviz/ground_station.rviz.
         roslaunch unik_search ground_station.launch team_size:=3 team_key:=team.key mission:=mission grid:=16x16 \
           observer_key:=observer.key
       observer_key: the station's own key (unik_keygen observer FILE), listed in the roster
       (unik_keygen roster with the option observer FILE.pub): the bridge checks its receiver MAC in each
       packet (~80,000/s) instead of each robot's signature (~10,000/s); '' : signatures.
       The status board in a terminal (also over ssh): scripts/run unik_status.
       docs/ground_station.md -->
  <arg name="team_size" doc="number of robots in the team"/>
  <arg name="team_key" doc="team key file (chmod 600), the robots' one"/>
  <arg name="mission" default="" doc="mission file, the robots' one ('' : 'mission' next to team_key)"/>
  <arg name="mission_file"
       value="$(eval arg('mission') or ((arg('team_key').rsplit('/', 1)[0] + '/mission') if '/' in arg('team_key') else 'mission'))"/>
  <arg name="roster" default="" doc="the mission's roster of robot public keys, the robots' one ('' : 'roster' next to team_key)"/>
  <arg name="roster_file"
       value="$(eval arg('roster') or ((arg('team_key').rsplit('/', 1)[0] + '/roster') if '/' in arg('team_key') else 'roster'))"/>
  <arg name="observer_key" default="" doc="the ground station's observer key (chmod 600; '' : none, signatures are checked)"/>
  <arg name="bridge_stats" default="" doc="file the bridge writes its counts to when it stops ('' : none)"/>
  <arg name="config" default="$(find unik_search)/config/robot/default.yaml" doc="the robots' config"/>
  <arg name="sensor" default="$(find unik_search)/config/sensor/paper.yaml" doc="the robots' sensor file"/>
  <arg name="view_config" default="$(find unik_search)/config/ground_station/view.yaml"/>
  <arg name="grid" default="" doc="WxH cells: overrides grid/width and grid/height of the config"/>
  <arg name="cell_size" default="" doc="[m] overrides grid/cell_size of the config"/>
  <arg name="lcm_url" default="udpm://239.255.76.67:7667?ttl=1" doc="the team's LCM URL"/>
  <arg name="peer_stale_after" default="" doc="[s] overrides bridge/peer_stale_after: robots not heard this long are greyed"/>
  <arg name="rviz" default="true" doc="start RViz"/>
  <arg name="rviz_config" default="$(find unik_search)/launch/rviz/ground_station.rviz"/>
  <arg name="rviz_required" default="false" doc="closing RViz stops the station (scripts/ground_station_view)"/>
  <arg name="output" default="log" doc="log or screen"/>

  <arg name="grid_width" value="$(eval str(arg('grid')).split('x')[0] if arg('grid') else '')"/>
  <arg name="grid_height" value="$(eval str(arg('grid')).split('x')[1] if arg('grid') else '')"/>

  <group ns="team">
    <node pkg="unik_search" type="lcm_bridge_node" name="lcm_bridge" output="$(arg output)"
          respawn="true" respawn_delay="0.5">
      <rosparam command="load" file="$(arg sensor)"/>
      <rosparam command="load" file="$(arg config)"/>
      <param name="robot_id" value="-1"/>
      <param name="team_size" value="$(arg team_size)"/>
      <param if="$(eval arg('grid_width') != '')" name="grid/width" value="$(arg grid_width)"/>
      <param if="$(eval arg('grid_height') != '')" name="grid/height" value="$(arg grid_height)"/>
      <param if="$(eval arg('cell_size') != '')" name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <param if="$(eval arg('peer_stale_after') != '')" name="bridge/peer_stale_after" type="double"
             value="$(arg peer_stale_after)"/>
      <param name="lcm_url" value="$(arg lcm_url)"/>
      <param name="team_key_file" value="$(arg team_key)"/>
      <param name="mission_file" value="$(arg mission_file)"/>
      <param name="roster_file" value="$(arg roster_file)"/>
      <param name="observer_key_file" value="$(arg observer_key)"/>
      <param name="bridge/stats_file" value="$(arg bridge_stats)"/>
      <param name="bridge/durable_log" value=""/>
    </node>
    <node pkg="unik_search" type="estimator_node" name="estimator" output="$(arg output)" required="true">
      <rosparam command="load" file="$(arg sensor)"/>
      <rosparam command="load" file="$(arg config)"/>
      <param name="robot_id" value="-1"/>
      <param name="team_size" value="$(arg team_size)"/>
      <param if="$(eval arg('grid_width') != '')" name="grid/width" value="$(arg grid_width)"/>
      <param if="$(eval arg('grid_height') != '')" name="grid/height" value="$(arg grid_height)"/>
      <param if="$(eval arg('cell_size') != '')" name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <param name="estimator/durable_log/path" value=""/>
    </node>
  </group>
  <include file="$(find unik_search)/launch/include/team_view.launch">
    <arg name="team_size" value="$(arg team_size)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="sensor" value="$(arg sensor)"/>
    <arg name="view_config" value="$(arg view_config)"/>
    <arg name="grid_width" value="$(arg grid_width)"/>
    <arg name="grid_height" value="$(arg grid_height)"/>
    <arg name="cell_size" value="$(arg cell_size)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(arg rviz_config)"/>
    <arg name="rviz_required" value="$(arg rviz_required)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
