#include "flexlink/control/joint_pd.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "control/detail/gains.hpp"

namespace flexlink {
namespace {

const char* kWho = "controller 'joint_pd': ";

}  // namespace

JointPd::JointPd(JointPdGains gains) : gains_(std::move(gains)) {
  detail::check_rate(gains_.rate, kWho);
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
  kp_ = detail::per_joint(gains_.kp, n, kWho, "kp", false);
  kd_ = detail::per_joint(gains_.kd, n, kWho, "kd", false);
  setpoint_ = detail::per_joint(gains_.setpoint, n, kWho, "setpoint", true);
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

PdStability pd_stability(const Plant& plant, const std::vector<double>& kp) {
  const int n = plant.joints(), nq = plant.dofs();
  PdStability r;
  const Eigen::VectorXd k = detail::per_joint(kp, n, kWho, "kp", false);
  r.kp_min = k.minCoeff();
  const Eigen::MatrixXd Kdd = plant.stiffness_matrix().bottomRightCorner(nq - n, nq - n);
  r.k_min = nq > n ? Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Kdd + Kdd.transpose()), Eigen::EigenvaluesOnly)
                         .eigenvalues()
                         .minCoeff()
                   : std::numeric_limits<double>::infinity();
  if (plant.arm().gravity.norm() == 0.0) return r;
  auto norm_at = [&](const Eigen::VectorXd& theta) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
    q.head(n) = theta;
    double worst = gravity_jacobian(plant, q).operatorNorm();
    worst = std::max(worst, gravity_jacobian(plant, static_equilibrium(plant, theta)).operatorNorm());
    return worst;
  };
  const int grid = 24;
  Eigen::VectorXd theta(n);
  if (n <= 2) {
    const int count = n == 1 ? grid : grid * grid;
    for (int c = 0; c < count; ++c) {
      theta(0) = 2.0 * M_PI * (c % grid) / grid - M_PI;
      if (n == 2) theta(1) = 2.0 * M_PI * (c / grid) / grid - M_PI;
      r.alpha = std::max(r.alpha, norm_at(theta));
    }
  } else {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> turn(-M_PI, M_PI);
    for (int c = 0; c < 2000; ++c) {
      for (int j = 0; j < n; ++j) theta(j) = turn(rng);
      r.alpha = std::max(r.alpha, norm_at(theta));
    }
  }
  return r;
}

}  // namespace flexlink
