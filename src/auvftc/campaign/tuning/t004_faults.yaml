name: t004_faults
description: >-
  Study 004 with an equal budget: FTFTARSMC and its CWA (no ADS) and CWO (no observer) ablations each get 8 trials
  of 3 controller gains on 4 paired runs of the c004_faults conditions (random fault onset, sway effectiveness,
  additive roll fault); objective the median over runs of the summed x, y, z ITAE. SHORTENED for the budget: the
  paper's runs are 200 s at 1 ms (about a minute each); the tuning runs last 30 s with fault onsets drawn in
  5-25 s. The tuned files are the full 200 s paper scenarios with the tuned gains. Held out: 8 fresh runs.
campaign: c004_faults            # parameters and draw seed 2004
parameters:
  actuators.faults[0].onset: uniform(5.0, 25.0)
runs: 4
holdout: {runs: 8, seed: 92004}
methods:
  FTFTARSMC:
    scenario: s004_ftftarsmc
    overrides: {timing: {duration: 30.0}}
    gains: &gains
      controller.lambda_1: {low: 1.05, high: 3.0}             # fast reaching exponent (1.4)
      controller.lambda_2: {low: 0.3, high: 0.95}             # slow reaching exponent (1/1.4)
      controller.k_A: {low: 0.02, high: 0.5, log: true}       # adaptive robust term rate (0.1)
  CWA:
    scenario: s004_cwa
    overrides: {timing: {duration: 30.0}}
    gains: *gains
  CWO:
    scenario: s004_cwo
    overrides: {timing: {duration: 30.0}}
    gains: *gains
objectives:
  - {metric: [itae_x, itae_y, itae_z], stat: median}
max_divergence: 0.0
trials: 8
startup_trials: 3
seed: 4
