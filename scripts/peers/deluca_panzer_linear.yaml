# The De Luca-Panzer arm in the linear regime, flexlink's side of scripts/bench_peers.sh: the arm of
# ../shared/data/reference/geometrically-exact (hub 1.95e-3 kg m^2, link clamped to it, 0.117 kg tip mass, no
# gravity, damping or friction) under +-0.006274 N m bang-bang, 6 constrained modes, exact discretisation of
# the held torque (simulate.method auto), 30 s with the CSV at 100 Hz (the script also runs 3 s at 1 kHz for the
# error against the reference).
name: deluca_panzer_linear
gravity: [0.0, 0.0]
links:
  - length: 0.7
    linear_density: 2.975
    flexural_rigidity: 2.4507
    hub: {mass: 0.0, inertia: 1.95e-3}
    modes: {basis: constrained, count: 6}
payload: {mass: 0.117, inertia: 0.0}
input: {file: bang_bang_hundredth.csv, column: u, interpolation: zoh}
simulate: {duration: 30.0, output_rate: 100}
