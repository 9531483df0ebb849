# The joint-based form of two_link_inversion.yaml (seed 000 (6.117)-(6.122)): the nonlinear compensation as a
# feedforward u_d(t) along the nominal motion (the flexible dynamics (6.117) integrated along the quintic reference
# from rest, sim/nominal.hpp) plus a PD on the joint encoders with the scheduled gains (6.120)-(6.121), sampled at
# 1 kHz. It reads the joints only; tests/unit/test_inversion.cpp compares it with the full-state law.
name: two_link_inversion_feedforward
links:
  - length: 0.4
    linear_density: 3.0
    flexural_rigidity: 2000.0
    hub: {mass: 0.0, inertia: 0.02}
    modes: {basis: constrained, count: 1}
  - length: 0.7
    linear_density: 0.6
    flexural_rigidity: 1.2
    hub: {mass: 0.4, inertia: 1.0e-3}
    modes: {basis: unconstrained, count: 3, damping_ratio: 0.01}
payload: {mass: 0.05, inertia: 0.0}
initial: {theta: [0.0, 0.0]}
controller:
  type: inversion_feedforward
  rate: 1000             # Hz: the nominal is tabulated at the samples
  gains: scheduled       # (6.120)-(6.121); constant: (6.122)
  kp: [100.0, 100.0]     # 1/s^2: u0 = thdd_d + kd (thd_d - thd) + kp (th_d - th), (6.110)
  kd: [20.0, 20.0]       # 1/s
  reference: {type: quintic, to: [0.6, -0.8], start: 0.0, duration: 1.5}
sensors:
  - {name: forearm_strain, type: strain, link: 2, position: 0.02, half_thickness: 0.001}
simulate: {duration: 4.0, integrator: cvode_bdf, rtol: 1.0e-10, atol: 1.0e-12, output_rate: 500}
