# 70 kg torpedo S-AUV of seed 004 (length > 1.7 m, diameter 0.2 m), per-DOF actuation.
# The seed gives only length, diameter, mass and thruster limits; the model is the
# reconstruction (R1)-(R5) of docs/methods/fixed-time-fteso.md, built with
# Fossen's prolate-spheroid recipe (PythonVehicleSimulator remus100.py / gnc.py).
key: torpedo_70kg
name: "70 kg torpedo S-AUV (seed 004, reconstructed model)"
description: >-
  Small torpedo-shaped AUV with eight thrusters whose outputs the seed treats as per-DOF
  generalized forces with per-DOF saturation. Mass, added mass and damping are the spheroid
  reconstruction of the 004 note; M_RB + M_A equals the note's (R1) exactly.
sources:
  seed004: "Chen, Liu, Zhang, Xu, 'Adaptive Disturbance-Observer-Based Continuous Sliding Mode Control for Small Autonomous Underwater Vehicles in the Trans-Atlantic Geotraverse Hydrothermal Field with Trajectory Modeling Based on the Path', J. Mar. Sci. Eng. 2022, 10(6), 721 (seed 004_0ee86c1201ff09db.txt): length > 1700 mm, diameter 200 mm, 70 kg, limits ±600/±500/±150"
  note004_s1_4: "docs/methods/fixed-time-fteso.md (R1)-(R5) and §7 G2-G4, G9; recipe from github.com/cybergalactic/PythonVehicleSimulator (remus100.py, gnc.py; Fossen 2021)"
dofs: [0, 1, 2, 3, 4, 5]

rigid_body:
  mass:
    value: 70.0
    tag: published
    source: seed004
    note: "kg (weight in air)."
  inertia:
    value: [0.308, 10.283, 10.255]
    tag: reconstructed
    source: note004_s1_4
    note: >-
      kg m^2 about CO. Spheroid about CG with a = 0.85 m, b = 0.1 m: I_x = (2/5) m b^2 = 0.28,
      I_y = I_z = (1/5) m (a^2 + b^2) = 10.255; shifted to CO with r_g = [0, 0, 0.02]:
      I_o = I_g - m S(r_g)^2 adds m z_g^2 = 0.028 to I_x and I_y. Gives M_RB[4,4] = 0.308 and
      M_RB[5,5] = 10.283 (1-based) as in the note.
  r_g:
    value: [0.0, 0.0, 0.02]
    tag: reconstructed
    source: note004_s1_4
    note: "m. CG 2 cm below CB/CO, as in the remus100 recipe; gives M_RB off-diagonals m z_g = ±1.4."

added_mass:
  value: [1.8655, 66.4578, 66.4578, 0.084, 8.7436, 8.7436]
  tag: reconstructed
  source: note004_s1_4
  note: >-
    Positive convention. Lamb's k-factors for the spheroid (e = 0.993055, k1 = 0.026650,
    k2 = 0.949397, k' = 0.852620): diag(m k1, m k2, m k2, 0.3 I_x, k' I_y, k' I_y) with
    I_x, I_y about CG. M_RB + M_A reproduces (R1): diagonal 71.8655, 136.4578, 136.4578,
    0.392, 19.0266, 18.9986 and off-diagonals (1,5) = 1.4, (2,4) = -1.4.

damping:
  linear:
    value: [3.593, 6.823, 6.823, 1.392, 25.864, 3.8]
    tag: reconstructed
    source: note004_s1_4
    note: >-
      Positive convention, (R4): diag(M11/T_u, M22/T_v, M33/T_w, 2 zeta_p omega_p M44,
      2 zeta_q omega_q M55, M66/T_r) with T_u = T_v = T_w = 20 s, T_r = 5 s, zeta_p = 0.3,
      zeta_q = 0.8, omega = sqrt(W z_g / M_ii) (remus100 constants; speed fade dropped).
  quadratic:
    value: [6.769, 87.21, 87.21, 0.0, 13.389, 13.389]
    tag: reconstructed
    source: note004_s1_4
    note: >-
      Positive convention, (R4), rho = 1026: X = 0.5 rho C_D pi b^2 (C_D = 0.42),
      Y = Z = 0.5 rho C_dc D_h L, M = N = 0.25 rho C_dc D_h a^4, K = 0, with the cross-flow
      coefficient C_dc = 0.5 chosen in the note (drag crisis and feasibility of the paper's
      sideways encircle; keep configurable).

restoring:
  weight:
    value: 686.7
    tag: reconstructed
    source: note004_s1_4
    note: "N. W = m g = 70 x 9.81."
  buoyancy:
    value: 686.7
    tag: reconstructed
    source: note004_s1_4
    note: "N. Neutral buoyancy assumed (B = W); a 1.7 m x 0.2 m cylinder would displace only 54.8 kg (§7 G3)."
  r_b:
    value: [0.0, 0.0, 0.0]
    tag: reconstructed
    source: note004_s1_4
    note: "m. CB at CO. With r_g: W z_g = 13.734 N m of roll/pitch restoring, (R3)."

thrusters:
  kind: generalized
  u_min:
    value: [-600.0, -500.0, -500.0, -150.0, -150.0, -150.0]
    tag: reconstructed
    source: note004_s1_4
    note: >-
      Per DOF (N, N, N, N m, N m, N m), (R5). The three limits 600 (main), 500 (channel) and
      150 (vertical conduit) are seed text; assigning them to surge / sway and heave / the three
      moments is the note's literal reading (the seed gives no mapping).
  u_max:
    value: [600.0, 500.0, 500.0, 150.0, 150.0, 150.0]
    tag: reconstructed
    source: note004_s1_4
    note: "Per DOF; see u_min. Alternative two-thrusters-per-DOF reading [1200, 1000, 1000, 150, 600, 600] is §7 G9."
  names: [X, Y, Z, K, M, N]
