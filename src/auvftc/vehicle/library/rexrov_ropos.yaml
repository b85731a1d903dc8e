# RexROV (UUV Simulator), used as a documented stand-in for the ROPOS ROV of seed 002.
# ROPOS parameters (seed 002 ref. [37]) could not be identified; this is NOT a ROPOS model.
# Values come from the UUV Simulator RexROV description (based on SF 30k data, Berg 2012 /
# Dukan 2014), converted from the ROS base_link frame (x fwd, y left, z up) to Fossen's body
# frame (x fwd, y starboard, z down) with T = diag(1, -1, -1), T6 = blockdiag(T, T).
key: rexrov_ropos
name: "RexROV (ROPOS stand-in)"
description: >-
  Work-class ROV of about 1.86 t with four near-vertical and four horizontal thrusters,
  standing in for the 8-thruster ROPOS of seed 002 (whose model is not public). Published
  UUV Simulator parameters, frame-converted to NED/FRD; thruster limits ±900 N as in seed 002.
sources:
  uuvsim: "UUV Simulator (github.com/uuvsimulator/uuv_simulator, Apache-2.0), uuv_descriptions/models/rexrov/urdf/rexrov_base.xacro: mass, inertia, volume, fluid density 1028, centre of buoyancy, added mass, linear and quadratic damping, thruster origins (xyz, rpy); parameters based on the SF 30k (Berg 2012; Dukan 2014)"
  seed002: "Li, Wang, Li, Liu, Chen, 'Sliding Mode Control with Adaptive-Reaching-Law-Based Fault-Tolerant Control for AUV Sensors and Thrusters', J. Mar. Sci. Eng. 2023, 11(11), 2170 (seed 002_ccaa4d8f9ee95404.txt): 8 thrusters, saturation ±900 N"
  note002_s15: "docs/methods/arl-ntsmc.md (RexROV stand-in, FLU to FRD conversion, thruster table)"
dofs: [0, 1, 2, 3, 4, 5]

rigid_body:
  mass:
    value: 1862.87
    tag: published
    source: uuvsim
    note: "kg."
  inertia:
    value:
      - [525.39, -1.44, -33.41]
      - [-1.44, 794.20, 2.6]
      - [-33.41, 2.6, 691.23]
    tag: derived
    source: uuvsim
    note: >-
      kg m^2 about CO (= CG, URDF inertial origin 0). URDF tensor elements ixx 525.39, iyy 794.20,
      izz 691.23, ixy 1.44, ixz 33.41, iyz 2.6 (FLU), converted as I_FRD = T I_FLU T, which
      flips the signs of ixy and ixz (see note002_s15).
  r_g:
    value: [0.0, 0.0, 0.0]
    tag: published
    source: uuvsim
    note: "m. URDF inertial origin at base_link."

added_mass:
  value:
    - [779.79, 6.8773, 103.32, 8.5426, 165.54, 7.8033]
    - [6.8773, 1222.0, 51.29, -409.44, -5.8488, 62.726]
    - [103.32, 51.29, 3659.9, -6.1112, -386.42, 10.7745]
    - [8.5426, -409.44, -6.1112, 534.9, 10.027, -21.019]
    - [165.54, -5.8488, -386.42, 10.027, 842.69, -1.1162]
    - [7.8033, 62.726, 10.7745, -21.019, -1.1162, 224.32]
  tag: derived
  source: uuvsim
  note: >-
    Positive convention. M_A,FRD = T6 sym(M_A,FLU) T6 with sym(A) = (A + A^T)/2. The file's
    matrix is symmetric except entries (3,6) = 10.774 and (6,3) = 10.775 (1-based), averaged to
    10.7745. Diagonal unchanged: 779.79, 1222, 3659.9, 534.9, 842.69, 224.32.

damping:
  linear:
    value: [74.82, 69.48, 728.4, 268.8, 309.77, 105.0]
    tag: published
    source: uuvsim
    note: "Positive convention (file lists -74.82 ... -105 as Fossen derivatives); diagonal, unaffected by the frame change."
  quadratic:
    value: [748.22, 992.53, 1821.01, 672.0, 774.44, 523.27]
    tag: published
    source: uuvsim
    note: "Positive convention (file lists -748.22 ... -523.27); D = D_L + diag(D_Q |nu_r|)."

restoring:
  weight:
    value: 18274.7547
    tag: derived
    source: uuvsim
    note: "N. W = m g = 1862.87 x 9.81."
  buoyancy:
    value: 18538.2639
    tag: derived
    source: uuvsim
    note: "N. B = rho g V = 1028 x 9.81 x 1.83826 (slightly positive, B - W = 263.5 N)."
  r_b:
    value: [0.0, 0.0, -0.3]
    tag: derived
    source: uuvsim
    note: "m. File centre of buoyancy [0, 0, 0.3] (FLU, z up) becomes [0, 0, -0.3] in FRD: CB 0.3 m above CG."

thrusters:
  kind: geometry
  positions:
    value:
      - [-0.890895, -0.334385, -0.528822]
      - [-0.890895, 0.334385, -0.528822]
      - [0.890895, -0.334385, -0.528822]
      - [0.890895, 0.334385, -0.528822]
      - [-0.412125, -0.505415, -0.129]
      - [-0.412125, 0.505415, -0.129]
      - [0.412125, -0.505415, -0.129]
      - [0.412125, 0.505415, -0.129]
    tag: derived
    source: uuvsim
    note: "m. Thruster joint origins xyz of thruster_0..7 (FLU) mapped by r_FRD = T r_FLU."
  directions:
    value:
      - [0.1597425514, 0.2136099919, -0.9637702468]
      - [0.1597425514, -0.2136099919, -0.9637702468]
      - [-0.1597425514, 0.2136099919, -0.9637702468]
      - [-0.1597425514, -0.2136099919, -0.9637702468]
      - [0.7071067812, -0.7071067812, 0.0]
      - [0.7071067812, 0.7071067812, 0.0]
      - [-0.7071067812, -0.7071067812, 0.0]
      - [-0.7071067812, 0.7071067812, 0.0]
    tag: derived
    source: note002_s15
    note: >-
      Unit thrust axes: the x axis of each thruster joint frame, d_FLU = [cos(p) cos(y), cos(p) sin(y),
      -sin(p)] from the file's rpy (pitch -74.53 or -105.47 deg, yaw ±53.21 deg for thrusters 0-3;
      yaw ±45, ±135 deg for 4-7), then d_FRD = T d_FLU. Resulting B has rank 6 (singular values
      1.996 ... 0.740). Whether ROPOS's lost Fig. 3 layout matches is unknown.
  u_min:
    value: -900.0
    tag: published
    source: seed002
    note: "N per thruster (seed 002's ROPOS limit, applied to the stand-in)."
  u_max:
    value: 900.0
    tag: published
    source: seed002
    note: "N per thruster."
  names: [Th1, Th2, Th3, Th4, Th5, Th6, Th7, Th8]   # UUV Simulator thruster_0..thruster_7; seed 002 "Th1" = index 0 (reconstruction)
