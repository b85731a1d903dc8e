name: t002_faults
description: >-
  Study 002 with an equal budget: the adaptive-reaching-law NTSMC (proposed) and the exponential-reaching-law
  NTSMC (traditional) each get 12 trials of 3 gains on the same 8 paired runs of the c002_faults conditions
  (thruster 1 loss of effectiveness 10-75 % at 30/50/70 s, concurrent DVL freeze and gyro bias, random current);
  objective the median over runs of the summed MATE of the six DOFs (the study's Table 2 metric); no run may
  diverge. Full 100 s runs, as in the paper scenarios. Held out: 16 fresh runs.
campaign: c002_faults            # parameters and draw seed 2002
runs: 8
holdout: {runs: 16, seed: 92002}
methods:
  proposed:
    scenario: s002_proposed_faults
    also: [s002_proposed_nofault]        # the fault-free case gets the same tuned gains
    gains:
      controller.lambda_1: {low: 3.0, high: 60.0, log: true}   # sliding-surface gain (default 15)
      controller.k1: {low: 1.0, high: 40.0, log: true}         # reaching-law gains (defaults 8, 0.8)
      controller.k2: {low: 0.05, high: 0.99, log: true}       # must lie in (0, 1)
  traditional:
    scenario: s002_traditional_faults
    also: [s002_traditional_nofault]
    gains:
      controller.lambda_1: {low: 3.0, high: 60.0, log: true}
      controller.q_exp: {low: 1.0, high: 40.0, log: true}      # exponential reaching law (8, 0.8)
      controller.k_exp: {low: 0.1, high: 5.0, log: true}
objectives:
  - {metric: [mate_x, mate_y, mate_z, mate_phi, mate_theta, mate_psi], stat: median}
max_divergence: 0.0
trials: 12
startup_trials: 4
seed: 2
