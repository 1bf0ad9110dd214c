# UnIK inference (the paper's Kalman filter over the grid) and TS-UnIK
# planning. Only what differs from the defaults of robot/default.yaml (whose
# unik: group holds UnIK's parameters).
inference:
  method: unik
planner:
  algorithm: ts
  travel_penalty: 0.01
