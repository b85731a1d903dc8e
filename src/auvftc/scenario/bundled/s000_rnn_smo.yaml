name: s000_rnn_smo
description: "Study 000: RNN model-inversion SMC with the sliding-mode observer (pose only), saturation-aware reference, ODIN figure-8, incipient 50 % fault on thruster 1 at 20 s"
paper: "000"
# docs/methods/rnn-smc-smo.md, §6 set-up; labels as in the note:
#   vehicle      ODIN horizontal plane; every hydrodynamic number and the thruster sign
#                pattern are placeholders [PH] (§2.7, §2.8; vehicle/library/odin.yaml),
#                saturation ±300 N [PH] (§6.8: limits lost, ±300 N the candidate that worked).
#   initial      η(0) = [0.05, 0.05, 0.01], η̇(0) = 0 [S] (§6.2).
#   reference    figure-8 of eq. 40 [S]: x_d = 2 sin(0.5t), y_d = −2 cos(0.25t), ψ_d = 0.1t
#                (FigureEight defaults); the controller filters it into η_R itself (ω_n = 3,
#                ζ = 0.8 [001]) with the saturation-aware modification G(sat(u) − u) [PH] (§5.5).
#   fault        eq. 41 [S/S?]: k11 = 0.5(1 − e^{−(t−20)/4}) for t ≥ 20 s (thruster 1 = index 0).
#   current      eq. 36: V̇c + μVc = ω, μ = 3 [S?], ω ~ N(−1.5, 1) [S?], direction β_c = π/4
#                from [001] (lost in 000); noise reading "per_step" (Vc += dt(−μVc + w_k),
#                w_k ~ N(−1.5, 1) each step: the note's recipe §10 step 11 and §9 check) [R].
#   sensors      pose only (x, y, ψ), noise-free (no noise given) — "disabled velocity information".
#   observer     SlidingModeObserver, §4.6 values [S] (T2 = 1.2, L1 = 3.7122, L2 = −2.0383,
#                ρ = 0.2, P of §4.6), zero initial estimate [S], fed the controller's F̂ (eq. 17b).
#   controller   Λ = 5, λ_W = λ_α = λ_β = λ_γ = 0.5, λ_h = 5 [S?] (eq. 37); k = 5 [001];
#                robust term reading (b) (§5.4); 4-6-3 network, weights U[0, 0.5] (seed 0).
#                The saturation-aware reference is what keeps this loop bounded under ±300 N
#                (without it the run diverges within 0.5 s, as §9 [CHK] found). The other
#                safeguards of §9 (freeze under saturation, leakage/projection on ĥ;
#                controller flags freeze_under_saturation, h_leakage, h_bound) are left off
#                here, as in the paper: with the saturation-aware reference they were not
#                needed and made the velocity estimate after the fault worse.
#   timing       T = 100 s [PH] (§6.7). dt = 0.01 s instead of the note's 1e-3 s [PH]: the
#                observer's discontinuous term allows it, and dt = 1e-3 s gives the same
#                settling time (3.4 s) and RMS values to within 10 %; plant RK4 at 1e-3 s.
vehicle: odin
initial:
  eta: [0.05, 0.05, 0.0, 0.0, 0.0, 0.01]
timing: {duration: 100.0, dt_control: 0.01, substeps: 10}
reference:
  type: figure_eight
controller:
  type: rnn_smc
  Lambda: 5.0
  k: 5.0
  lambda_W: 0.5
  lambda_alpha: 0.5
  lambda_beta: 0.5
  lambda_gamma: 0.5
  lambda_h: 5.0
  robust_reading: b
  omega_n: 3.0
  zeta: 0.8
  saturation_aware: true
  freeze_under_saturation: none
  h_leakage: 0.0
  h_bound: null
  observer_feed: full
feedback: observer
observer:
  type: smo
  initial_estimate: zero
sensors:
  suite:
    - {kind: position}
    - {kind: attitude}
environment:
  current: {type: gauss_markov, mu: 3.0, w_mean: -1.5, w_variance: 1.0, beta: 0.7853981633974483, noise: per_step}
actuators:
  saturation: true
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.5, onset: 20.0, profile: incipient, time_constant: 4.0}
seed: 0
metrics:
  # tracking metrics over t ≥ 20 s (after the fault onset: the fault/no-fault comparison of §7);
  # estimation metrics from t = 0 (the ≈ 3 s settling claim of §7), settling judged up to the
  # fault onset at 20 s (the claim is about the initial stage)
  t_start: 20.0
  tol: 0.05
  # 000's tracking error is e = η_R − η (eq. 26), against the controller's reference-model output:
  # against η_d the RMS (≈ 0.37 m in x) is the reference model's lag, the same with and without the fault
  tracking_error: reference_model
  estimation_tol: 0.05
  estimation_t_end: 20.0
  estimation_early: 5.0
