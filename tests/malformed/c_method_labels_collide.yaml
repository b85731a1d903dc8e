# two method labels that would write the same time-series file
# expect: methods.a_b
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  "a b": {controller: {kp: 120.0}}
  a_b: {controller: {kp: 130.0}}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.5)
runs: 4
seed: 1
batch_size: 2
