# Rocco-Book's force step (seed 001 sect. 5, Figs. 5-6) with the seed's own position coordinates: the PD of the
# force/position controller reads the pinned-pinned model's chord angles q_r, not the joint encoders. On them the
# slow control alone is unstable (Fig. 6: set `fast: false` and the tip leaves the wall), and so is the fast law
# placed on the boundary layer (14) as printed; placed on the fast subsystem under the slow PD
# (`fast_model: slow_loop_closed`, README "Contact") the 50 N step settles with Fig. 5's inverse start.
# q^M is the rigid inverse kinematics of (-3.6014, 2.5) m, 1.4 mm into the wall: on the chord angles the tip is the
# chord's end, so q^M on the wall would leave no rest force. The initial state is the rest under the law's PD and
# gravity compensation (computed as in tests/unit/test_force_position.cpp; the rest force is 31.8 N).
name: ralf_force_step_chord
gravity: [0.0, -9.81]
links:
  - length: 3.048
    density: 2707.0          # kg/m^3
    area: 2.773e-3           # m^2
    youngs_modulus: 7.1e10   # Pa
    area_moment: 6.308e-6    # m^4
    modes: {basis: pinned_pinned, count: 2}
  - length: 3.048
    density: 2707.0
    area: 2.041e-3
    youngs_modulus: 7.1e10
    area_moment: 3.002e-6
    modes: {basis: pinned_pinned, count: 2}
initial:
  theta: [1.766290097055, 1.536706526925]
  delta: [-7.230037442215e-03, -6.371280877345e-04, -1.333377401920e-03, -2.693606291528e-04]
controller:
  type: force_position
  setpoint: [1.766600475081, 1.536373326886]   # q^M, 1.4 mm into the wall
  bandwidth: 30.0          # omega_p [rad/s] of the position loops
  damping: 0.6
  force: [50.0]            # lambda_d [N]
  force_gain: 30.0         # K_I^F [1/s]
  fast: true               # false: the slow control only (Fig. 6)
  fast_damping: 0.6
  fast_model: slow_loop_closed   # boundary_layer: the fast law on (14), unstable here too
  position_feedback: chord_angles
  rate: 5000
contact:
  surfaces:
    - {name: wall, point: [-3.6, 2.5], normal: [1.0, 0.0], in_contact: true}
simulate: {duration: 1.5, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
