# normal(0, 1e307): draws can overflow
# expect: parameters.actuators.faults[0].magnitude
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
parameters:
  actuators.faults[0].magnitude: normal(0, 1e307)
runs: 4
seed: 1
batch_size: 2
