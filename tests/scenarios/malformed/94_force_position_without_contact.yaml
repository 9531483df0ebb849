# expect: controller 20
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
simulate: {duration: 1.5, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
