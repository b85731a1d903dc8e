name: t000_rnn
description: >-
  Study 000: the RNN model-inversion SMC with its sliding-mode observer, 8 trials of 3 controller gains on 4 paired
  runs of the c000_fault_size conditions (incipient loss of effectiveness of thruster 1, random size, time constant
  and onset); objective the median over runs of the summed x and y RMS after t = 20 s. SHORTENED for the budget:
  the tuning runs last 50 s (paper scenario: 100 s) and the fault onsets are drawn in 10-30 s; the tuned file is
  the full 100 s paper scenario with the tuned gains. One method only: no ranking to compare, the held-out check
  shows the gain of tuning. Held out: 8 fresh runs.
campaign: c000_fault_size        # parameters and draw seed 2000
parameters:
  actuators.faults[0].onset: uniform(10.0, 30.0)
runs: 4
holdout: {runs: 8, seed: 92000}
methods:
  faulty:
    scenario: s000_rnn_smo
    also: [s000_rnn_smo_nofault]         # the fault-free case gets the same tuned gains
    overrides: {timing: {duration: 50.0}}
    gains:
      controller.Lambda: {low: 1.0, high: 20.0, log: true}    # sliding-surface gain (5)
      controller.k: {low: 1.0, high: 20.0, log: true}         # reaching gain (5)
      controller.lambda_h: {low: 0.5, high: 50.0, log: true}  # robust-term adaptation rate (5)
objectives:
  - {metric: [rms_x, rms_y], stat: median}
max_divergence: 0.0
trials: 8
startup_trials: 3
seed: 0
