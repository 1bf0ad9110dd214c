<launch>
  <!-- One simulated robot on its own ROS master that shares with its team over
       LCM: a world stub that simulates only this robot (same seed: the same
       ground truth as every teammate's; its own sensor stream) and
       robot.launch with lcm_bridge_node. scripts/field_test starts one per
       network namespace; on two machines of one LAN:
         roslaunch unik_search field_robot.launch id:=0 team_size:=2 team_key:=team.key mission:=mission
         roslaunch unik_search field_robot.launch id:=1 team_size:=2 team_key:=team.key mission:=mission -->
  <arg name="id" doc="0-based robot id"/>
  <arg name="team_size" doc="number of robots in the team"/>
  <arg name="team_key" doc="team key file (chmod 600), the same on every robot"/>
  <arg name="mission" default="" doc="mission file, the same on every robot ('' : 'mission' next to team_key)"/>
  <arg name="robot_key" default="" doc="this robot's own key ('' : 'robot_ID.key' next to team_key)"/>
  <arg name="roster" default="" doc="the mission's roster, the same on every robot ('' : 'roster' next to team_key)"/>
  <arg name="seed" default="1" doc="ground truth, start cells and planning streams"/>
  <arg name="grid" default="10x10" doc="WxH cells"/>
  <arg name="cell_size" default="15.0" doc="[m] side of a cell"/>
  <arg name="targets" default="3" doc="targets on the grid (unknown to the robots)"/>
  <arg name="measurements" default="40" doc="this robot's own measurement budget (0: unlimited)"/>
  <arg name="rate" default="8.0" doc="[1/s] own measurements per wall second (1 s of sensing each)"/>
  <arg name="start_delay" default="0.0" doc="[s] wall time before the world's first event"/>
  <arg name="lcm_url" default="udpm://239.255.76.67:7667?ttl=1"/>
  <arg name="durable_log" default="" doc="the estimator's durable log ('' : robot.launch's default)"/>
  <arg name="final_belief" default=""/>
  <arg name="bridge_stats" default=""/>
  <arg name="config" default="$(find unik_search)/config/robot/default.yaml"/>
  <arg name="sensor" default="$(find unik_search)/config/sensor/paper.yaml"/>
  <arg name="stop_at_declaration" default="false"
       doc="executive: hold once the robot's belief declares the search complete (the field test spends its budget)"/>
  <arg name="executive" default="false"
       doc="the real-robot path: executive_node + sim_base_node (move_base, tf, sensing on request) instead of
            the world stub; `measurements` is the executive's budget, `rate` is unused"/>
  <arg name="blocked" default="" doc="executive: comma-separated cells the sim base cannot reach"/>
  <arg name="abort_probability" default="0.0" doc="executive: each goal aborted on the way with this probability"/>
  <arg name="time_scale" default="20.0" doc="executive: simulated s per wall s of the sim base"/>
  <arg name="speed" default="2.0" doc="executive: [m/s] simulated base speed"/>
  <arg name="output" default="log"/>

  <arg name="grid_width" value="$(eval int(str(grid).split('x')[0]))"/>
  <arg name="grid_height" value="$(eval int(str(grid).split('x')[1]))"/>

  <node unless="$(arg executive)" pkg="unik_search" type="world_node" name="world" output="$(arg output)"
        required="true">
    <rosparam command="load" file="$(arg sensor)"/>
    <rosparam command="load" file="$(find unik_search)/config/world/sim.yaml"/>
    <param name="agents" value="$(arg team_size)"/>
    <param name="world/robot_id" value="$(arg id)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="grid/width" value="$(arg grid_width)"/>
    <param name="grid/height" value="$(arg grid_height)"/>
    <param name="grid/cell_size" type="double" value="$(arg cell_size)"/>
    <param name="world/targets" value="$(arg targets)"/>
    <param name="world/max_measurements" value="$(arg measurements)"/>
    <!-- Travel takes no time, sensing 1 s of simulated time: `rate` per wall second. -->
    <param name="world/speed" type="double" value="1.0e+6"/>
    <param name="world/sensing_duration" type="double" value="1.0"/>
    <param name="world/time_scale" type="double" value="$(arg rate)"/>
    <param name="world/start_delay" type="double" value="$(arg start_delay)"/>
    <!-- Lockstep waits only for this robot's own belief (no observer here). -->
    <rosparam param="world/extra_belief_topics">[]</rosparam>
  </node>

  <include if="$(arg executive)" file="$(find unik_search)/launch/include/executive.launch">
    <arg name="id" value="$(arg id)"/>
    <arg name="team_size" value="$(arg team_size)"/>
    <arg name="grid_width" value="$(arg grid_width)"/>
    <arg name="grid_height" value="$(arg grid_height)"/>
    <arg name="cell_size" value="$(arg cell_size)"/>
    <arg name="base_frame" value="robot_$(arg id)/base_link"/>
    <arg name="expected_speed" value="$(eval float(arg('speed')) * float(arg('time_scale')))"/>
    <arg name="settle_time" value="0.05"/>
    <arg name="max_measurements" value="$(arg measurements)"/>
    <arg name="stop_at_declaration" value="$(arg stop_at_declaration)"/>
    <arg name="sim_base" value="true"/>
    <arg name="sensor" value="$(arg sensor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="targets" value="$(arg targets)"/>
    <arg name="time_scale" value="$(arg time_scale)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="blocked" value="$(arg blocked)"/>
    <arg name="abort_probability" value="$(arg abort_probability)"/>
    <arg name="publish_ground_truth" value="true"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <include file="$(find unik_search)/launch/robot.launch">
    <arg name="id" value="$(arg id)"/>
    <arg name="team_size" value="$(arg team_size)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="sensor" value="$(arg sensor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="grid_width" value="$(arg grid_width)"/>
    <arg name="grid_height" value="$(arg grid_height)"/>
    <arg name="cell_size" value="$(arg cell_size)"/>
    <arg name="bridge" value="true"/>
    <arg name="lcm_url" value="$(arg lcm_url)"/>
    <arg name="team_key" value="$(arg team_key)"/>
    <arg name="mission" value="$(arg mission)"/>
    <arg name="robot_key" value="$(arg robot_key)"/>
    <arg name="roster" value="$(arg roster)"/>
    <arg if="$(eval arg('durable_log') != '')" name="durable_log" value="$(arg durable_log)"/>
    <arg name="final_belief" value="$(arg final_belief)"/>
    <arg name="bridge_stats" value="$(arg bridge_stats)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
