# written by auvftc tune t001_observers (spec fingerprint d1abd325762b6ba5)
name: s001_tsmo_tuned
description: 'Study 001 comparison design (eq. 50): the same RNN integral SMC with a terminal sliding-mode observer, ODIN
  figure-8, incipient 30 % fault on thruster 1 at 20 s — gains tuned with an equal budget by `auvftc tune t001_observers`
  (trial 4 of 3 × 8; median(est_vel_rms_early) = 2.47549, median(chattering) = 188.589 on the tuning runs)'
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
  type: terminal_smo
  T2: 1.0
  L1: 3.480024791337141
  L2: -0.222
  a: 0.5
  b: 2.06972829470721
  c: 0.06456905959283149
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
  method: TSMO
  trial: 4
  trials: 8
  objective:
  - median(est_vel_rms_early)
  - median(chattering)
  value:
  - 2.475491787740893
  - 188.58929761379477
  gains:
    observer.L1: 3.480024791337141
    observer.b: 2.06972829470721
    observer.c: 0.06456905959283149
  tuning_overrides:
    timing:
      duration: 10.0
    actuators:
      faults: []
