# uniform(-1e308, 1e308): the range overflows
# expect: parameters.actuators.faults[0].magnitude
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
parameters:
  actuators.faults[0].magnitude: uniform(-1e308, 1e308)
runs: 4
seed: 1
batch_size: 2
