# a batch whose logs would need far more memory than allowed
# expect: batch_size
name: corpus_campaign
base: support/base_long.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.5)
runs: 100000
seed: 1
batch_size: 100000
