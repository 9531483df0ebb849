# The same LQR as deluca_panzer_state_feedback.yaml, on measured outputs: a sampled current observer
# (control/state_feedback.hpp) estimates the state from the hub encoder and a strain gauge at the base,
# its poles 3x the closed loop's. The closed loop settles as the full-state law does (within 10 %,
# tests/unit/test_state_feedback.cpp).
name: deluca_panzer_observer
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
  observer: {outputs: [hub_angle, strain_base], speed: 3}
sensors:
  - {name: hub_angle, type: joint_angle, joint: 1}
  - {name: strain_base, type: strain, link: 1, position: 0.02, half_thickness: 0.0005}
simulate: {duration: 8.0, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
