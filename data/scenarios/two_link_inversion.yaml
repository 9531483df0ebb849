# Joint tracking by inversion (seed 000 sect. 6.4.1, (6.104)-(6.110)) on the two-link flexible forearm of
# two_link_flexible_forearm.yaml: a quintic move of both joints (0, 0) -> (0.6, -0.8) rad in 1.5 s, the law
# evaluated continuously on the model's full state. The joints follow the reference exactly (to the integrator's
# error; tests/unit/test_inversion.cpp asserts < 1e-6 rad) while the forearm's deflection stays bounded: the zero
# dynamics (6.111) of the joint output is asymptotically stable (Lemma 6.1).
name: two_link_inversion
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
  type: inversion
  kp: [100.0, 100.0]     # 1/s^2: u0 = thdd_d + kd (thd_d - thd) + kp (th_d - th), (6.110)
  kd: [20.0, 20.0]       # 1/s
  reference: {type: quintic, to: [0.6, -0.8], start: 0.0, duration: 1.5}
sensors:
  - {name: forearm_strain, type: strain, link: 2, position: 0.02, half_thickness: 0.001}
simulate: {duration: 4.0, integrator: cvode_bdf, rtol: 1.0e-10, atol: 1.0e-12, output_rate: 500}
