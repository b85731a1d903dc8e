# A valid scenario of 600 s at 1 ms: fine alone, far too big in batches of 100000 (c_batch_memory.yaml).
name: corpus_base
vehicle: vehicle_ok.yaml
initial: {eta: [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]}
timing: {duration: 600.0, dt_control: 0.001}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 40.0, kd: 120.0}
actuators:
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.2, onset: 0.5}
