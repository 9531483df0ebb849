# Nominal model of the multiple-shooting proof recordings: the De Luca-Panzer arm (seed 003), 5 unconstrained
# modes, 1 % modal damping, a frictionless hub; open-loop torque pulses that leave the hub coasting (drift_input.csv).
name: proof_drift
gravity: [0.0, 0.0]
links:
  - length: 0.7
    linear_density: 2.975
    flexural_rigidity: 2.4507
    hub: {mass: 0.0, inertia: 1.95e-3}
    modes: {basis: unconstrained, count: 5, damping_ratio: 0.01}
payload: {mass: 0.117, inertia: 0.0}
input: {file: drift_input.csv, column: tau1}
sensors:
  - {name: hub_angle, type: joint_angle, joint: 1}
  - {name: strain_base, type: strain, link: 1, position: 0.02, half_thickness: 0.0005}
  - {name: tip_acc, type: tip_acceleration, link: 1}
simulate: {duration: 10.0, integrator: cvode_adams, rtol: 1.0e-7, atol: 1.0e-10, output_rate: 500}
