# written by auvftc tune t003_pulse (spec fingerprint 0d0415cbcf50c7e2)
name: s003_pd_tuned
description: 'Study 003, Table II analogue: conventional PD (reconstructed) on the pool robot, 0.2 s pulse at 87 s — gains
  tuned with an equal budget by `auvftc tune t003_pulse` (trial 7 of 2 × 12; median(rms_x + rms_y + rms_z) = 0.029144 on the
  tuning runs)'
paper: '003'
vehicle:
  name: pool_robot_60kg
  uncertainty:
    type: scaled
    mass: 0.1
    damping: 0.1
initial:
  eta:
  - 1.2
  - 1.6
  - 0.5
  - 0.0
  - 0.0
  - 0.0
timing:
  duration: 130.0
  dt_control: 0.1
  substeps: 10
reference:
  type: sinusoid
  offset:
  - 1.2
  - 1.2
  - 0.5
  - 0.0
  - 0.0
  - 0.0
  amplitude:
  - 0.6
  - 0.4
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  omega:
  - 0.05
  - 0.05
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  phase:
  - 0.0
  - 1.5707963267948966
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  rate:
  - 0.0
  - 0.0
  - 0.0025
  - 0.0
  - 0.0
  - 0.0
controller:
  type: pd
  kp:
  - 141.50189299144483
  - 147.54302471193347
  - 155.7914930226006
  - 151.58593594026044
  - 157.39471644073026
  - 157.39471644073026
  kd:
  - 95.85710895107805
  - 99.94953067969551
  - 105.53726034761549
  - 51.34415261057744
  - 53.311663057028134
  - 53.311663057028134
  compensate_restoring: false
feedback: observer
observer:
  type: backward_difference
sensors:
  suite:
  - kind: position
    white_sigma: 0.002
  - kind: attitude
    white_sigma: 0.00698
environment:
  disturbances:
  - type: pulse
    force:
    - 10.0
    - 10.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    start: 87.0
    duration: 0.2
seed: 3
metrics:
  t_start: 0.0
  tol: 0.05
  mean: samples
tuned:
  spec: t003_pulse
  fingerprint: 0d0415cbcf50c7e2
  method: pd
  trial: 7
  trials: 12
  objective:
  - median(rms_x + rms_y + rms_z)
  value:
  - 0.029144002610670836
  gains:
    controller.kp:
    - 141.50189299144483
    - 147.54302471193347
    - 155.7914930226006
    - 151.58593594026044
    - 157.39471644073026
    - 157.39471644073026
    controller.kd:
    - 95.85710895107805
    - 99.94953067969551
    - 105.53726034761549
    - 51.34415261057744
    - 53.311663057028134
    - 53.311663057028134
  tuning_overrides: {}
