#pragma once
/// \file sensors.hpp
/// Reading the scenario's sensors off a state: the one implementation the simulator and the diagnosis'
/// exact replay share (DESIGN.md's sensor conventions: strain ε = −h w''(x) on the +y surface, the tip's
/// absolute acceleration along its normal, kinematic; each reading through its gain and bias).

#include <string>
#include <vector>

#include "flexlink/dynamics/plant.hpp"
#include "flexlink/sim/setup.hpp"

namespace flexlink {

//! The channel names the sensors produce (NAME, or NAME_x and NAME_y for tip_position).
std::vector<std::string> sensor_columns(const std::vector<SensorSpec>& sensors);

//! True when a tip accelerometer is among the sensors (read_sensors() then needs q̈).
bool reads_acceleration(const std::vector<SensorSpec>& sensors);

//! Every channel (sensor_columns() order) into `out` at state (q, q̇): a joint_angle sensor reads
//! `encoder_angle(joint)` (the motor shaft's on a compliant joint, else the hub's), a tip_acceleration sensor
//! uses `qdd` (the accelerations under the torque in force; ignored when reads_acceleration() is false).
//! Allocation-free.
void read_sensors(const Plant& plant, const std::vector<SensorSpec>& sensors, const VecRef& q, const VecRef& qd,
                  const VecRef& encoder_angle, const VecRef& qdd, double* out);

}  // namespace flexlink
