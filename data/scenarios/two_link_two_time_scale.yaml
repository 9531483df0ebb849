# Composite two-time-scale control (seed 000 (6.123)-(6.134)) on the two-link flexible forearm: the slow inverse
# dynamics of the equivalent rigid arm (6.132) along the quintic move of two_link_inversion.yaml, plus a fast
# stabilisation of the boundary layer (6.133) by pole placement at the end configuration. The joint error is O(eps),
# the manifold (6.129) taken along the reference,
# eps = 1/sqrt(K_m) (printed in the summary); tests/unit/test_two_time_scale.cpp scales EI to show it.
name: two_link_two_time_scale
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
  type: two_time_scale
  fast_damping: 0.7      # the fast subsystem (6.133): each mode at its own frequency with damping 0.7
  kp: [25.0, 25.0]       # 1/s^2: a = thdd_d + kd (thd_d - thd) + kp (th_d - th) for the rigid arm (6.132)
  kd: [10.0, 10.0]       # 1/s (kp 100, kd 20 is too fast for this forearm's 36 rad/s first mode: unstable)
  reference: {type: quintic, to: [0.6, -0.8], start: 0.0, duration: 1.5}
sensors:
  - {name: forearm_strain, type: strain, link: 2, position: 0.02, half_thickness: 0.001}
simulate: {duration: 4.0, integrator: cvode_bdf, rtol: 1.0e-10, atol: 1.0e-12, output_rate: 500}
