name: c000_fault_size
description: "Study 000's RNN-SMC with its sliding-mode observer over random incipient-fault sizes, time constants and onsets"
base: s000_rnn_smo
methods:
  faulty: {}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.9)
  actuators.faults[0].time_constant: uniform(1.0, 10.0)
  actuators.faults[0].onset: uniform(10.0, 40.0)
runs: 40
seed: 2000
batch_size: 20
