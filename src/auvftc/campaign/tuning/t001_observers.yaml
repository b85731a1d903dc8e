name: t001_observers
description: >-
  Study 001 with an equal budget: the adaptive sliding-mode observer, the terminal SMO and the high-gain observer
  (same RNN integral SMC) each get 8 trials of 3 observer gains on 4 paired runs, two objectives (NSGA-II): the
  median RMS of the velocity-estimation error over the first 5 s and the median control chattering. SHORTENED for
  the budget: the paper's runs are 100 s at 1 ms (about a minute each); the tuning runs last 10 s and have no
  thruster fault (the fault starts at 20 s; both objectives concern the start-up), the runs differ by their
  current and noise seeds. The tuned files are the full 100 s paper scenarios with the tuned gains. Held out:
  8 fresh runs.
parameters:
  environment.current.w_mean: normal(-1.5, 0.3)
runs: 4
draw_seed: 2001
holdout: {runs: 8, seed: 92001}
methods:
  ASMO:
    scenario: s001_asmo
    overrides: {timing: {duration: 10.0}, actuators: {faults: []}}
    gains:
      observer.L1: {low: 0.5, high: 10.0, log: true}          # (2.5)
      observer.rho2: {low: 5.0, high: 200.0, log: true}       # (50)
      observer.kappa_alpha: {low: 2.0, high: 100.0, log: true}  # (20.5)
  TSMO:
    scenario: s001_tsmo
    overrides: {timing: {duration: 10.0}, actuators: {faults: []}}
    gains:
      observer.L1: {low: 0.5, high: 10.0, log: true}          # (2.5)
      observer.b: {low: 0.5, high: 10.0, log: true}           # (2.5)
      observer.c: {low: 0.01, high: 1.0, log: true}           # (0.1)
  HGO:
    scenario: s001_hgo
    overrides: {timing: {duration: 10.0}, actuators: {faults: []}}
    gains:
      observer.eps_h: {low: 0.01, high: 0.5, log: true}       # (0.05)
      observer.L1: {low: 0.2, high: 5.0, log: true, scale: true}
      observer.L2: {low: 0.2, high: 5.0, log: true, scale: true}
objectives:
  - {metric: est_vel_rms_early, stat: median}
  - {metric: chattering, stat: median}
max_divergence: 0.0
trials: 8
startup_trials: 4
seed: 1
