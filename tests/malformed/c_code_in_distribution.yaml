# code instead of a distribution (never evaluated)
# expect: parameters.actuators.faults[0].magnitude
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
parameters:
  actuators.faults[0].magnitude: uniform(__import__('os').system('touch PAYLOAD_RAN'), 1)
runs: 4
seed: 1
batch_size: 2
