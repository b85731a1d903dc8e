name: super_twisting_bluerov2
description: The example super-twisting plug-in on the BlueROV2 Heavy helix of pd_bluerov2_helix (shortened), with a current and a thruster fault
vehicle: bluerov2_heavy
initial:
  eta: [2.5, 0.0, 0.0, 0.0, 0.0, 1.5]
timing:
  duration: 30.0
  dt_control: 0.01
reference:
  type: sinusoid
  amplitude: [2.0, 2.0, 0.0, 0.0, 0.0, 0.0]
  omega: [0.1, 0.1, 0.0, 0.0, 0.0, 0.0]
  phase: [1.5707963267948966, 0.0, 0.0, 0.0, 0.0, 0.0]
  offset: [0.0, 0.0, 0.0, 0.0, 0.0, 1.5707963267948966]
  rate: [0.0, 0.0, 0.02, 0.0, 0.0, 0.1]
controller:
  type: super_twisting
  lam: [1.0, 1.0, 1.0, 2.0, 2.0, 2.0]
  k1: 5.0
  k2: 1.0
environment:
  current: {type: constant, speed: 0.2, beta: 0.5}
actuators:
  saturation: true
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.5, onset: 15.0}
metrics:
  t_start: 10.0
