#!/usr/bin/env bash
# Regenerates the proof recordings of flexdiag (issue #6) on the truth plant with fixed seeds.
# Usage: data/recordings/make_recordings.sh [path/to/flexrecord]   (default: build/apps/flexrecord)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
rec="${1:-../../build/apps/flexrecord}"
make() {  # make NOMINAL OUT SEED [EFFECT ...]
  local nominal=$1 out=$2 seed=$3; shift 3
  local args=()
  for e in "$@"; do args+=(--effect "$e"); done
  "$rec" "$nominal" "${args[@]}" --seed "$seed" --quiet -o "$out"
}
# open loop: rigid bang-bang moves with rests (open_input.csv), 10 s at 500 Hz
make nominal_open.yaml open_clean.csv 1
make nominal_open.yaml open_coulomb_friction.csv 3 coulomb_friction:torque=0.002
make nominal_open.yaml open_payload_mass.csv 3 payload_mass:mass=0.015
make nominal_open.yaml open_structural_damping.csv 3 structural_damping:ratio=0.02
make nominal_open.yaml open_actuator_lag.csv 3 actuator_lag:time_constant=0.01
make nominal_open.yaml open_joint_compliance.csv 3 joint_compliance:stiffness=20
make nominal_open.yaml open_stiffness_error.csv 3 stiffness_error:factor=0.95
make nominal_open.yaml open_sensor_gain.csv 3 sensor_gain:sensor=hub_angle,gain=1.04
make nominal_open.yaml open_gravity.csv 3 gravity:tilt=0.003
make nominal_open.yaml open_coulomb_payload.csv 3 coulomb_friction:torque=0.002 payload_mass:mass=0.015
# unmodelled_mode: a clean truth recording, diagnosed against nominal_open_3modes.yaml (3 of the 5 modes)
make nominal_open.yaml open_unmodelled_mode.csv 4
# multiple shooting: torque pulses that leave the hub coasting (drift_input.csv, checked in: four 0.3 s
# pulses of 0.1, -0.06, 0.08, -0.1 N m starting at 0.5, 3, 5.5, 8 s, with 15 ms linear ramps; 10 s at 500 Hz)
make nominal_drift.yaml drift_clean.csv 7
make nominal_drift.yaml drift_coulomb_friction.csv 6 coulomb_friction:torque=0.002
# closed loop: a digital PD moves the hub from 0 to 0.8 rad (the recorded torque is the PD's), 8 s at 500 Hz
make nominal_closed.yaml closed_clean.csv 2
make nominal_closed.yaml closed_coulomb_friction.csv 3 coulomb_friction:torque=0.004
make nominal_closed.yaml closed_actuator_lag.csv 3 actuator_lag:time_constant=0.01
make nominal_closed.yaml closed_payload_mass.csv 3 payload_mass:mass=0.015
make nominal_closed.yaml closed_stiffness_error.csv 3 stiffness_error:factor=0.95
make nominal_closed.yaml closed_gravity.csv 3 gravity:tilt=0.003
# two links: the steel-strip rig's digital PD move (the recorded torques are the PD's), 10 s at 500 Hz
make ../scenarios/two_link_steel_strip.yaml two_link_payload_mass.csv 1 payload_mass:mass=0.05
