name: c002_faults
description: "Study 002's two controllers over random thruster-fault sizes and onsets and current statistics (paired)"
base: s002_proposed_faults
methods:
  proposed: {}
  traditional: {controller: {reaching: exponential}}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.75)     # loss of effectiveness of thruster 1
  actuators.faults[0].onset: choice([30.0, 50.0, 70.0])
  environment.current.w_mean: normal(-0.8, 0.2)         # mean of the Gauss–Markov driving noise
runs: 100
seed: 2002
batch_size: 50
