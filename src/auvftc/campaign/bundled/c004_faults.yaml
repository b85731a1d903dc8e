name: c004_faults
description: "Study 004's controller and its CWA/CWO ablations over random fault onsets and effectiveness (paired)"
base: s004_ftftarsmc
methods:
  FTFTARSMC: s004_ftftarsmc
  CWA: s004_cwa
  CWO: s004_cwo
parameters:
  actuators.faults[0].onset: uniform(5.0, 60.0)
  actuators.faults[0].effectiveness[1]: uniform(0.5, 0.9)   # sway effectiveness e_22
  actuators.faults[0].offset[3]: uniform(0.0, 40.0)         # additive roll fault (N m)
runs: 10
seed: 2004
batch_size: 5
