name: s003_pd
description: "Study 003, Table II analogue: conventional PD (reconstructed) on the pool robot, 0.2 s pulse at 87 s"
paper: "003"
# docs/methods/eso-ismc.md Reconstructions as labelled there:
# nominal model (R4-R6), true plant 1.1 x nominal on M, C, D (R8), pulse [10, 10, 0, 0, 0, 0] N
# (R7), experiment-like noise sigma = 2 mm / 0.4 deg (R9), PD structure and gains (R15, R16:
# pole placement on M*, no model compensation, velocity by backward difference of the pose).
vehicle:
  name: pool_robot_60kg
  uncertainty: {type: scaled, mass: 0.1, damping: 0.1}
initial:
  eta: [1.2, 1.6, 0.5, 0.0, 0.0, 0.0]
timing: {duration: 130.0, dt_control: 0.1, substeps: 10}
reference:
  # x_r = 0.6 sin(t/20) + 1.2, y_r = 0.4 cos(t/20) + 1.2, z_r = 0.0025 t + 0.5, angles zero
  type: sinusoid
  offset: [1.2, 1.2, 0.5, 0.0, 0.0, 0.0]
  amplitude: [0.6, 0.4, 0.0, 0.0, 0.0, 0.0]
  omega: [0.05, 0.05, 0.0, 0.0, 0.0, 0.0]
  phase: [0.0, 1.5707963267948966, 0.0, 0.0, 0.0, 0.0]
  rate: [0.0, 0.0, 0.0025, 0.0, 0.0, 0.0]
controller:
  type: pd
  kp: [30.45, 31.75, 33.525, 32.62, 33.87, 33.87]
  kd: [121.8, 127.0, 134.1, 65.24, 67.74, 67.74]
  compensate_restoring: false
feedback: observer
observer: {type: backward_difference}
sensors:
  suite:
    - {kind: position, white_sigma: 0.002}
    - {kind: attitude, white_sigma: 0.00698}
environment:
  disturbances:
    - {type: pulse, force: [10.0, 10.0, 0.0, 0.0, 0.0, 0.0], start: 87.0, duration: 0.2}
seed: 3
metrics:
  t_start: 0.0
  tol: 0.05
  mean: samples    # Table II: RMS = sqrt(1/N sum e(i)^2), the mean over the N samples, per channel
