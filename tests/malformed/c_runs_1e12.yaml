# a trillion runs
# expect: runs
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.5)
runs: 1000000000000
seed: 1
batch_size: 2
