# Feliu, Rattan & Brown (1992), seed 002 sect. 4 and 6.3-6.4: the nested loop on the two-mass music-wire arm
# (see feliu_two_mass_1992.yaml for the arm). The tip goes from -0.1 to 0.1 rad along the quasi-parabolic profile.
# Inner loop: the motor position at 3 ms, ω_n 100 rad/s, ζ 0.8 (the 50 ms step of sect. 6.3), with the Coulomb
# (C_F/K = 0.132 A = 0.0326 N m) and coupling-torque (15) compensations; its output is the motor current, K = 2.184
# lb in/A = 0.24676 N m/A, limited at 4.12 A by the amplifier. Outer loop at 6 ms: the Wiener feedforward (38) plus
# the LQ gains (40) on the mass angles the camera measures (point_angle sensors).
name: feliu_nested_loop_1992
links:
  - length: 0.3048
    linear_density: 0.0           # massless beam (seed 002's model)
    flexural_rigidity: 0.020622268
    hub: {mass: 0.0, inertia: 6.2469e-4}   # the direct-drive motor's J = 0.005529 lb in s^2
    point_masses:
      - {position: 0.1524, mass: 0.054884677}
      - {position: 0.3048, mass: 0.054884677}
    modes: {basis: lumped, count: 2, damping_ratio: 0.0}
joints:
  - friction: {viscous: 1.37389e-3, coulomb: 0.0325722, coulomb_velocity: 0.01}   # V, C_F of (14)
    motor: {torque_constant: 0.246758866, command: current, current_limit: 4.12}  # direct drive: N = 1, J in hub.inertia
initial: {theta: [-0.1]}
controller:
  type: nested_loop
  masses: [mid, tip]
  profile: {displacement: 0.2, acceleration: 7.875, snap: 8648.646}
  rate: 333.3333333333333     # Hz: the inner loop's 3 ms
  outer_every: 2              # the outer loop's 6 ms
  bandwidth: 100.0            # rad/s
  damping: 0.8
  coulomb: 0.0325722          # N m
  q: [1, 2, 0, 0]             # (40): the tip weighted twice
  r: 1
sensors:
  - {name: motor, type: joint_angle, joint: 1}
  - {name: mid, type: point_angle, link: 1, position: 0.1524}
  - {name: tip, type: point_angle, link: 1, position: 0.3048}
simulate: {duration: 1.5, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
