# Nonlinear output regulation (seed 000 sect. 6.5.2, (6.143)-(6.149)) of the De Luca-Panzer arm's tip angle, the output
# whose inverse is unstable (tip zero +20.20 rad/s): the tip goes 0.5 rad in 1 s and comes back half a period later,
# forever. π of (6.147) is the bounded deflection along that motion (its value at a move's start is the frequency-
# inversion plan's initial state); u = u_d (6.148) + the PD-only F of (6.149) on the hub. The arm starts at rest at the
# origin, off the bounded reference state, and the tip converges onto y_d within the first period.
name: deluca_panzer_regulator
gravity: [0.0, 0.0]
links:
  - length: 0.7                # m
    linear_density: 2.975      # kg/m
    flexural_rigidity: 2.4507  # N m^2
    hub: {mass: 0.0, inertia: 1.95e-3}
    modes: {basis: unconstrained, count: 3, damping_ratio: [0.02, 0.02, 0.02]}
payload: {mass: 0.117, inertia: 0.0}
joints:
  - {friction: {viscous: 0.0, coulomb: 0.0}}
controller:
  type: nonlinear_regulator
  output: tip
  degree: 1                    # the model is linear: degree 1 is exact
  reference: {type: go_and_return, displacement: [0.5], duration: 1.0, period: 4.0, start: 0.0, order: 6, harmonics: 80}
  feedback: joint_pd
  kp: [10.0]                   # N m/rad
  kd: [2.0]                    # N m s/rad
  rate: 1000                   # Hz
sensors:
  - {name: hub_angle, type: joint_angle, joint: 1}
  - {name: tip_acc, type: tip_acceleration, link: 1}
simulate: {duration: 8.0, rtol: 1.0e-9, atol: 1.0e-11, output_rate: 200}
