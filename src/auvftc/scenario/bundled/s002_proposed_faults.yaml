name: s002_proposed_faults
description: seed 002's adaptive-reaching-law NTSMC (proposed method) under the full conditions of study 002 (RexROV as ROPOS stand-in) with its concurrent faults at t = 50 s
paper: "002"
# Study 002 (docs/methods/arl-ntsmc.md): §10 current, §11 faults, §12 set-up.
# Reconstructions as labelled there: 30 % uncertainty read as true = 1.3 x nominal;
# duration 100 s (not given); wavelet db4 / 3 levels / soft threshold; noise readings
# of sensors.py; thruster 1 "failed by 75 %" read as l11 = 0.25 (the A % convention).
vehicle:
  name: rexrov_ropos
  uncertainty: {type: lumped, fraction: 0.3}
initial:
  eta: [0.4, 0.5, 0.4, 0.17453292519943295, 0.3490658503988659, 0.3490658503988659]  # [0.4, 0.5, 0.4, π/18, π/9, π/9]
  eta_dot: [0.02, 0.02, 0.02, 0.01, 0.01, 0.01]
timing:
  duration: 100.0
  dt_control: 0.01
  substeps: 1
reference:
  # η1 = 0.4 t, η2 = 0.4 + 0.4 sin(0.2 t), η3 = 0.1 t, angles zero (002 §12)
  type: sinusoid
  offset: [0.0, 0.4, 0.0, 0.0, 0.0, 0.0]
  amplitude: [0.0, 0.4, 0.0, 0.0, 0.0, 0.0]
  omega: [0.0, 0.2, 0.0, 0.0, 0.0, 0.0]
  rate: [0.4, 0.0, 0.1, 0.0, 0.0, 0.0]
controller:
  # seed 002 eqs. (13)-(20), Table 1: NTSMC + adaptive reaching law (15), weighted tanh (19)-(20),
  # adaptive bounds (18) from rho_hat(0) = 0 [recon]; q4 = 1e-5, sigma4 = sigma5 = 1e-6 [recon: lost exponent signs; 1e6 saturates the thrusters]
  type: ntsmc
  switching: tanh
  reaching: adaptive
feedback: measured
environment:
  # V̇c + μ Vc = ω, ω ~ N(−0.8, 0.5), μ = 3, α_c = π/4, β_c = π/6 (002 eqs. 21–22)
  current: {type: gauss_markov, mu: 3.0, w_mean: -0.8, w_variance: 0.5, alpha: 0.7853981633974483, beta: 0.5235987755982988}
sensors:
  suite:
    - {kind: position}                       # INS: not faulted, noise not specified (002 §3)
    - {kind: attitude}
    - {kind: dvl, white_variance: 0.01, random_walk: 0.5, random_walk_unit: m_per_s_per_sqrt_hour}
    - {kind: gyro, white_variance: 0.01, random_walk: 0.1, random_walk_unit: deg_per_sqrt_hour}
  filter: {type: wavelet, wavelet: db4, level: 3, threshold: soft, window: 64}
  faults:
    - {type: freeze, channel: u, onset: 50.0, value: 0.2}                 # DVL surge invalidated at 0.2
    - {type: bias, channel: r, onset: 50.0, bias: -0.1, profile: slow}    # yaw rate 0.1 low, slow profile (eq. 24)
actuators:
  saturation: true
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.25, onset: 50.0}
seed: 2
metrics:
  t_start: 0.0
  tol: 0.01
  # Table 2's convergence time (all |e_i| <= 0.01 from T on) is never reached under the sensor
  # noise: also judge the error's centered 1 s moving average (settling_all_movavg, first_entry_all_movavg)
  smoothing_window: 1.0
