# A small valid vehicle file; the malformed vehicle files of this corpus are variants of it.
key: corpus_box
name: corpus test box
sources:
  made_up: "invented for the malformed-input tests"
dofs: 6dof
rigid_body:
  mass: {value: 50.0, tag: placeholder, source: made_up}
mass_matrix: {value: [100.0, 100.0, 100.0, 20.0, 20.0, 20.0], tag: placeholder, source: made_up}
damping:
  linear: {value: [10.0, 10.0, 10.0, 5.0, 5.0, 5.0], tag: placeholder, source: made_up}
restoring:
  weight: {value: 490.0, tag: placeholder, source: made_up}
  buoyancy: {value: 490.0, tag: placeholder, source: made_up}
thrusters:
  kind: generalized
  u_min: {value: [-50.0, -50.0, -50.0, -10.0, -10.0, -10.0], tag: placeholder, source: made_up}
  u_max: {value: [50.0, 50.0, 50.0, 10.0, 10.0, 10.0], tag: placeholder, source: made_up}
