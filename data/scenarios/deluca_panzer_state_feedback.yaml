# Vibration damping about the final configuration by LQR state feedback (seed 000 sect. 6.3.2, (6.99)-(6.103))
# on the De Luca-Panzer arm (seed 003 sect. 5) with 1 % modal damping: a 0.5 rad move from rest, the law
# sampled at 1 kHz and reading the model's full state. tests/unit/test_state_feedback.cpp compares it with
# the joint PD (kp 1, kd 0.5) doing the same move: the tip settles into its 2 % band several times sooner.
name: deluca_panzer_state_feedback
gravity: [0.0, 0.0]
links:
  - length: 0.7                # m
    linear_density: 2.975      # kg/m
    flexural_rigidity: 2.4507  # N m^2
    hub: {mass: 0.0, inertia: 1.95e-3}
    modes: {basis: unconstrained, count: 3, damping_ratio: [0.01, 0.01, 0.01]}
payload: {mass: 0.117, inertia: 0.0}
controller:
  type: state_feedback
  setpoint: [0.5]              # rad, the hub angle of the final configuration
  rate: 1000                   # Hz, zero-order hold
  design: lqr
  q: [10, 1.0e6, 1.0e6, 1.0e6, 0.01, 0.01, 0.01, 0.01]   # weights on theta, delta_1..3, then the rates
  r: [1]
sensors:
  - {name: hub_angle, type: joint_angle, joint: 1}
  - {name: strain_base, type: strain, link: 1, position: 0.02, half_thickness: 0.0005}
simulate: {duration: 8.0, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
