name: c001_observers
description: "Study 001's three observer designs (same controller gains) over random fault sizes and onsets (paired)"
base: s001_asmo
methods:
  ASMO: s001_asmo
  TSMO: s001_tsmo
  HGO: s001_hgo
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.6)
  actuators.faults[0].onset: uniform(10.0, 40.0)
runs: 20
seed: 2001
batch_size: 10
