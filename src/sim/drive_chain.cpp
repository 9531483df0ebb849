#include "flexlink/sim/drive_chain.hpp"

#include <algorithm>
#include <cmath>

#include "flexlink/error.hpp"

namespace flexlink {
namespace {

// InputError "WHO …" for motor parameters that do not make a drive.
void check_motor(const MotorSpec& m, const std::string& who) {
  if (!std::isfinite(m.torque_constant)) throw InputError(who + "torque_constant must be finite");
  if (!(m.gear_ratio > 0.0) || !std::isfinite(m.gear_ratio)) throw InputError(who + "gear_ratio must be > 0");
  if (!(m.efficiency > 0.0) || m.efficiency > 1.0) throw InputError(who + "efficiency must be in (0, 1]");
  if (!(m.back_emf >= 0.0) || !(m.rotor_inertia >= 0.0) || !(m.current_limit >= 0.0) || !(m.voltage_limit >= 0.0) ||
      !(m.inductance >= 0.0) || !(m.current_lag >= 0.0))
    throw InputError(who + "back_emf, rotor_inertia, limits, inductance and current_lag must be >= 0");
  if (m.command == MotorCommand::Voltage && !(m.resistance > 0.0))
    throw InputError(who + "a voltage drive needs the armature resistance > 0 ohm");
}

}  // namespace

DriveChain::DriveChain(const Plant& plant) : plant_(&plant), n_(plant.joints()), nq_(plant.dofs()), nx_(2 * plant.dofs()) {
  act_.assign(n_, ActuatorSpec{});
  motor_.assign(n_, MotorSpec{});
  lag_index_.assign(n_, -1);
  motor_index_.assign(n_, -1);
  current_index_.assign(n_, -1);
  const std::vector<JointSpec>& joints = plant.arm().joints;
  for (int j = 0; j < n_ && j < static_cast<int>(joints.size()); ++j) {
    if (const MotorSpec& mo = motor_[j] = joints[j].motor; mo.active()) {
      const std::string who = "joints[" + std::to_string(j) + "].motor: ";
      check_motor(mo, who);
      if (const ActuatorSpec& a = joints[j].actuator; a.delay > 0.0 || a.lag > 0.0 || a.joint_stiffness > 0.0)
        throw InputError(who + "a motor and an actuator delay, lag or joint spring on one joint are not modelled together "
                               "(a current drive's loop lag is motor.current_lag; the amplifier's dead band is actuator.dead_zone)");
      if ((mo.command == MotorCommand::Current && mo.current_lag > 0.0) || (mo.command == MotorCommand::Voltage && mo.inductance > 0.0))
        current_index_[j] = nx_++;
      if (mo.current_limit > 0.0 && nonlinearity_.empty()) nonlinearity_ = "the motor's current limit is nonlinear";
    }
    const ActuatorSpec& a = act_[j] = joints[j].actuator;
    if (a.lag > 0.0) lag_index_[j] = nx_++;
    if (a.joint_stiffness > 0.0) {
      if (!(a.motor_inertia > 0.0)) throw InputError("joints[" + std::to_string(j) + "].actuator: joint_stiffness needs motor_inertia > 0");
      motor_index_[j] = nx_, nx_ += 2;
      if (a.backlash > 0.0 && nonlinearity_.empty()) nonlinearity_ = "the gearbox backlash is nonlinear";
    }
    if ((a.dead_zone > 0.0 || a.dead_zone_negative > 0.0) && nonlinearity_.empty()) nonlinearity_ = "the dead zone is nonlinear";
    if (a.delay != act_[0].delay)
      throw InputError("joints[" + std::to_string(j) + "].actuator.delay: every joint must have the same delay");
  }
  delay_ = act_.empty() ? 0.0 : act_[0].delay;
}

void DriveChain::initial_state(VecOut x) const {
  for (int j = 0; j < n_; ++j)
    if (const int m = motor_index_[j]; m >= 0)
      x(m) = plant_->joint_angle(j, x.head(nq_)), x(m + 1) = plant_->joint_rate(j, x.head(nq_), x.segment(nq_, nq_));
}

double DriveChain::encoder_angle(int j, const double* x) const {
  return motor_index_[j] >= 0 ? x[motor_index_[j]] : plant_->joint_angle(j, Eigen::Map<const Eigen::VectorXd>(x, nq_));
}

double DriveChain::encoder_rate(int j, const double* x) const {
  if (motor_index_[j] >= 0) return x[motor_index_[j] + 1];
  return plant_->joint_rate(j, Eigen::Map<const Eigen::VectorXd>(x, nq_), Eigen::Map<const Eigen::VectorXd>(x + nq_, nq_));
}

double DriveChain::spring(int j, const double* x) const {
  const double e = x[motor_index_[j]] - plant_->joint_angle(j, Eigen::Map<const Eigen::VectorXd>(x, nq_));
  const double half = 0.5 * act_[j].backlash;
  const double b = e > half ? e - half : (e < -half ? e + half : 0.0);
  return act_[j].joint_stiffness * b;
}

double DriveChain::drive(int j, const double* x, double u) const {
  const double a = lag_index_[j] >= 0 ? x[lag_index_[j]] : u;
  const double w = act_[j].dead_zone, wb = act_[j].dead_zone_below();
  return a > w ? a - w : (a < -wb ? a + wb : 0.0);
}

double DriveChain::motor_command(int j, double u) const {
  const double w = act_[j].dead_zone, wb = act_[j].dead_zone_below();
  if (!(w > 0.0) && !(wb > 0.0)) return u;
  return u > w ? u - w : (u < -wb ? u + wb : 0.0);
}

double DriveChain::current(int j, const double* x, double u) const {
  const MotorSpec& m = motor_[j];
  double i = 0.0;
  if (current_index_[j] >= 0) i = x[current_index_[j]];
  else if (m.command == MotorCommand::Current) i = motor_command(j, u);
  else i = (motor_command(j, u) - m.back_emf * m.gear_ratio * encoder_rate(j, x)) / m.resistance;  // (v − K_e N θ̇)/R
  const double lim = m.current_limit;
  return lim > 0.0 ? std::max(-lim, std::min(lim, i)) : i;
}

void DriveChain::joint_torques(const double* x, const VecRef& u, VecOut u_plant) const {
  for (int j = 0; j < n_; ++j)
    u_plant(j) = motor_[j].active() ? motor_[j].joint_torque_per_ampere() * current(j, x, u(j))
                                    : (motor_index_[j] >= 0 ? spring(j, x) : drive(j, x, u(j)));
}

void DriveChain::drive_rates(const double* x, const VecRef& u, double* xd) const {
  for (int j = 0; j < n_; ++j) {
    if (const int l = lag_index_[j]; l >= 0) xd[l] = (u(j) - x[l]) / act_[j].lag;  // T_a τ̇_a = u − τ_a
    if (const int c = current_index_[j]; c >= 0) {
      const MotorSpec& mo = motor_[j];
      if (mo.command == MotorCommand::Current) xd[c] = (motor_command(j, u(j)) - x[c]) / mo.current_lag;  // T_i i̇ = i_c − i
      else xd[c] = (motor_command(j, u(j)) - mo.resistance * x[c] - mo.back_emf * mo.gear_ratio * encoder_rate(j, x)) / mo.inductance;  // L i̇ = v − R i − K_e N θ̇
    }
    if (const int m = motor_index_[j]; m >= 0) {
      xd[m] = x[m + 1];  // J_m θ̈_m = drive − spring (the joint friction stays on the link side, in the plant)
      xd[m + 1] = (drive(j, x, u(j)) - spring(j, x)) / act_[j].motor_inertia;
    }
  }
}

void DriveChain::linear_model(const Eigen::MatrixXd& A_plant, const Eigen::MatrixXd& B_plant, Eigen::MatrixXd& A,
                              Eigen::MatrixXd& B) const {
  if (!nonlinearity_.empty()) throw InputError("the drive has no linear model: " + nonlinearity_);
  const int np = 2 * nq_, nd = nx_ - np;
  if (A_plant.rows() != np || A_plant.cols() != np || B_plant.rows() != np || B_plant.cols() != n_)
    throw InputError("DriveChain::linear_model: the plant's model must be (2 dofs × 2 dofs, 2 dofs × joints)");
  if (nd == 0 && std::none_of(motor_.begin(), motor_.end(), [](const MotorSpec& m) { return m.active(); })) {
    A = A_plant;  // every joint driven by its command directly
    B = B_plant;
    return;
  }
  // u_plant = C_x x + C_u u and the drive rows ẋ_d = D_x x + D_u u, read column by column (exact: they are linear)
  Eigen::MatrixXd Cx(n_, nx_), Cu(n_, n_), Dx(nd, nx_), Du(nd, n_);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nx_), xd = Eigen::VectorXd::Zero(nx_), u = Eigen::VectorXd::Zero(n_), t(n_);
  for (int i = 0; i < nx_ + n_; ++i) {
    x.setZero(), u.setZero();
    (i < nx_ ? x(i) : u(i - nx_)) = 1.0;
    joint_torques(x.data(), u, t);
    drive_rates(x.data(), u, xd.data());
    (i < nx_ ? Cx.col(i) : Cu.col(i - nx_)) = t;
    (i < nx_ ? Dx.col(i) : Du.col(i - nx_)) = xd.tail(nd);
  }
  A = Eigen::MatrixXd::Zero(nx_, nx_);
  A.topLeftCorner(np, np) = A_plant;
  A.topRows(np) += B_plant * Cx;
  A.bottomRows(nd) = Dx;
  B = Eigen::MatrixXd::Zero(nx_, n_);
  B.topRows(np) = B_plant * Cu;
  B.bottomRows(nd) = Du;
}

}  // namespace flexlink
