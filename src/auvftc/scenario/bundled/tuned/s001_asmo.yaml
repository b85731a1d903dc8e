# written by auvftc tune t001_observers (spec fingerprint d1abd325762b6ba5)
name: s001_asmo_tuned
description: 'Study 001: RNN integral SMC with the adaptive sliding-mode observer (pose only), ODIN figure-8, incipient 30
  % fault on thruster 1 at 20 s — gains tuned with an equal budget by `auvftc tune t001_observers` (trial 2 of 3 × 8; median(est_vel_rms_early)
  = 0.0159835, median(chattering) = 70.5792 on the tuning runs)'
paper: '001'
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
  dt_control: 0.001
  substeps: 1
reference:
  type: figure_eight
controller:
  type: rnn_ismc
  Lambda: 5.0
  k: 5.0
  reaching_exponent: 0.7142857142857143
  Gamma_W: 0.5
  Gamma_alpha: 0.5
  Gamma_beta: 0.5
  Gamma_gamma: 0.5
  Gamma_h: 150.0
  h_exponent: 2.4
  phi: 0.01
  robust: adaptive
  K:
  - 6.0
  - 3.0
  - 7.5
  omega_n: 3.0
  zeta: 0.8
  saturation_aware: false
  freeze_under_saturation: all
  observer_feed: network
feedback: observer
observer:
  type: asmo
  L1: 6.652849574258347
  rho2: 187.30630815036997
  kappa_alpha: 2.881344012103517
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
  faults:
  - type: loss_of_effectiveness
    thrusters:
    - 0
    magnitude: 0.3
    onset: 20.0
    profile: incipient
    time_constant: 4.0
seed: 1
metrics:
  t_start: 5.0
  tol: 0.05
  estimation_tol: 0.05
  estimation_early: 5.0
tuned:
  spec: t001_observers
  fingerprint: d1abd325762b6ba5
  method: ASMO
  trial: 2
  trials: 8
  objective:
  - median(est_vel_rms_early)
  - median(chattering)
  value:
  - 0.0159834875799947
  - 70.57917895033418
  gains:
    observer.L1: 6.652849574258347
    observer.rho2: 187.30630815036997
    observer.kappa_alpha: 2.881344012103517
  tuning_overrides:
    timing:
      duration: 10.0
    actuators:
      faults: []
