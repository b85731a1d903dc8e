# written by auvftc tune t003_pulse (spec fingerprint 0d0415cbcf50c7e2)
name: s003_ismc_tuned
description: 'Study 003, Table II analogue: adaptive MIMO-ESO + integral SMC (Table I gains) on the pool robot, 0.2 s pulse
  at 87 s — gains tuned with an equal budget by `auvftc tune t003_pulse` (trial 5 of 2 × 12; median(rms_x + rms_y + rms_z)
  = 0.00928635 on the tuning runs)'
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
  type: eso_ismc
  K_d: 0.0314658410709745
  K_s: 0.05907216280579161
feedback: observer
observer:
  type: mimo_eso
  w0: 4.070246087434693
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
  method: ismc
  trial: 5
  trials: 12
  objective:
  - median(rms_x + rms_y + rms_z)
  value:
  - 0.009286352712836026
  gains:
    controller.K_d: 0.0314658410709745
    controller.K_s: 0.05907216280579161
    observer.w0: 4.070246087434693
  tuning_overrides: {}
