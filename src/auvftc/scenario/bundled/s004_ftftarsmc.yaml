name: s004_ftftarsmc
description: "Study 004, Table 3: FTFTARSMC (fixed-time NCFTSM + ADS + adaptive FTESO) on the 70 kg torpedo under the study's faults from t = 15 s"
paper: "004"
# Study 004 (docs/methods/fixed-time-fteso.md). Conditions copied from
# pd_004_torpedo_faults.yaml: §1.4 torpedo model (reconstruction R1-R5, per-DOF limits
# [600, 500, 500, 150, 150, 150]), true plant = 1.4 x nominal (R6), tau_d in the body frame
# (§2.3, G22), plume (R7), Table 2 generalized actuator fault before saturation (§2.1, G11),
# initial state and 200 s survey reference (§5.1-5.3, G7-G8). Timing [recon, §5.2, G20]:
# dt_control = 1 ms, RK4 at the same step, duration 200 s. Controller: eqs. (57)-(76) with
# Table 1 (controller defaults; r0 = 2, epsilon_2 = 1/(1 - k_A), a_hat(0) = 1, xi(0) = 0 [recon,
# G13-G16]); ADS with the controller-side excess sat(tau_n) - tau_n (G10). Observer: FTESO
# eqs. (21)-(27) with Table 1 (observer defaults, printed gain scaling, R(0) = 1), fed the
# measured [eta, nu]; no sensor noise (§2.5, G23), so the measured state is the true state.
vehicle:
  name: torpedo_70kg
  uncertainty: {type: lumped, fraction: 0.4}
initial:
  eta: [126.0, 0.0, 35.0, 0.0, 0.0, 0.0]
timing:
  duration: 200.0
  dt_control: 0.001
  substeps: 1
reference:
  type: hydrothermal_survey
controller:
  type: fixed_time_smc
  ads: true
  use_observer: true
feedback: observer
observer:
  type: fteso
  velocity: measured
sensors:
  suite:
    - {kind: position}
    - {kind: attitude}
    - {kind: dvl}
    - {kind: gyro}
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
seed: 4   # no random component (noise-free sensors, deterministic environment)
metrics:
  t_start: 0.0
  tol: 0.05
  integral_rule: rectangle   # Table 3: ITAE, ITASE, IASE as rectangle sums at the step dt from t = 0
