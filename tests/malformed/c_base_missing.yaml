# a base scenario file that does not exist (relative to this file)
# expect: base
name: corpus_campaign
base: support/no_such_base.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.5)
runs: 4
seed: 1
batch_size: 2
