# End-effector regulation under gravity (seed 000 (6.98)) on the vertical two-link arm of vertical_two_link.yaml:
# the hub angles that put the tip of the statically deflected arm at p_d = (0.55, 0.6) m, then the joint PD with
# gravity compensation (6.85)-(6.86) holding them. Gains kp = 100 N m/rad satisfy (6.87) here (alpha of (6.83) is
# 55 N m/rad); the tip settles at p_d to 1e-6 m (tests/unit/test_tip_regulation.cpp), where the rigid arm's
# inverse kinematics would leave it sagging by millimetres.
name: vertical_tip_regulation
gravity: [0.0, -9.81]
links:
  - length: 0.5
    density: 2700.0
    area: 1.0e-4
    youngs_modulus: 70.0e9
    area_moment: 1.333e-10
    hub: {mass: 0.5, inertia: 2.0e-3}
    modes: {basis: constrained, count: 2, damping_ratio: 0.03}
  - length: 0.5
    density: 2700.0
    area: 1.0e-4
    youngs_modulus: 70.0e9
    area_moment: 1.333e-10
    hub: {mass: 0.3, inertia: 1.0e-3}
    modes: {basis: constrained, count: 2, damping_ratio: 0.03}
payload: {mass: 0.2, inertia: 1.0e-4}
initial: {theta: [0.0, 0.0]}
controller: {type: tip_regulation, tip: [0.55, 0.6], kp: [100.0, 100.0], kd: [8.0, 3.0], elbow: negative}
sensors:
  - {name: tip_pos, type: tip_position, link: 2}
simulate: {duration: 40.0, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 20}
