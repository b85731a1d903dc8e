# written by auvftc tune t001_observers (spec fingerprint d1abd325762b6ba5)
name: s001_hgo_tuned
description: 'Study 001 comparison design (eqs. 48-49): the same RNN integral SMC with a high-gain observer and the known-bound
  robust term K sat(s), ODIN figure-8, incipient 30 % fault on thruster 1 at 20 s — gains tuned with an equal budget by `auvftc
  tune t001_observers` (trial 3 of 3 × 8; median(est_vel_rms_early) = 0.0408666, median(chattering) = 70.6063 on the tuning
  runs)'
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
  robust: known_bound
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
  type: high_gain
  L1:
  - 2.3355898284087924
  - 2.3355898284087924
  - 11.677949142043962
  L2:
  - 2.036513426561741
  - 2.036513426561741
  - 10.182567132808703
  eps_h: 0.012426228723220144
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
  method: HGO
  trial: 3
  trials: 8
  objective:
  - median(est_vel_rms_early)
  - median(chattering)
  value:
  - 0.040866599998845565
  - 70.60629821915836
  gains:
    observer.eps_h: 0.012426228723220144
    observer.L1:
    - 2.3355898284087924
    - 2.3355898284087924
    - 11.677949142043962
    observer.L2:
    - 2.036513426561741
    - 2.036513426561741
    - 10.182567132808703
  tuning_overrides:
    timing:
      duration: 10.0
    actuators:
      faults: []
