# The RALF wall scenario with the wall moved to x = -10 m, beyond the 6.1 m arm: a note in the summary, no hang.
name: contact_out_of_reach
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
    - {name: wall, point: [-10.0, 2.5], normal: [1.0, 0.0]}
  method: partitioned        # or dae (the index-2 DAE on IDA)
simulate: {duration: 0.05, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
