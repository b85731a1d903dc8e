name: s001_hgo
description: "Study 001 comparison design (eqs. 48-49): the same RNN integral SMC with a high-gain observer and the known-bound robust term K sat(s), ODIN figure-8, incipient 30 % fault on thruster 1 at 20 s"
paper: "001"
# docs/methods/asmo-rnn-ismc.md: ODIN simulation, controller, observer, parameters
# (parameters, with the note's confidence C/H/M/L). One of three runs with the SAME controller
# gains: s001_asmo (the proposed method), s001_hgo and s001_tsmo (comparison designs, eqs. 48–50).
#   vehicle      ODIN horizontal plane, placeholder model [PH] ((44); vehicle/library/odin.yaml);
#                thruster matrix θ = π/4, R_z = 0.508 (C) with the reconstructed signs (45);
#                saturation ±300 N [PH] (not given).
#   initial      η(0) = [0.05, 0.05, 0.01], velocity 0 (C) (46).
#   reference    figure-8 (47) lost: seed 000's eq. 40 candidate [src: seed 000] (FigureEight
#                defaults); the controller's reference model (21) ω = 3 (H), ξ = 0.8 (C), η_r(0) = η(0) [PH].
#   fault        thruster 1 (index 0), incipient f = 0.3 (C) from t_f = 20 s [PH] with λ_f = 0.25 s⁻¹
#                (time constant 4 s, [PH] from seed 000) (43).
#   current      direction π/4 (C); the process "as in [20]" has no numbers in 001: seed 000's
#                μ = 3, ω ~ N(−1.5, 1) [src: seed 000], per-step noise reading [recon].
#   sensors      pose only, noise-free (none given).
#   observer     HighGainObserver (48) [recon]: L1 = L2 = diag(2, 2, 10) (C), ε_h = 0.05 [PH] (not
#                given; "high gain"). Its drift model is the nominal vehicle's (HighGainObserver has
#                no `lumped` input), where the paper keeps feeding the RNN estimate — a difference.
#   controller   the SAME gains as s001_asmo; eq. 48 replaces the adaptive ĥ∘s by the known bound
#                K∘sat(s/φ), K = [6, 3, 7.5] (C/H), φ = 0.01 [PH: the φ of (27)] (robust: known_bound).
#                Λ = 5, k = 5 (C), reaching exponent 5/7 (L), Γ_W = Γ_α = Γ_β = Γ_γ = 0.5 (H),
#                Γ_h = 150 (M), ĥ exponent 12/5 (L), φ = 0.01 (C); 6-6-3 network, x = [η, η̇ᵉ],
#                weights U[0, 0.5] (C, seed 0). No saturation-aware reference (not in 001).
#                Safeguard (departure; [check] recommendation): ĥ and the network are
#                frozen in every period whose command saturates a thruster — without it ĥ and
#                the weights wind up in the start-up transient (the reference model alone asks
#                for ≈ 3.5 kN) and the loop diverges.
#   timing       T = 100 s [PH]; dt = 1e-3 s; plant RK4 at 1e-3 s.
vehicle: odin
initial:
  eta: [0.05, 0.05, 0.0, 0.0, 0.0, 0.01]
timing: {duration: 100.0, dt_control: 0.001, substeps: 1}
reference:
  type: figure_eight
controller:
  type: rnn_ismc
  Lambda: 5.0
  k: 5.0
  reaching_exponent: 0.7142857142857143    # 5/7
  Gamma_W: 0.5
  Gamma_alpha: 0.5
  Gamma_beta: 0.5
  Gamma_gamma: 0.5
  Gamma_h: 150.0
  h_exponent: 2.4                          # 12/5
  phi: 0.01
  robust: known_bound
  K: [6.0, 3.0, 7.5]
  omega_n: 3.0
  zeta: 0.8
  saturation_aware: false
  freeze_under_saturation: all
  observer_feed: network
feedback: observer
observer:
  type: high_gain
  L1: [2.0, 2.0, 10.0]
  L2: [2.0, 2.0, 10.0]
  eps_h: 0.05
sensors:
  suite:
    - {kind: position}
    - {kind: attitude}
environment:
  current: {type: gauss_markov, mu: 3.0, w_mean: -1.5, w_variance: 1.0, beta: 0.7853981633974483, noise: per_step}
actuators:
  saturation: true
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.3, onset: 20.0, profile: incipient, time_constant: 4.0}
seed: 1
metrics:
  # tracking, energy and chattering over t ≥ 5 s (after the start-up transient, where all three
  # designs saturate alike); est_vel_rms_early = RMS of ‖η̇ᵉ − η̇‖ over the first 5 s
  t_start: 5.0
  tol: 0.05
  estimation_tol: 0.05
  estimation_early: 5.0
