# written by auvftc tune t002_faults (spec fingerprint 8a816f82dc1e9c4b)
name: s002_proposed_nofault_tuned
description: seed 002's adaptive-reaching-law NTSMC (proposed method) under the conditions of study 002 (RexROV as ROPOS stand-in)
  without sensor or thruster faults — gains tuned with an equal budget by `auvftc tune t002_faults` (trial 0 of 2 × 12; median(mate_x
  + mate_y + mate_z + mate_phi + mate_theta + mate_psi) = 0.0776274 on the tuning runs); the gains were tuned on s002_proposed_faults
  and copied here
paper: '002'
vehicle:
  name: rexrov_ropos
  uncertainty:
    type: lumped
    fraction: 0.3
initial:
  eta:
  - 0.4
  - 0.5
  - 0.4
  - 0.17453292519943295
  - 0.3490658503988659
  - 0.3490658503988659
  eta_dot:
  - 0.02
  - 0.02
  - 0.02
  - 0.01
  - 0.01
  - 0.01
timing:
  duration: 100.0
  dt_control: 0.01
  substeps: 1
reference:
  type: sinusoid
  offset:
  - 0.0
  - 0.4
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  amplitude:
  - 0.0
  - 0.4
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  omega:
  - 0.0
  - 0.2
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  rate:
  - 0.4
  - 0.0
  - 0.1
  - 0.0
  - 0.0
  - 0.0
controller:
  type: ntsmc
  switching: tanh
  reaching: adaptive
  lambda_1: 15.0
  k1: 8.0
  k2: 0.8
feedback: measured
environment:
  current:
    type: gauss_markov
    mu: 3.0
    w_mean: -0.8
    w_variance: 0.5
    alpha: 0.7853981633974483
    beta: 0.5235987755982988
sensors:
  suite:
  - kind: position
  - kind: attitude
  - kind: dvl
    white_variance: 0.01
    random_walk: 0.5
    random_walk_unit: m_per_s_per_sqrt_hour
  - kind: gyro
    white_variance: 0.01
    random_walk: 0.1
    random_walk_unit: deg_per_sqrt_hour
  filter:
    type: wavelet
    wavelet: db4
    level: 3
    threshold: soft
    window: 64
actuators:
  saturation: true
seed: 2
metrics:
  t_start: 0.0
  tol: 0.01
  smoothing_window: 1.0
tuned:
  spec: t002_faults
  fingerprint: 8a816f82dc1e9c4b
  method: proposed
  trial: 0
  trials: 12
  objective:
  - median(mate_x + mate_y + mate_z + mate_phi + mate_theta + mate_psi)
  value:
  - 0.07762743134409056
  gains:
    controller.lambda_1: 15.0
    controller.k1: 8.0
    controller.k2: 0.8
  tuning_overrides: {}
  applied_from: s002_proposed_faults
