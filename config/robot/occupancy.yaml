# The occupancy filter (per-cell probability of a target with the sensor's
# own likelihood, docs/occupancy.md) and its Thompson planner: the method of
# robot/default.yaml, named here so that runs and scripts can say which
# method they want whatever the default becomes.
inference:
  method: occupancy
  occupancy:
    prior_probability: 0.02
planner:
  algorithm: ts
  travel_penalty: 0.01
