# Feliu, Rattan & Brown (1992), seed 002 sect. 6: a massless music-wire beam (d = 0.047 in,
# E = 30e6 psi, so EI = 0.0206223 N m^2) carrying two masses of 0.121 lb at 6 in and 12 in, on a
# direct-drive DC motor (Inland; J = 0.005529 lb in s^2, V = 0.01216 lb in s/rad, Coulomb CF = 0.132 A * 2.184 lb in/A).
# Converted to SI: 1 in = 0.0254 m, 1 lb = 0.45359237 kg, 1 lb in = 0.112984829 N m.
# Poles 6.014 and 40.0116 rad/s; tip zero +-35.683 rad/s (non-minimum phase), mid-mass zero +-j sqrt(106.1).
# Seed 002 sect. 4.1/6.4: the tip follows Feliu's quasi-parabolic profile (0.2 rad, A = 7.875 rad/s^2,
# C = 8648.646 rad/s^4) through the Wiener-optimal realisable reference; the motor angle Gn^ Pp (38) is the
# command, tracked by a stiff joint PD standing in for the inner motor loop (seed 002 assumes transfer 1).
name: feliu_wiener_1992
links:
  - length: 0.3048
    linear_density: 0.0           # massless beam (seed 002's model)
    flexural_rigidity: 0.020622268
    hub: {mass: 0.0, inertia: 6.2469e-4}
    point_masses:
      - {position: 0.1524, mass: 0.054884677}
      - {position: 0.3048, mass: 0.054884677}
    modes: {basis: lumped, count: 2, damping_ratio: 0.0}
joints:
  - {friction: {viscous: 1.37389e-3, coulomb: 0.0325722, coulomb_velocity: 0.01}}
controller: {type: joint_pd, kp: [2000.0], kd: [2.0], setpoint: [0.0]}  # the inner motor loop
trajectory: {type: wiener_feedforward, displacement: [0.2], acceleration: 7.875, snap: 8648.646}
sensors:
  - {name: motor, type: joint_angle, joint: 1}
  - {name: tip_pos, type: tip_position, link: 1}
simulate: {duration: 2.0, integrator: cvode_bdf, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
