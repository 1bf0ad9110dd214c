# A measurement as one estimator integrated it. `index` is its 0-based
# position in that estimator's integration order: a replica (planner_node)
# that integrates the stream in index order holds exactly the estimator's
# belief. A gap is filled through the estimator's integrated_log service.
uint64 estimator_epoch   # changes when the estimator restarts (replicas then rebuild)
uint32 index
Measurement measurement
