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

//! What a point_angle sensor reads: the angle of the point at x on `link` (0-based) about that link's joint, to first
//! order in the deflection as the model's kinematics are, α + w(x)/x (α the link's base-frame angle; Feliu's
//! θ_i = ŷ(x_i)/x_i of (13)). The atan2 of the point's model position would shorten a deflected beam by (w/x)³/3 —
//! 0.02 rad at the 0.4 rad of a motor step against a held tip. The truth plant's camera reads atan2 of its
//! geometrically exact position.
double point_angle(const Plant& plant, PlantWorkspace& ws, int link, double x, const VecRef& q);

//! What a deflection sensor (SensorKind::Deflection) reads for the link's curvature w''(x) at its gauge: the strain
//! h w'' times its calibration (rad per strain; ℓ/(3h) by default, the static cantilever's tip angle per base strain —
//! Quanser's FLEXGAGE 106.04 rad/strain for ℓ = 0.202 m, h = 0.635 mm), in metres at the tip when asked.
double strain_deflection(const SensorSpec& s, double length, double curvature);

//! What a controller's encoders read: joint j's angle and rate through its joint_angle sensor's calibration, gain · θ +
//! bias and gain · θ̇ (1 and 0 for a joint without one) — what read_sensors() records for that sensor, unrounded.
class EncoderCalibration {
 public:
  //! InputError "sensor 'NAME': joint/link J out of range" for a sensor outside the arm's 1..joints.
  EncoderCalibration(const std::vector<SensorSpec>& sensors, int joints);
  double angle(int joint, double true_angle) const { return gain_[static_cast<std::size_t>(joint)] * true_angle + bias_[static_cast<std::size_t>(joint)]; }
  double rate(int joint, double true_rate) const { return gain_[static_cast<std::size_t>(joint)] * true_rate; }

 private:
  std::vector<double> gain_, bias_;  // per joint (0-based)
};

//! Every channel (sensor_columns() order) into `out` at state (q, q̇): a joint_angle sensor reads
//! `encoder_angle(joint)` (the motor shaft's on a compliant joint, else the hub's), a tip_acceleration sensor
//! uses `qdd` (the accelerations under the torque in force; ignored when reads_acceleration() is false).
//! Allocation-free; evaluates `plant` in `ws`.
void read_sensors(const Plant& plant, PlantWorkspace& ws, const std::vector<SensorSpec>& sensors, const VecRef& q, const VecRef& qd,
                  const VecRef& encoder_angle, const VecRef& qdd, double* out);

}  // namespace flexlink
