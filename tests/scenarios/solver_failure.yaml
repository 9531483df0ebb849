# A run that fails while simulating: CVODE is allowed 5 internal steps between outputs.
# flexsim must exit 1, name the simulated time, and write no CSV.
name: solver_failure
links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 3}}
payload: {mass: 0.117}
input: {type: step, amplitude: 0.5}
simulate: {duration: 1.0, output_rate: 10, max_steps: 5, method: cvode}  # the linear plant would be advanced exactly
