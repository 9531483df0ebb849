# Nominal model for the closed-loop proof recordings: the De Luca-Panzer arm with 5 modes, moved by a digital
# joint PD at 500 Hz on the encoder (rate by backward difference) from 0 to 0.8 rad; the recorded torque is
# the PD's output.
name: proof_closed
gravity: [0.0, 0.0]
links:
  - length: 0.7
    linear_density: 2.975
    flexural_rigidity: 2.4507
    hub: {mass: 0.0, inertia: 1.95e-3}
    modes: {basis: unconstrained, count: 5, damping_ratio: 0.01}
payload: {mass: 0.117, inertia: 0.0}
controller: {type: joint_pd, kp: [0.6], kd: [0.06], setpoint: [0.8], rate: 500, derivative: backward_difference}
sensors:
  - {name: hub_angle, type: joint_angle, joint: 1}
  - {name: strain_base, type: strain, link: 1, position: 0.02, half_thickness: 0.0005}
  - {name: tip_acc, type: tip_acceleration, link: 1}
simulate: {duration: 8.0, integrator: cvode_adams, rtol: 1.0e-7, atol: 1.0e-10, output_rate: 500}
