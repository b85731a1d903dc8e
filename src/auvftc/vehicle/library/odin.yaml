# ODIN hovering AUV, horizontal plane (x, y, psi).
# No published ODIN matrices were found for this project (docs/vehicles/odin.md);
# every hydrodynamic number below is an invented placeholder so the model can run.
key: odin
name: "ODIN (horizontal plane, placeholder parameters)"
description: >-
  Near-spherical hovering AUV used by seeds 000 and 001 in the horizontal plane with four
  horizontal thrusters. Mass, inertia, added mass and damping are placeholders
  (neutrally buoyant sphere approximation); the thruster matrix uses the published
  mounting angle and moment arm with a reconstructed sign pattern.
sources:
  seed001: "Liu et al., 'Design and experimental validation of an adaptive sliding mode observer based fault tolerant control for underwater vehicles' (seed 001_a4d1010029760f68.txt), ODIN simulation section"
  note000_s2_1: "docs/methods/rnn-smc-smo.md (method notes on seed 000: Liu, Guo, Yang, Zhu, Shen, 'A Fault Tolerant Control Model for AUV Thrusters under the Disabled Velocity Information Condition', IAENG Int. J. Appl. Math.) §2.1 (3-DOF structure, neutral buoyancy, g = 0)"
  note000_s2_7: "docs/methods/rnn-smc-smo.md (thruster layout, reconstructed sign pattern)"
  note000_s2_8: "docs/methods/rnn-smc-smo.md (placeholder ODIN model)"
  note000_s6_8: "docs/methods/rnn-smc-smo.md (saturation limits unknown; ±300 N candidate)"
dofs: [0, 1, 5]

rigid_body:
  mass:
    value: 125.0
    tag: placeholder
    source: note000_s2_8
    note: "kg. Invented (the note's unverified recollection of about 125 kg); not from any source."
  inertia:
    value: [8.0, 8.0, 8.0]
    tag: placeholder
    source: note000_s2_8
    note: "kg m^2 about CO. I_z = 8 is the §2.8 placeholder; I_x, I_y (inactive) set equal to I_z (near-spherical hull)."
  r_g:
    value: [0.0, 0.0, 0.05]
    tag: placeholder
    source: seed001
    note: "m. Seed 001 states only that CG lies below CB; the 5 cm offset is invented. Acts on roll/pitch only (inactive)."

added_mass:
  value: [62.5, 62.5, 62.5, 2.0, 2.0, 2.0]
  tag: placeholder
  source: note000_s2_8
  note: >-
    Positive convention. -X_udot = -Y_vdot = 62.5 kg and -N_rdot = 2 kg m^2 are the §2.8
    placeholders (sphere added mass 0.5 rho V with V = m/rho); heave, roll and pitch
    (inactive) copy the like DOF.

damping:
  linear:
    value: [20.0, 20.0, 20.0, 5.0, 5.0, 5.0]
    tag: placeholder
    source: note000_s2_8
    note: "Positive convention (-X_u, -Y_v, ..., -N_r). Surge/sway/yaw from §2.8; heave copies surge, roll/pitch copy yaw (inactive)."
  quadratic:
    value: [76.0, 76.0, 76.0, 5.0, 5.0, 5.0]
    tag: placeholder
    source: note000_s2_8
    note: >-
      Positive coefficients of |nu| terms. Surge/sway 76 = 0.5 rho C_d A with C_d = 0.5,
      radius about 0.31 m, and yaw 5, all invented in §2.8; heave/roll/pitch copy the like DOF (inactive).

restoring:
  weight:
    value: 1226.25
    tag: placeholder
    source: note000_s2_8
    note: "N. W = m g with the placeholder m = 125 kg and g = 9.81 m/s^2."
  buoyancy:
    value: 1226.25
    tag: placeholder
    source: note000_s2_1
    note: "N. B = W (neutrally buoyant, the standard horizontal-plane assumption of §2.1)."
  r_b:
    value: [0.0, 0.0, 0.0]
    tag: placeholder
    source: note000_s2_1
    note: "m. CB at CO (invented). With r_g below it, roll/pitch are passively stable; no effect on x, y, psi."

thrusters:
  kind: matrix
  matrix:
    value:
      - [-0.7071067812, -0.7071067812, 0.7071067812, 0.7071067812]
      - [0.7071067812, -0.7071067812, -0.7071067812, 0.7071067812]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.508, -0.508, 0.508, -0.508]
    tag: reconstructed
    source: note000_s2_7
    note: >-
      Rows X, Y, Z, K, M, N. Seed 001 gives theta = pi/4 and R_z = 0.508 m for four identical
      horizontal thrusters (published); the 3x4 matrix itself is lost, so the sign pattern and
      column order are the reconstruction of §2.7: X row -sin(theta)[1, 1, -1, -1], Y row
      cos(theta)[1, -1, -1, 1], N row R_z[1, -1, 1, -1] (B B^T = diag(2, 2, 4 R_z^2), rank 3).
      Z/K/M rows are zero (horizontal plane).
  u_min:
    value: -300.0
    tag: placeholder
    source: note000_s6_8
    note: "N per thruster. Limits are not recoverable from seed 000; ±300 N is the §6.8 candidate."
  u_max:
    value: 300.0
    tag: placeholder
    source: note000_s6_8
    note: "N per thruster. See u_min."
  names: [T1, T2, T3, T4]
