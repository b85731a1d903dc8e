# an infinite grid value
# expect: grid
name: corpus_campaign
base: support/base.yaml
methods:
  soft: {}
  stiff: {controller: {kp: 120.0}}
grid:
  controller.kp: [10.0, .inf]
runs: 4
seed: 1
batch_size: 2
