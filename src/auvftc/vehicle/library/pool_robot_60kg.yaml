# Six-thruster pool robot of seed 003 (60 kg, 574 x 574 x 454.5 mm).
# Nominal model exactly as in docs/methods/eso-ismc.md: M* read off the
# seed's C*(nu), D* with the reconstructed surge term, G* with W = B and r_g = [0, 0, 0.05].
key: pool_robot_60kg
name: "60 kg six-thruster pool robot (seed 003 nominal model)"
description: >-
  Box-shaped 60 kg underwater robot with two surge, two sway and two heave thrusters, tested
  in a pool with vision positioning. The total mass matrix is the diagonal implied by the
  seed's Coriolis matrix; damping is the seed's with a reconstructed surge linear term.
sources:
  seed003: "'Extended State Observer-Based Integral Sliding Mode Control for an Underwater Robot with Unknown Disturbances and Uncertain Nonlinearities' (seed 003_9c67803ce3d0d948.txt; no author/venue line in the seed): 574 x 574 x 454.5 mm, 60 kg, U_i in [-20, 20] N, D*(nu), C*(nu), L"
  note003_s1_5: "docs/methods/eso-ismc.md (R4 M*, R5 surge damping, R6 G*, repaired L) and §7 (G3-G7)"
dofs: [0, 1, 2, 3, 4, 5]

rigid_body:
  mass:
    value: 60.0
    tag: published
    source: seed003
    note: "kg. Used for nothing but bookkeeping here: the total mass matrix is given by mass_matrix."
  inertia:
    value: [2.68023125, 2.68023125, 3.29476]
    tag: derived
    source: seed003
    note: >-
      kg m^2, informational only (mass_matrix overrides M_RB). Uniform solid box:
      I_x = I_y = m (0.574^2 + 0.4545^2)/12, I_z = m (0.574^2 + 0.574^2)/12, m = 60 kg.
      Far below the rotational entries of M* (32.6-33.9), which is what the seed's C* implies.
  r_g:
    value: [0.0, 0.0, 0.05]
    tag: reconstructed
    source: note003_s1_5
    note: "m. (R6): CG 5 cm below CB. Used by the restoring forces only; inertia coupling from r_g is ignored so that M* stays diagonal."

mass_matrix:
  value: [121.8, 127.0, 134.1, 32.62, 33.87, 33.87]
  tag: reconstructed
  source: note003_s1_5
  note: >-
    Total M* = M_RB + M_A (kg, kg, kg, kg m^2, kg m^2, kg m^2), (R4): missing in the seed, read off
    the seed's C*(nu), which is exactly Fossen's C(nu) for a diagonal mass matrix with these entries.

damping:
  linear:
    value: [14.3, 14.3, 21.2, 18.0, 24.3, 19.2]
    tag: reconstructed
    source: note003_s1_5
    note: >-
      Positive convention. Sway to yaw (14.3, 21.2, 18, 24.3, 19.2) are seed text; the surge
      entry is cut off in the seed and set to the sway value 14.3 (R5: square planform).
  quadratic:
    value: [50.0, 50.2, 64.7, 73.8, 101.7, 84.1]
    tag: published
    source: seed003
    note: "Positive coefficients of |u|, |v|, |w|, |p|, |q|, |r| in D*(nu); all six are seed text."

restoring:
  weight:
    value: 588.6
    tag: reconstructed
    source: note003_s1_5
    note: "N. (R6): W = 60 x 9.81; G* is missing from the seed."
  buoyancy:
    value: 588.6
    tag: reconstructed
    source: note003_s1_5
    note: "N. (R6): neutral buoyancy, B = W (usual for a pool robot)."
  r_b:
    value: [0.0, 0.0, 0.0]
    tag: reconstructed
    source: note003_s1_5
    note: "m. (R6): CO at CB. With r_g this gives z_g W = 29.43 N m of roll/pitch restoring."

thrusters:
  kind: matrix
  matrix:
    value:
      - [1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
      - [0.0, 1.0, 0.0, 1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 1.0]
      - [0.0, 0.0, 0.287, 0.0, 0.0, -0.287]
      - [0.277, 0.0, 0.0, 0.0, -0.277, 0.0]
      - [0.0, 0.287, 0.0, -0.287, 0.0, 0.0]
    tag: reconstructed
    source: note003_s1_5
    note: >-
      Allocation L (rows X, Y, Z, K, M, N; columns U1..U6), seed matrix repaired in §1.5/§7 G7:
      the garbled '\frac{1}{0}' read as the two 1s of row X, and row Z given U6 as well as U3
      because the text names U3 and U6 as the heave pair. det L = 0.18253.
  u_min:
    value: -20.0
    tag: published
    source: seed003
    note: "N per thruster."
  u_max:
    value: 20.0
    tag: published
    source: seed003
    note: "N per thruster."
  names: [U1, U2, U3, U4, U5, U6]
