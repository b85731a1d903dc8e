name: super_twisting_vs_pid
description: The example super-twisting plug-in against the PID baseline over random thruster faults and currents (paired)
base: super_twisting_bluerov2.yaml
methods:
  super_twisting: {}
  pid:
    controller: {type: pd, kp: [100.0, 100.0, 100.0, 4.0, 4.0, 4.0], kd: [60.0, 60.0, 60.0, 2.0, 2.0, 2.0], ki: [40.0, 40.0, 40.0, 1.0, 1.0, 1.0]}
parameters:
  actuators.faults[0].magnitude: uniform(0.2, 0.8)   # loss of effectiveness of thruster 0
  actuators.faults[0].onset: uniform(12.0, 20.0)     # s
  environment.current.speed: uniform(0.0, 0.4)       # m/s
runs: 8
seed: 7
batch_size: 8
