# Beaver 2 ROV, yaw only (psi).
# Seed 001 publishes only the box size (0.8 x 0.5 x 0.4 m), the 50 kg dry mass, slight
# positive buoyancy and "left and right thrusters". Inertia and added mass are derived from
# the box with the formulas in each `note`; damping, thruster arm and limits are invented.
# Box axes assumed: L = 0.8 m along x (surge), W = 0.5 m along y (sway), H = 0.4 m along z.
key: beaver2
name: "Beaver 2 ROV (yaw only, box-derived model)"
description: >-
  Small open-frame ROV of the seed 001 experiment, modelled in yaw only with two fore-aft
  thrusters on the left and right sides. Inertia and added mass follow from the published
  box dimensions and mass; damping, moment arm and thrust limits are placeholders.
sources:
  seed001: "Liu et al., 'Design and experimental validation of an adaptive sliding mode observer based fault tolerant control for underwater vehicles' (seed 001_a4d1010029760f68.txt), experiment section: 0.8 m x 0.5 m x 0.4 m, dry weight 50 kg, slightly positively buoyant, left and right thrusters"
  note001_s5: "docs/methods/asmo-rnn-ismc.md (Beaver 2 yaw experiment; yaw model, moment arm and limits not given)"
dofs: [5]

rigid_body:
  mass:
    value: 50.0
    tag: published
    source: seed001
    note: "kg (dry weight 50 kg)."
  inertia:
    value: [1.7083333333, 3.3333333333, 3.7083333333]
    tag: derived
    source: seed001
    note: >-
      kg m^2 about CO, uniform solid box of mass m = 50 kg: I_x = m (W^2 + H^2)/12,
      I_y = m (L^2 + H^2)/12, I_z = m (L^2 + W^2)/12 with L, W, H = 0.8, 0.5, 0.4 m.
      A uniform box is an assumption; an open frame with a central housing would be lower.
  r_g:
    value: [0.0, 0.0, 0.0]
    tag: placeholder
    source: note001_s5
    note: "m. CO placed at CG (invented); the CG location is not published."

added_mass:
  value: [62.8318530718, 100.5309649149, 157.0796326795, 5.2359877560, 8.3775804096, 5.3616514621]
  tag: derived
  source: seed001
  note: >-
    Positive convention. 2-D strip theory treating the box as flat plates, with the
    per-length added mass of a plate of span c moving normal to itself rho pi (c/2)^2 and
    rho = 1000 kg/m^3 (fresh-water test tank, assumed): surge rho pi (H/2)^2 W, sway
    rho pi (H/2)^2 L, heave rho pi (W/2)^2 L, roll rho pi L^2 W^3 / 48, pitch
    rho pi W^2 L^3 / 48, yaw (the only active entry) rho pi H^2 L^3 / 48 = 5.36 kg m^2.
    Plate theory ignores the open frame, so these are likely upper estimates.

damping:
  linear:
    value: [10.0, 16.0, 20.0, 0.5, 1.0, 1.0]
    tag: placeholder
    source: note001_s5
    note: "Positive convention. Invented (about 10% of the quadratic term at unit speed, rounded); the active yaw entry is 1.0 N m s/rad."
  quadratic:
    value: [100.0, 160.0, 200.0, 0.78125, 3.2, 2.56]
    tag: placeholder
    source: note001_s5
    note: >-
      Positive convention. Box drag with an invented drag coefficient C_d = 1.0 and
      rho = 1000 kg/m^3: X = 0.5 rho C_d W H, Y = 0.5 rho C_d L H, Z = 0.5 rho C_d L W;
      strip integrals for rotation K = rho C_d L W^4 / 64, M = rho C_d W L^4 / 64,
      N = rho C_d H L^4 / 64 (active yaw entry 2.56 N m s^2/rad^2).

restoring:
  weight:
    value: 490.5
    tag: derived
    source: seed001
    note: "N. W = m g = 50 x 9.81."
  buoyancy:
    value: 495.4
    tag: placeholder
    source: seed001
    note: "N. The seed says only 'slightly positively buoyant'; B = 1.01 W is invented. Acts on heave only (inactive)."
  r_b:
    value: [0.0, 0.0, -0.05]
    tag: placeholder
    source: note001_s5
    note: "m. CB 5 cm above CG (invented, for passive roll/pitch stability); no yaw moment results since x_b = y_b = 0."

thrusters:
  kind: geometry
  positions:
    value:
      - [0.0, -0.25, 0.0]
      - [0.0, 0.25, 0.0]
    tag: placeholder
    source: note001_s5
    note: >-
      m. The moment arm is not published. The left (port, y < 0) and right (starboard) thrusters
      are put at the box sides, y = -/+ W/2 = -/+ 0.25 m, level with CO: an assumption.
      Yaw moment per newton: +0.25 m (left), -0.25 m (right).
  directions:
    value:
      - [1.0, 0.0, 0.0]
      - [1.0, 0.0, 0.0]
    tag: placeholder
    source: note001_s5
    note: "Unit vectors. Both thrusters assumed to push forward (+x), so yaw comes from differential thrust; an assumption."
  u_min:
    value: -50.0
    tag: placeholder
    source: note001_s5
    note: "N per thruster. Not given in seed 001; invented."
  u_max:
    value: 50.0
    tag: placeholder
    source: note001_s5
    note: "N per thruster. Not given in seed 001; invented."
  names: [T_left, T_right]
