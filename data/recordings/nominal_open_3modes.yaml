# Nominal model of the unmodelled_mode proof case: nominal_open.yaml with only 3 of its 5 unconstrained
# modes — the truth (open_unmodelled_mode.csv, recorded from nominal_open.yaml) has mode 4 at 37 Hz too.
name: proof_open_3modes
gravity: [0.0, 0.0]
links:
  - length: 0.7
    linear_density: 2.975
    flexural_rigidity: 2.4507
    hub: {mass: 0.0, inertia: 1.95e-3}
    modes: {basis: unconstrained, count: 3, damping_ratio: 0.01}
payload: {mass: 0.117, inertia: 0.0}
input: {file: open_input.csv, column: tau1}
sensors:
  - {name: hub_angle, type: joint_angle, joint: 1}
  - {name: strain_base, type: strain, link: 1, position: 0.02, half_thickness: 0.0005}
  - {name: tip_acc, type: tip_acceleration, link: 1}
simulate: {duration: 10.0, integrator: cvode_adams, rtol: 1.0e-7, atol: 1.0e-10, output_rate: 500}
