# RALF (seed 001, Table 1; see ralf_rocco_book.yaml) at rest with its tip on the vertical wall x = -3.6 m at
# (x, y) = (-3.6, 2.5) m, sect. 5. The joint PD with gravity compensation aims 5 mm behind the wall, so the arm
# presses on it; the links start undeflected and ring against the wall (2 % modal damping here: the seed's model
# has none). flexsim writes contact, lambda1 (the normal force [N]) and gap1 [m]; flexmodes --contact lists the
# fast frequencies of (14) free and on the wall.
name: ralf_wall_contact
gravity: [0.0, -9.81]
links:
  - length: 3.048
    density: 2707.0          # kg/m^3
    area: 2.773e-3           # m^2
    youngs_modulus: 7.1e10   # Pa
    area_moment: 6.308e-6    # m^4
    modes: {basis: pinned_pinned, count: 2, damping_ratio: [0.02, 0.02]}
  - length: 3.048
    density: 2707.0
    area: 2.041e-3
    youngs_modulus: 7.1e10
    area_moment: 3.002e-6
    modes: {basis: pinned_pinned, count: 2, damping_ratio: [0.02, 0.02]}
initial: {theta: [1.7661468645, 1.5369162500]}   # the rigid inverse kinematics of (-3.6, 2.5), elbow up
# Set point: the rigid inverse kinematics of (-3.605, 2.5), 5 mm behind the wall.
controller: {type: joint_pd, kp: [3.0e5, 1.0e5], kd: [2.0e4, 5.0e3], setpoint: [1.7677669719, 1.5349762224],
             gravity_compensation: true}
contact:
  surfaces:
    - {name: wall, point: [-3.6, 2.5], normal: [1.0, 0.0], in_contact: true}
  method: partitioned        # or dae (the index-2 DAE on IDA)
simulate: {duration: 2.0, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
