#pragma once
/// \file drive_chain.hpp
/// What lies between a joint's command u and the torque on its link, per joint either an actuator (ActuatorSpec:
/// delay → first-order lag → dead zone → gearbox spring with backlash to a motor inertia) or a DC motor (MotorSpec:
/// a current or voltage drive, its current loop's lag or the armature's inductance, the amplifier's dead band and
/// current limit). Its states follow (q, q̇) in the simulated state x. The one description of the drive: the
/// simulator's right-hand side and the exact discretisation (flexsim's and the diagnosis' replay, through
/// linear_model()) are built from it. Evaluation does not allocate.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "flexlink/dynamics/plant.hpp"

namespace flexlink {

class DriveChain {
 public:
  //! The chains of `plant`'s joints (arm().joints; a joint without a spec drives its link directly). InputError
  //! naming the joint for parameters that make no drive. `plant` must outlive the chain.
  explicit DriveChain(const Plant& plant);

  //! Size of the state x: 2 dofs + the drive states.
  int states() const { return nx_; }
  //! The open-loop input's delay d [s] (one for all joints): u reaches the chain at t + d.
  double delay() const { return delay_; }
  //! Joint j's motor (inactive when the command is its torque).
  const MotorSpec& motor(int j) const { return motor_[static_cast<std::size_t>(j)]; }
  //! "" when every chain is linear in (x, u) — no dead zone, backlash or motor limit —, else why it is not.
  const std::string& nonlinearity() const { return nonlinearity_; }

  //! The drive states of x (after its first 2 dofs, which hold q, q̇): every gearbox spring relaxed, the motor turning
  //! with its hub; armature currents 0.
  void initial_state(VecOut x) const;
  //! What joint j's encoder reads: the motor shaft's angle (rate) on a compliant joint, else the hub's.
  double encoder_angle(int j, const double* x) const;
  double encoder_rate(int j, const double* x) const;
  //! The torques reaching the joints (joints()) at state x under the command u (joints(): N m, or A or V on a motor).
  void joint_torques(const double* x, const VecRef& u, VecOut u_plant) const;
  //! The drive states' rates at (x, u) into xd[2 dofs …] (xd's head is not touched).
  void drive_rates(const double* x, const VecRef& u, double* xd) const;
  //! The whole state's ẋ = A x + B u from the plant's linear model ẋ_p = A_p x_p + B_p u_plant of x_p = (q, q̇)
  //! (linearize()): the chain's torques and rates read off joint_torques() and drive_rates() at unit states and
  //! commands, so there is no second description of it. Exact when nonlinearity() is "" (else InputError); without
  //! drive states and with direct drives (A, B) = (A_p, B_p).
  void linear_model(const Eigen::MatrixXd& A_plant, const Eigen::MatrixXd& B_plant, Eigen::MatrixXd& A,
                    Eigen::MatrixXd& B) const;

 private:
  double spring(int j, const double* x) const;      // gearbox spring k b(θ_m − θ), b the backlash's dead band
  double drive(int j, const double* x, double u) const;  // the lag state or u, through the dead zone
  double motor_command(int j, double u) const;      // a motor's command through the amplifier's dead band
  double current(int j, const double* x, double u) const;  // a motor's armature current, through its limit

  const Plant* plant_;
  int n_ = 0, nq_ = 0, nx_ = 0;
  double delay_ = 0.0;
  std::string nonlinearity_;
  std::vector<ActuatorSpec> act_;
  std::vector<MotorSpec> motor_;
  // per joint the state index of the lag τ_a, the motor (θ_m, θ̇_m) and the armature current, or -1
  std::vector<int> lag_index_, motor_index_, current_index_;
};

}  // namespace flexlink
