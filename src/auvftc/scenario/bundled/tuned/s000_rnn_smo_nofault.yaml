# written by auvftc tune t000_rnn (spec fingerprint 092ea3ab21dea562)
name: s000_rnn_smo_nofault_tuned
description: 'Study 000 without the thruster fault (the paper''s fault-free comparison): RNN model-inversion SMC with the
  sliding-mode observer, ODIN figure-8 — gains tuned with an equal budget by `auvftc tune t000_rnn` (trial 1 of 1 × 8; median(rms_x
  + rms_y) = 0.000599413 on the tuning runs); the gains were tuned on s000_rnn_smo and copied here'
paper: '000'
vehicle: odin
initial:
  eta:
  - 0.05
  - 0.05
  - 0.0
  - 0.0
  - 0.0
  - 0.01
timing:
  duration: 100.0
  dt_control: 0.01
  substeps: 10
reference:
  type: figure_eight
controller:
  type: rnn_smc
  Lambda: 12.855033829883013
  k: 4.784124579946002
  lambda_W: 0.5
  lambda_alpha: 0.5
  lambda_beta: 0.5
  lambda_gamma: 0.5
  lambda_h: 2.153550610908893
  robust_reading: b
  omega_n: 3.0
  zeta: 0.8
  saturation_aware: true
  freeze_under_saturation: none
  h_leakage: 0.0
  h_bound: null
  observer_feed: full
feedback: observer
observer:
  type: smo
  initial_estimate: zero
sensors:
  suite:
  - kind: position
  - kind: attitude
environment:
  current:
    type: gauss_markov
    mu: 3.0
    w_mean: -1.5
    w_variance: 1.0
    beta: 0.7853981633974483
    noise: per_step
actuators:
  saturation: true
seed: 0
metrics:
  t_start: 20.0
  tol: 0.05
  tracking_error: reference_model
  estimation_tol: 0.05
  estimation_t_end: 20.0
  estimation_early: 5.0
tuned:
  spec: t000_rnn
  fingerprint: 092ea3ab21dea562
  method: faulty
  trial: 1
  trials: 8
  objective:
  - median(rms_x + rms_y)
  value:
  - 0.000599412815079113
  gains:
    controller.Lambda: 12.855033829883013
    controller.k: 4.784124579946002
    controller.lambda_h: 2.153550610908893
  tuning_overrides: {}
  applied_from: s000_rnn_smo
