name: c003_pulse
description: "Study 003: MIMO-ESO ISMC vs PD over random disturbance pulses and model mismatch (paired)"
base: s003_ismc
methods:
  ismc: {}
  pd:
    controller: {type: pd, kp: [30.45, 31.75, 33.525, 32.62, 33.87, 33.87], kd: [121.8, 127.0, 134.1, 65.24, 67.74, 67.74], compensate_restoring: false}
    observer: {type: backward_difference}
parameters:
  environment.disturbances[0].force[0]: uniform(0.0, 20.0)   # surge force of the 87 s pulse (N)
  environment.disturbances[0].force[1]: uniform(0.0, 20.0)   # sway force (N)
  environment.disturbances[0].duration: choice([0.2, 1.0, 3.0])
  vehicle.uncertainty.mass: uniform(0.0, 0.2)                # true M (and C) = (1 + δ) nominal
  vehicle.uncertainty.damping: uniform(0.0, 0.2)
runs: 40
seed: 2003
batch_size: 20
