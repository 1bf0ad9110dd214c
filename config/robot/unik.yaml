# The paper's UnIK inference and TS-UnIK planner (docs/model.md). Only what
# differs from robot/default.yaml (the occupancy filter, which needs 6-9x
# fewer measurements under the calibrated camera model: docs/results.md).
inference:
  method: unik
planner:
  algorithm: ts
  travel_penalty: 0.01
