# The LU baseline (location uncertainty only: binarized observations, a
# constant detection variance) with TS-UnIK planning.
inference:
  method: lu
  lu:
    constant_variance: 0.005
planner:
  algorithm: ts
  travel_penalty: 0.01
