# The occupancy filter (per-cell probability of a target with the sensor's
# own likelihood, docs/occupancy.md) and its Thompson planner. Only what
# differs from the defaults of robot/default.yaml. It needs 6-9x fewer
# measurements than UnIK under the calibrated camera model in simulation,
# and with readings below the detector's threshold censored it recovers
# every camera-demo seed with YOLO in the loop; it is not the default because
# its posterior depends on the order measurements arrive in, so teammates
# holding the same measurements can hold different beliefs (docs/results.md,
# the robots' default method).
inference:
  method: occupancy
  occupancy:
    prior_probability: 0.02
planner:
  algorithm: ts
  travel_penalty: 0.01
