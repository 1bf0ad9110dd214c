# The NATS baseline: NATS inference (detection uncertainty only) and NATS-TS
# planning. Only what differs from the defaults of robot/default.yaml.
inference:
  method: nats
  nats:
    a: 0.1
    b: 1.0
    em_iterations: 30
    initial_gamma: 1.0e+8
planner:
  algorithm: ts
  travel_penalty: 0.01
