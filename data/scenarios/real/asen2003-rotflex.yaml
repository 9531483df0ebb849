# recording: ../../../../shared/data/real/asen2003-rotflex/flexarm_K1_6.csv
# Quanser SRV02 with the flexible "ruler" link and tip mass, CU Boulder ASEN 2003 Lab 6 (../shared/data/real/
# asen2003-rotflex/README.md), the run flexarm_K1_6: hub P loop v = 6 (theta_ref - theta) V, reference a ±0.1 rad
# square wave read from the recording's own theta_ref column. Built from the lab's parameters, not fitted:
#   motor Km = 0.0107 N m/A = V s/rad, Rm = 3.29 ohm, Kg = 48.4 (voltage drive: back-EMF damping Kg² Km²/Rm =
#   0.0815 N m s/rad), hub inertia J_hub = 0.002 kg m^2 (the lab's, rotor included); link L = 0.45 m, 0.06 kg
#   (uniform), tip mass 0.05 kg; EI = K_arm L/3 = 1.81 * 0.45 / 3 = 0.2715 N m^2 (the lab's lumped torsional
#   spring K_arm = 1.81 N m/rad read as a cantilever's static tip-load stiffness 3EI/L per L^2). No friction, no
#   saturation, no damping: the lab model's assumptions. Sensors as logged: hub encoder and the strain-gauge tip
#   deflection in m, both rounded to 3 decimals.
name: asen2003-rotflex
links:
  - length: 0.45
    linear_density: 0.1333333333
    flexural_rigidity: 0.2715
    hub: {mass: 0.0, inertia: 0.002}
    modes: {basis: unconstrained, count: 2, damping_ratio: [0.0, 0.0]}
payload: {mass: 0.05, inertia: 0.0}
joints:
  - motor: {torque_constant: 0.0107, back_emf: 0.0107, resistance: 3.29, gear_ratio: 48.4, command: voltage}
initial: {theta: [-0.096]}
controller:
  type: rig_feedback
  gains_per_joint: [[6.0, 0.0, 0.0, 0.0]]   # K1 V/rad (the run's K2..K4 are 0)
  rate: 1000
  reference: {file: ../../../../shared/data/real/asen2003-rotflex/flexarm_K1_6.csv, column: theta_ref}
sensors:
  - {name: theta, type: joint_angle, resolution: 0.001}
  - {name: tip_defl, type: deflection, half_thickness: 0.0008, unit: m, resolution: 0.001}
simulate: {duration: 9.999, rtol: 1.0e-8, atol: 1.0e-10, output_rate: 1000}
