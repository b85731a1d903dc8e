# a key given twice (both lines must be named)
# expect: timing
name: corpus_base
vehicle: support/vehicle_ok.yaml
initial: {eta: [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]}
timing: {duration: 1.0, dt_control: 0.1}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 40.0, kd: 120.0}
actuators:
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.2, onset: 0.5}
timing: {duration: 2.0, dt_control: 0.1}
