#pragma once
/// \file controller.hpp
/// The control layer's one interface. A Controller turns what the arm measures into joint torques; the
/// simulator (flexlink/sim/simulate.hpp), the diagnosis' exact-discretisation replay and the truth plant all
/// drive it the same way:
///   reset(plant) before t = 0, then update(measurement, tau) — for a sampled controller once per sample
///   k/rate() in time order, its torque held until the next sample (zero-order hold); for a continuous one
///   (rate() == 0) inside the right-hand side, where it must be a pure function of the measurement.
/// A controller declares what it reads (reads()); a host refuses one that reads a signal it does not measure
/// (check_controller()). clone() gives each diagnosis thread a controller of its own.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "flexlink/dynamics/plant.hpp"

namespace flexlink {

//! The signals a controller reads.
struct ControllerReads {
  bool joint_angles = false;  //!< each joint's encoder angle (its joint_angle sensor's gain and bias applied)
  bool joint_rates = false;   //!< each joint's rate
  bool full_state = false;    //!< the model's q, q̇ (state feedback: a simulation has it, a real arm does not)
  bool contact_forces = false;  //!< the normal force on each contact surface (a force sensor; contact runs only)
  std::vector<std::string> sensors;  //!< named sensor channels (sensor_columns() of the setup), in this order
};

//! One sample of the arm as a controller sees it. The host sizes every vector before the first update and
//! fills those the controller reads (the others may hold anything).
struct Measurement {
  double t = 0.0;              //!< [s]
  Eigen::VectorXd joint_angle; //!< θ_j as its encoder reads it [rad] (joints)
  Eigen::VectorXd joint_rate;  //!< θ̇_j [rad/s] (joints)
  Eigen::VectorXd sensors;     //!< the channels of ControllerReads::sensors, in that order
  Eigen::VectorXd q, qd;       //!< the model's state (dofs each), when ControllerReads::full_state
  Eigen::VectorXd contact_force;  //!< λ_k per contact surface [N] (ContactSpec order), 0 off it; when contact_forces
};

class Controller {
 public:
  virtual ~Controller() = default;
  //! The name used in messages and summaries, e.g. "joint_pd".
  virtual std::string name() const = 0;
  //! Sampling rate [Hz] of a digital controller: it is updated at t_k = k/rate, k = 0, 1, … and its torque
  //! held in between (zero-order hold); 0 for a continuous-time law.
  virtual double rate() const = 0;
  //! What update() reads.
  virtual ControllerReads reads() const = 0;
  //! Prepares a run on `plant` (checks sizes, precomputes, clears the controller's memory). InputError, naming
  //! the controller, for gains that do not fit the plant.
  virtual void reset(const Plant& plant) = 0;
  //! The joint torques `tau` (joints) for measurement `m`. Must not allocate.
  virtual void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) = 0;
  //! An independent copy (same parameters; its memory is cleared by the next reset()).
  virtual std::unique_ptr<Controller> clone() const = 0;
  //! One phrase for a summary, e.g. "joint PD (kp 1, kd 0.5, setpoint 0.5 rad, sampled at 1000 Hz)".
  virtual std::string describe() const { return name(); }
};

//! A host's check before reset(): the rate is finite and ≥ 0, and every signal `c` reads is measured —
//! its sensor channels are among `measured_channels`, the full state only where `full_state_available`, and the contact
//! forces only where the host has `contact_surfaces` > 0.
//! InputError "controller 'NAME': …" otherwise.
void check_controller(const Controller& c, const std::vector<std::string>& measured_channels,
                      bool full_state_available = true, int contact_surfaces = 0);

//! Sizes `m`'s vectors for `plant` and `c`'s sensor channels.
void size_measurement(const Controller& c, const Plant& plant, Measurement& m);

}  // namespace flexlink
