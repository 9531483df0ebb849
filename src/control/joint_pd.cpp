#include "flexlink/control/joint_pd.hpp"

#include <cmath>
#include <sstream>

#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"

namespace flexlink {
namespace {

const char* kWho = "controller 'joint_pd': ";

// One value per joint: n given, one for all, or none (zeros) where `optional`.
Eigen::VectorXd per_joint(const std::vector<double>& v, int n, const char* what, bool optional) {
  if (v.empty() && optional) return Eigen::VectorXd::Zero(n);
  if (v.size() == 1) return Eigen::VectorXd::Constant(n, v[0]);
  if (static_cast<int>(v.size()) != n)
    throw InputError(std::string(kWho) + what + " has " + std::to_string(v.size()) + " values for " + std::to_string(n) +
                     (n == 1 ? " joint" : " joints"));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

}  // namespace

JointPd::JointPd(JointPdGains gains) : gains_(std::move(gains)) {
  if (!std::isfinite(gains_.rate) || gains_.rate < 0.0)
    throw InputError(std::string(kWho) + "rate must be > 0 Hz (or 0 for a continuous law), got " + std::to_string(gains_.rate));
  if (gains_.backward_difference && !(gains_.rate > 0.0))
    throw InputError(std::string(kWho) + "backward_difference needs a sampled controller (rate > 0)");
  if (gains_.gravity_compensation && gains_.reference)
    throw InputError(std::string(kWho) + "gravity_compensation needs a constant set point (no trajectory)");
}

ControllerReads JointPd::reads() const {
  ControllerReads r;
  r.joint_angles = true;
  r.joint_rates = !gains_.backward_difference;
  return r;
}

void JointPd::reset(const Plant& plant) {
  const int n = plant.joints();
  kp_ = per_joint(gains_.kp, n, "kp", false);
  kd_ = per_joint(gains_.kd, n, "kd", false);
  setpoint_ = per_joint(gains_.setpoint, n, "setpoint", true);
  u_gravity_ = Eigen::VectorXd::Zero(n);
  if (gains_.gravity_compensation)
    u_gravity_ = equilibrium_gravity_torque(plant, std::vector<double>(setpoint_.data(), setpoint_.data() + n));
  ref_theta_ = ref_rate_ = previous_angle_ = Eigen::VectorXd::Zero(n);
  first_sample_ = true;
}

void JointPd::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  if (gains_.reference) gains_.reference(m.t, ref_theta_, ref_rate_);
  for (Eigen::Index j = 0; j < kp_.size(); ++j) {
    const double th_d = gains_.reference ? ref_theta_(j) : setpoint_(j);
    const double thd_d = gains_.reference ? ref_rate_(j) : 0.0;
    const double angle = m.joint_angle(j);
    const double rate = !gains_.backward_difference ? m.joint_rate(j)
                        : first_sample_             ? 0.0
                                                    : (angle - previous_angle_(j)) * gains_.rate;
    previous_angle_(j) = angle;
    tau(j) = kp_(j) * (th_d - angle) + kd_(j) * (thd_d - rate) + u_gravity_(j);  // (6.85)
  }
  first_sample_ = false;
}

std::string JointPd::describe() const {
  std::ostringstream o;
  o.precision(4);
  auto first = [](const std::vector<double>& v) { return v.empty() ? 0.0 : v[0]; };
  o << "joint PD (kp " << first(gains_.kp) << ", kd " << first(gains_.kd) << ", setpoint " << first(gains_.setpoint) << " rad";
  if (gains_.rate > 0.0) o << ", sampled at " << gains_.rate << " Hz";
  o << ")";
  return o.str();
}

}  // namespace flexlink
