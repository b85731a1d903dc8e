# a method naming a scenario file that does not exist
# expect: methods.other
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  other: support/nothing_here.yaml
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.5)
runs: 4
seed: 1
batch_size: 2
