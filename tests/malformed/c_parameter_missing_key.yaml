# a randomised key that is not in the scenario
# expect: parameters.actuators.faults[3].magnitude
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
parameters:
  actuators.faults[3].magnitude: uniform(0.1, 0.5)
runs: 4
seed: 1
batch_size: 2
