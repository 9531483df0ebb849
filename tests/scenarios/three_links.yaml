# Three links: flexsim simulates them (MultilinkPlant); flexrecord's truth plant models one or two links and
# must exit 2 with one line saying so, writing no file.
name: three_links
links:
  - {length: 0.3, linear_density: 1.0, flexural_rigidity: 20.0, hub: {inertia: 1.0e-2}, modes: {basis: constrained, count: 1}}
  - {length: 0.3, linear_density: 1.0, flexural_rigidity: 20.0, hub: {mass: 0.2, inertia: 1.0e-3}, modes: {basis: constrained, count: 1}}
  - {length: 0.3, linear_density: 1.0, flexural_rigidity: 20.0, hub: {mass: 0.2, inertia: 1.0e-3}, modes: {basis: constrained, count: 1}}
input: {type: step, amplitude: [0.1, 0.0, 0.0]}
simulate: {duration: 0.1, output_rate: 100}
