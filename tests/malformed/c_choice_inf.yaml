# choice with an infinite value
# expect: parameters.actuators.faults[0].magnitude
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
parameters:
  actuators.faults[0].magnitude: choice([0.1, 1e999])
runs: 4
seed: 1
batch_size: 2
