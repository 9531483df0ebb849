# expect: contact.method 14
name: deluca_panzer_2008
links:
  - length: 0.7
    linear_density: 2.975
    flexural_rigidity: 2.4507
    hub: {mass: 0.0, inertia: 1.95e-3}
    modes: {basis: unconstrained, count: 3, damping_ratio: [0.01, 0.01, 0.01]}
payload: {mass: 0.117, inertia: 0.0}
simulate: {duration: 2.0, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
contact:
  surfaces:
    - {name: wall, point: [0.7, 0.0], normal: [-1.0, 0.0]}
  method: penalty
