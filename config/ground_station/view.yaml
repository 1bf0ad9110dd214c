# team_view_node (ground_station.launch): RViz markers of the team and the
# team belief's heat map. ground_station.launch loads the sensor file, the
# robots' config and then this file into the node's private namespace.
view:
  frame_id: map        # frame of the markers and the heat map
  max_path: 30         # actions drawn per robot (its latest; the whole history is a tangle)
  max_targets: 10      # likely targets (the belief's support) labelled with their probability
  period: 1.0          # [s] markers republished this often (the "not heard for" ages tick)
no_publisher_warning: 5.0  # [s] after start, warn about inputs without a publisher
subscribers:
  belief:                  {topic: belief, queue_size: 2}
  integrated_measurements: {topic: integrated_measurements, queue_size: 1000}
  team_status:             {topic: team_status, queue_size: 2}
publishers:
  team_markers: {topic: team_markers, queue_size: 2, latch: true}
  team_heatmap: {topic: team_heatmap, queue_size: 2, latch: true}
