name: pd_004_torpedo_faults
description: PD baseline under the full conditions of study 004 (70 kg torpedo, reconstructed) with its actuator faults from t = 15 s
paper: "004"
# Study 004 (docs/methods/fixed-time-fteso.md): §2 faults, disturbances,
# uncertainty, plume; §5 set-up. Reconstructions as labelled there: the torpedo model
# (vehicle file), true plant = 1.4 x nominal (R6), disturbances in the body frame,
# plume (R7), per-DOF limits [600, 500, 500, 150, 150, 150] (R5), duration 200 s (§5.2),
# true-state feedback (§2.5). The PD gains are ours (004 has no PD baseline); the
# control period is 0.01 s here, not the study's 1 ms, since PD needs no faster loop.
vehicle:
  name: torpedo_70kg
  uncertainty: {type: lumped, fraction: 0.4}
initial:
  eta: [126.0, 0.0, 35.0, 0.0, 0.0, 0.0]
timing:
  duration: 200.0
  dt_control: 0.01
reference:
  type: hydrothermal_survey
controller:
  type: pd
  kp: [1000.0, 2000.0, 2000.0, 100.0, 400.0, 400.0]
  kd: [500.0, 1000.0, 1000.0, 10.0, 150.0, 150.0]
environment:
  disturbances:
    # τ_dη (004 §2.3), body frame; cos x written as sin(x + π/2)
    - type: sinusoid
      offset: [4.0, 0.0, 2.0, 3.0, 0.0, 4.0]
      amplitude: [3.0, 5.0, 4.0, 2.0, 4.0, 1.0]
      omega: [0.3, 0.2, 0.1, 0.1, 0.2, 0.3]
      phase: [0.0, 0.0, 0.0, 1.5707963267948966, 1.5707963267948966, 1.5707963267948966]
    - {type: plume}   # 004 eq. 88 as reconstructed (R7): vent (210.547, 19.001, 57.37), D = 30 m, F = 20 N
actuators:
  saturation: true
  faults:
    # 004 eqs. 4–5 and Table 2: τ_c = τ_n + b(t − t0)((e − 1)τ_n + τ̄), b = 1 − e^{−a(t − t0)}, then saturation
    - type: generalized
      thrusters: [0, 1, 2, 3, 4, 5]
      effectiveness: [0.5, 0.7, 0.7, 0.5, 0.6, 0.7]
      offset: [30.0, 30.0, 30.0, 30.0, 30.0, 30.0]
      rate: [20.0, 10.0, 5.0, 5.0, 5.0, 15.0]
      onset: 15.0
metrics:
  t_start: 0.0
  tol: 0.05
