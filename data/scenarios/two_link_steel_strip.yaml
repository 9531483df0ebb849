# A two-link arm of spring-steel strips (E = 200 GPa, 7850 kg/m^3) in a horizontal plane: a 0.5 m shoulder link
# of 30 mm x 4 mm and a 0.5 m forearm of 20 mm x 2 mm, an elbow motor (0.3 kg) at the shoulder link's tip and
# a 0.1 kg payload, moved by a digital joint PD at 500 Hz on the encoders (rates by backward difference) from
# (0, 0) to (0.8, -0.6) rad. The two-link scenario of the truth plant (flexrecord) and the diagnosis: the
# recorded torques tau1, tau2 are the PD's outputs. The elbow's kd is kept low on purpose: the elbow encoder
# measures theta2 from the shoulder link's deformed tip, whose rotation answers the elbow torque's reaction
# almost without inertia (Euler-Bernoulli, no stator inertia), so on the truth plant the sampled elbow loop
# goes unstable above kd2 ~ 0.15 N m s/rad (the 2 + 3-mode modal model stays stable far beyond).
name: two_link_steel_strip
links:
  - length: 0.5
    density: 7850.0
    area: 1.2e-4
    youngs_modulus: 200.0e9
    area_moment: 1.6e-10
    hub: {mass: 0.0, inertia: 2.0e-2}
    modes: {basis: constrained, count: 2, damping_ratio: 0.01}
  - length: 0.5
    density: 7850.0
    area: 4.0e-5
    youngs_modulus: 200.0e9
    area_moment: 1.3333e-11
    hub: {mass: 0.3, inertia: 5.0e-3}
    modes: {basis: unconstrained, count: 3, damping_ratio: 0.01}
payload: {mass: 0.1, inertia: 1.0e-5}
controller: {type: joint_pd, kp: [3.0, 0.8], kd: [1.3, 0.08], setpoint: [0.8, -0.6], rate: 500, derivative: backward_difference}
sensors:
  - {name: shoulder, type: joint_angle, joint: 1}
  - {name: elbow, type: joint_angle, joint: 2}
  - {name: strain1, type: strain, link: 1, position: 0.02, half_thickness: 0.001}
  - {name: strain2, type: strain, link: 2, position: 0.02, half_thickness: 0.001}
  - {name: tip_acc, type: tip_acceleration, link: 2}
simulate: {duration: 10.0, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 500}
