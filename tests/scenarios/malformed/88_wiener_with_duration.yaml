# expect: trajectory.duration 13
name: feliu_wiener_1992
links:
  - length: 0.3048
    linear_density: 0.0
    flexural_rigidity: 0.020622268
    hub: {mass: 0.0, inertia: 6.2469e-4}
    point_masses:
      - {position: 0.1524, mass: 0.054884677}
      - {position: 0.3048, mass: 0.054884677}
    modes: {basis: lumped, count: 2}
controller: {type: joint_pd, kp: [2000.0], kd: [2.0], setpoint: [0.0]}
trajectory: {type: wiener_feedforward, displacement: [0.2], acceleration: 7.875, snap: 8648.646, duration: 1.0}
