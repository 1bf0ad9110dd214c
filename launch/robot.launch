<launch>
  <!-- One robot's estimator_node and planner_node, under the namespace robot_<id>.
       On a robot: roslaunch unik_search robot.launch id:=1 team_size:=4 bridge:=true team_key:=/etc/unik/team.key
       (lcm_bridge_node then shares over LCM and hands teammates' measurements to the
       estimator on team_measurements; the estimator keeps a durable log and respawns). -->
  <arg name="id" doc="0-based robot id (= the team's agent id)"/>
  <arg name="team_size" doc="number of robots in the team"/>
  <arg name="config" default="$(find unik_search)/config/robot/default.yaml"
       doc="estimator and planner parameters (see config/robot/)"/>
  <arg name="sensor" default="$(find unik_search)/config/sensor/paper.yaml"
       doc="sensor model the filters assume (see config/sensor/)"/>
  <arg name="seed" default="0" doc="team seed; the planner draws from its own stream of it"/>
  <arg name="grid_width" default="" doc="[cells] overrides grid/width of the config"/>
  <arg name="grid_height" default="" doc="[cells] overrides grid/height of the config"/>
  <arg name="cell_size" default="" doc="[m] overrides grid/cell_size of the config"/>
  <arg name="team_topic" default=""
       doc="single-master simulation only: a topic shared by the team; a relay copies this robot's
            measurements there and the estimator takes team_measurements from it (it drops echoes
            of its own)"/>
  <arg name="detector" default="false"
       doc="also run detector_node: this robot's measurements come from its RGB-D camera (camera/...)"/>
  <arg name="detector_config" default="$(find unik_search)/config/perception/detector.yaml"
       doc="detector_node parameters"/>
  <arg name="detector_input" default="" doc="WxH: overrides the detector's network input size"/>
  <arg name="detector_tiles" default="" doc="true|false: overrides detector/tiles/enabled (far sight on the horizon band)"/>
  <arg name="detector_ground_relief" default=""
       doc="[m] overrides detector/tiles/ground_relief (the band also holds people on ground this much above or below the camera's)"/>
  <arg name="detector_max_frame_age" default=""
       doc="[s] overrides detector/max_frame_age (0: no age check, as in the lockstep simulation)"/>
  <arg name="detector_mode" default="triggered"
       doc="triggered (robots): measure only when executive_node asks (measure_request), from the first
            frame after it whose camera pose matches the action; continuous: every frame (lockstep simulation)"/>
  <arg name="detection_noise" default=""
       doc="a calibration YAML (unik_calibrate, config/perception/) loaded after the sensor file: the
            detection noise the filters assume"/>
  <arg name="bridge" default="false"
       doc="start lcm_bridge_node: share with teammates over LCM (real robots; not with team_topic)"/>
  <arg name="lcm_url" default="udpm://239.255.76.67:7667?ttl=1" doc="the team's LCM URL (bridge)"/>
  <arg name="team_key" default="" doc="team key file, chmod 600 (bridge; unik_keygen team FILE)"/>
  <arg name="mission" default=""
       doc="mission file (unik_keygen mission FILE --authority AUTHORITY.pub), the same on every robot of a mission ('' : the
            file 'mission' next to team_key); docs/security.md"/>
  <arg name="mission_file"
       value="$(eval arg('mission') or ((arg('team_key').rsplit('/', 1)[0] + '/mission') if '/' in arg('team_key') else 'mission'))"/>
  <arg name="robot_key" default=""
       doc="this robot's own secret key (unik_keygen robot FILE; '' : the file 'robot_ID.key' next to
            team_key); signs its measurements, heartbeats and requests"/>
  <arg name="robot_key_file"
       value="$(eval arg('robot_key') or (((arg('team_key').rsplit('/', 1)[0] + '/') if '/' in arg('team_key') else '') + 'robot_' + str(arg('id')) + '.key'))"/>
  <arg name="roster" default=""
       doc="the mission's roster of robot public keys (unik_keygen roster FILE ...), the same on every
            robot ('' : the file 'roster' next to team_key)"/>
  <arg name="roster_file"
       value="$(eval arg('roster') or ((arg('team_key').rsplit('/', 1)[0] + '/roster') if '/' in arg('team_key') else 'roster'))"/>
  <arg name="durable_log"
       default="$(eval (optenv('ROS_HOME', env('HOME') + '/.ros') + '/unik_search/robot_' + str(arg('id')) + '_measurements.lcmlog') if arg('bridge') else '')"
       doc="the estimator's durable measurement log ('' : none; default with bridge:=true:
            ROS_HOME/unik_search/robot_ID_measurements.lcmlog). An existing log is reloaded:
            move it away to start a new mission"/>
  <arg name="respawn_estimator" default="$(eval arg('durable_log') != '')"
       doc="respawn a dead estimator (it reloads its durable log and continues)"/>
  <arg name="final_belief" default="" doc="CSV the estimator writes its belief to when it stops"/>
  <arg name="bridge_stats" default="" doc="JSON the bridge writes its counts to when it stops"/>
  <arg name="required" default="true" doc="stop the whole launch when one of these nodes dies
       (not the bridge, and not a respawning estimator)"/>
  <arg name="output" default="log" doc="log or screen"/>

  <group ns="robot_$(arg id)">
    <node pkg="unik_search" type="estimator_node" name="estimator" output="$(arg output)"
          required="$(eval arg('required') and not arg('respawn_estimator'))"
          respawn="$(arg respawn_estimator)" respawn_delay="0.5">
      <rosparam command="load" file="$(arg sensor)"/>
      <rosparam if="$(eval arg('detection_noise') != '')" command="load" file="$(arg detection_noise)"/>
      <rosparam command="load" file="$(arg config)"/>
      <param name="robot_id" value="$(arg id)"/>
      <param name="team_size" value="$(arg team_size)"/>
      <param if="$(eval arg('grid_width') != '')" name="grid/width" value="$(arg grid_width)"/>
      <param if="$(eval arg('grid_height') != '')" name="grid/height" value="$(arg grid_height)"/>
      <param if="$(eval arg('cell_size') != '')" name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <remap if="$(eval arg('team_topic') != '')" from="team_measurements" to="$(arg team_topic)"/>
      <param name="estimator/durable_log/path" value="$(arg durable_log)"/>
      <param if="$(eval arg('bridge') and arg('durable_log') != '')" name="estimator/durable_log/key_file"
             value="$(arg team_key)"/>
      <param if="$(eval arg('bridge') and arg('durable_log') != '')" name="estimator/durable_log/mission_file"
             value="$(arg mission_file)"/>
      <param if="$(eval arg('bridge') and arg('durable_log') != '')" name="estimator/durable_log/robot_key_file"
             value="$(arg robot_key_file)"/>
      <param if="$(eval arg('bridge') and arg('durable_log') != '')" name="estimator/durable_log/roster_file"
             value="$(arg roster_file)"/>
      <param name="estimator/final_belief" value="$(arg final_belief)"/>
    </node>

    <node pkg="unik_search" type="planner_node" name="planner" output="$(arg output)"
          required="$(arg required)">
      <rosparam command="load" file="$(arg sensor)"/>
      <rosparam if="$(eval arg('detection_noise') != '')" command="load" file="$(arg detection_noise)"/>
      <rosparam command="load" file="$(arg config)"/>
      <param name="robot_id" value="$(arg id)"/>
      <param name="team_size" value="$(arg team_size)"/>
      <param name="seed" value="$(arg seed)"/>
      <param if="$(eval arg('grid_width') != '')" name="grid/width" value="$(arg grid_width)"/>
      <param if="$(eval arg('grid_height') != '')" name="grid/height" value="$(arg grid_height)"/>
      <param if="$(eval arg('cell_size') != '')" name="grid/cell_size" type="double" value="$(arg cell_size)"/>
    </node>

    <!-- Best effort: a dead bridge never stops the robot; respawned, it restores
         what the durable log holds and teammates fill in the rest. -->
    <node if="$(arg bridge)" pkg="unik_search" type="lcm_bridge_node" name="lcm_bridge"
          output="$(arg output)" respawn="true" respawn_delay="0.5">
      <rosparam command="load" file="$(arg sensor)"/>
      <rosparam command="load" file="$(arg config)"/>
      <param name="robot_id" value="$(arg id)"/>
      <param name="team_size" value="$(arg team_size)"/>
      <param if="$(eval arg('grid_width') != '')" name="grid/width" value="$(arg grid_width)"/>
      <param if="$(eval arg('grid_height') != '')" name="grid/height" value="$(arg grid_height)"/>
      <param if="$(eval arg('cell_size') != '')" name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <param name="lcm_url" value="$(arg lcm_url)"/>
      <param name="team_key_file" value="$(arg team_key)"/>
      <param name="mission_file" value="$(arg mission_file)"/>
      <param name="robot_key_file" value="$(arg robot_key_file)"/>
      <param name="roster_file" value="$(arg roster_file)"/>
      <param name="bridge/durable_log" value="$(arg durable_log)"/>
      <param name="bridge/stats_file" value="$(arg bridge_stats)"/>
    </node>

    <node if="$(arg detector)" pkg="unik_search" type="detector_node" name="detector" output="$(arg output)"
          required="$(arg required)">
      <rosparam command="load" file="$(arg sensor)"/>
      <rosparam command="load" file="$(arg config)"/>
      <rosparam command="load" file="$(arg detector_config)"/>
      <param name="robot_id" value="$(arg id)"/>
      <param name="seed" value="$(arg seed)"/>
      <param if="$(eval arg('grid_width') != '')" name="grid/width" value="$(arg grid_width)"/>
      <param if="$(eval arg('grid_height') != '')" name="grid/height" value="$(arg grid_height)"/>
      <param if="$(eval arg('cell_size') != '')" name="grid/cell_size" type="double" value="$(arg cell_size)"/>
      <param if="$(eval arg('detector_input') != '')" name="detector/input_width"
             value="$(eval int(str(arg('detector_input')).split('x')[0]))"/>
      <param if="$(eval arg('detector_input') != '')" name="detector/input_height"
             value="$(eval int(str(arg('detector_input')).split('x')[1]))"/>
      <param if="$(eval arg('detector_tiles') != '')" name="detector/tiles/enabled" type="bool"
             value="$(arg detector_tiles)"/>
      <param if="$(eval arg('detector_ground_relief') != '')" name="detector/tiles/ground_relief" type="double"
             value="$(arg detector_ground_relief)"/>
      <param if="$(eval arg('detector_max_frame_age') != '')" name="detector/max_frame_age" type="double"
             value="$(arg detector_max_frame_age)"/>
      <param name="detector/mode" value="$(arg detector_mode)"/>
    </node>

    <node if="$(eval arg('team_topic') != '')" pkg="unik_search" type="team_relay_node" name="team_relay"
          output="$(arg output)" required="$(arg required)">
      <param name="publishers/team/topic" value="$(arg team_topic)"/>
    </node>
  </group>
</launch>
