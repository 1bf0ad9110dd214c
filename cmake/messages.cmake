# ROS message definitions (msg/, srv/). Must run before catkin_package().
add_message_files(
  DIRECTORY msg
  FILES
    Belief.msg
    GridGeometry.msg
    GroundTruth.msg
    IntegratedMeasurement.msg
    Measurement.msg
    MeasureReply.msg
    MeasureRequest.msg
    MissionState.msg
    OperatorCommand.msg
    PeerStatus.msg
    RobotState.msg
    SensingAction.msg
    TeamStatus.msg)
add_service_files(
  DIRECTORY srv
  FILES
    GetIntegrated.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)
