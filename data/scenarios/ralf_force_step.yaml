# Rocco-Book's force step (seed 001 sect. 5, Fig. 5): RALF at rest with its tip on the wall x = -3.6 m at
# (-3.6, 2.5) m under the force/position controller with the force loop open, then the force set point 50 N
# at t = 0. The initial state is that rest: the static equilibrium on the wall under the law's PD and gravity
# compensation (computed as in tests/unit/test_force_position.cpp; the rest force is 36.55 N). The seed's gains:
# position loops at 30 rad/s with damping 0.6 (K_P = 900 M_ii, K_D = 36 M_ii at the contact configuration),
# K_I^F = 30, the fast poles (14) at the open-loop frequencies with damping 0.6, designed on the wall; the PD
# reads the joint encoders (README "Contact": on the chord angles it is unstable).
name: ralf_force_step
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
  theta: [1.766540313372, 1.537975428765]
  delta: [-7.166250787896e-03, -6.111749403684e-04, -1.353494878368e-03, -2.718497736201e-04]
controller:
  type: force_position
  setpoint: [1.766146864520, 1.536916250047]   # q^M: the rigid inverse kinematics of the contact point, (18)
  bandwidth: 30.0          # omega_p [rad/s] of the position loops
  damping: 0.6
  force: [50.0]            # lambda_d [N]
  force_gain: 30.0         # K_I^F [1/s]
  fast: true               # false: the slow control only
  fast_damping: 0.6
  rate: 5000
contact:
  surfaces:
    - {name: wall, point: [-3.6, 2.5], normal: [1.0, 0.0], in_contact: true}
simulate: {duration: 1.5, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
