name: t003_pulse
description: >-
  Study 003 with an equal budget: the MIMO-ESO integral SMC and the PD baseline each get 12 trials of their gains
  on the same 8 paired runs of the c003_pulse conditions (random disturbance pulse at 87 s, 0-20 N surge and sway,
  0.2/1/3 s; model mismatch 0-20 % on mass and damping); objective the median over runs of the summed position RMS
  (x + y + z, the study's Table II metric); no run may diverge. Full 130 s runs, as in the paper scenarios.
  Held out: 16 fresh runs.
campaign: c003_pulse             # parameters and draw seed 2003
runs: 8
holdout: {runs: 16, seed: 92003}
methods:
  ismc:
    scenario: s003_ismc
    gains:
      controller.K_d: {low: 0.02, high: 1.0, log: true}   # surface derivative gain (default 0.1)
      controller.K_s: {low: 0.05, high: 3.0, log: true}   # reaching-law gain (0.3)
      observer.w0: {low: 0.5, high: 6.0, log: true}       # ESO bandwidth (1.5)
  pd:
    scenario: s003_pd
    gains:
      controller.kp: {low: 0.2, high: 5.0, log: true, scale: true}   # factor on the six proportional gains
      controller.kd: {low: 0.2, high: 5.0, log: true, scale: true}   # factor on the six derivative gains
objectives:
  - {metric: [rms_x, rms_y, rms_z], stat: median}
max_divergence: 0.0
trials: 12
startup_trials: 4
seed: 3
