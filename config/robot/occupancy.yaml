# The occupancy filter (per-cell probability of a target with the sensor's
# own likelihood, docs/occupancy.md) and its Thompson planner. Only what
# differs from the defaults of robot/default.yaml. It needs 3-6x fewer
# measurements than UnIK under the calibrated camera model in simulation,
# but with the real detector in the loop it can rule out a true target
# (docs/results.md, the robots' default method): not the default yet.
inference:
  method: occupancy
  occupancy:
    prior_probability: 0.02
planner:
  algorithm: ts
  travel_penalty: 0.01
