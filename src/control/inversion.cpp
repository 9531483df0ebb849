#include "flexlink/control/inversion.hpp"

#include <cmath>
#include <sstream>

#include "flexlink/error.hpp"
#include "control/detail/gains.hpp"
#include "control/detail/outputs.hpp"

namespace flexlink {

// ---- Inversion (6.104)-(6.110) ---------------------------------------------------------------------------------

Inversion::Inversion(InversionGains gains) : gains_(std::move(gains)) { detail::check_rate(gains_.rate, "controller 'inversion': "); }

ControllerReads Inversion::reads() const {
  ControllerReads r;
  r.full_state = true;
  return r;
}

void Inversion::reset(const Plant& plant) {
  const std::string who = "controller 'inversion': ";
  model_ = gains_.model ? gains_.model.get() : &plant;
  ws_ = WorkspaceHandle(*model_);
  const int n = model_->joints(), nq = model_->dofs();
  if (model_->joints() != plant.joints() || model_->dofs() != plant.dofs())
    throw InputError(who + "its model has " + std::to_string(nq) + " coordinates, the arm " + std::to_string(plant.dofs()));
  kp_ = detail::per_joint(gains_.kp, n, who, "kp", false);
  kd_ = detail::per_joint(gains_.kd, n, who, "kd", false);
  setpoint_ = detail::per_joint(gains_.setpoint, n, who, "setpoint", true);
  if (gains_.output == InversionOutput::Tip && n != 1)
    throw InputError(who + "the tip output is defined for one link (the tip angle θ + w(ℓ)/ℓ)");
  C_ = gains_.output == InversionOutput::Tip ? detail::tip_output_matrix(*model_) : detail::encoder_output_matrix(*model_);
  G_ = Eigen::MatrixXd::Zero(nq, n);
  CG_ = Eigen::MatrixXd::Zero(n, n);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(n);
  y_d_ = yd_d_ = ydd_d_ = y_ = ydot_ = u0_ = unit_ = Eigen::VectorXd::Zero(n);
  qdd0_ = qdd_ = Eigen::VectorXd::Zero(nq);
}

void Inversion::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  const Eigen::Index n = kp_.size();
  if (gains_.reference) {
    gains_.reference(m.t, y_d_, yd_d_, ydd_d_);
  } else {
    y_d_ = setpoint_;
    yd_d_.setZero();
    ydd_d_.setZero();
  }
  // q̈ = q̈₀ + G u: the accelerations at zero torque and the response to each unit joint torque
  unit_.setZero();
  model_->forward_dynamics(*ws_, m.q, m.qd, unit_, qdd0_);
  for (Eigen::Index j = 0; j < n; ++j) {
    unit_(j) = 1.0;
    model_->forward_dynamics(*ws_, m.q, m.qd, unit_, qdd_);
    G_.col(j) = qdd_ - qdd0_;
    unit_(j) = 0.0;
  }
  CG_.noalias() = C_ * G_;
  lu_.compute(CG_);
  // u₀ of (6.110), then u = (C G)⁻¹ (u₀ − C q̈₀)
  y_.noalias() = C_ * m.q;
  ydot_.noalias() = C_ * m.qd;
  u0_ = ydd_d_;
  u0_.array() += kd_.array() * (yd_d_ - ydot_).array() + kp_.array() * (y_d_ - y_).array();
  u0_.noalias() -= C_ * qdd0_;
  tau = lu_.solve(u0_);
}

std::string Inversion::describe() const {
  std::ostringstream o;
  o.precision(4);
  o << "inversion (" << (gains_.output == InversionOutput::Tip ? "tip" : "joint") << " output, kp "
    << (gains_.kp.empty() ? 0.0 : gains_.kp[0]) << " 1/s^2, kd " << (gains_.kd.empty() ? 0.0 : gains_.kd[0]) << " 1/s"
    << (gains_.reference ? ", tracking a reference" : "") << (gains_.model ? ", on its own model" : "") << ", full state";
  if (gains_.rate > 0.0) o << ", sampled at " << gains_.rate << " Hz";
  o << ")";
  return o.str();
}

// ---- InversionFeedforward (6.117)-(6.122) ---------------------------------------------------------------------------

InversionFeedforward::InversionFeedforward(InversionFeedforwardGains gains) : gains_(std::move(gains)) {
  const std::string who = "controller 'inversion_feedforward': ";
  if (!gains_.nominal || gains_.nominal->u.rows() == 0) throw InputError(who + "needs a nominal motion (inversion_nominal())");
  if (!(gains_.nominal->rate > 0.0) || !std::isfinite(gains_.nominal->rate))
    throw InputError(who + "the nominal's rate must be > 0 Hz (the law is sampled at it)");
}

ControllerReads InversionFeedforward::reads() const {
  ControllerReads r;
  r.joint_angles = r.joint_rates = true;
  return r;
}

void InversionFeedforward::reset(const Plant& plant) {
  const std::string who = "controller 'inversion_feedforward': ";
  const int n = plant.joints();
  if (gains_.nominal->u.cols() != n)
    throw InputError(who + "the nominal has " + std::to_string(gains_.nominal->u.cols()) + " joints, the arm " + std::to_string(n));
  kp_ = detail::per_joint(gains_.kp, n, who, "kp", false);
  kd_ = detail::per_joint(gains_.kd, n, who, "kd", false);
  e_ = Eigen::VectorXd::Zero(n);
}

void InversionFeedforward::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  const InversionNominal& nom = *gains_.nominal;
  const Eigen::Index last = nom.u.rows() - 1;
  const Eigen::Index k = std::min<Eigen::Index>(last, std::max<Eigen::Index>(0, std::llround(m.t * nom.rate)));
  e_.array() = kp_.array() * (nom.theta.row(k).transpose() - m.joint_angle).array() +
               kd_.array() * (nom.theta_rate.row(k).transpose() - m.joint_rate).array();
  tau = nom.u.row(k).transpose();
  tau.noalias() += nom.S[static_cast<std::size_t>(gains_.scheduled ? k : 0)] * e_;  // (6.118) with (6.120)-(6.122)
}

std::string InversionFeedforward::describe() const {
  std::ostringstream o;
  o.precision(4);
  o << "inversion feedforward (" << (gains_.scheduled ? "scheduled gains (6.120)-(6.121)" : "constant gains (6.122)") << ", kp "
    << (gains_.kp.empty() ? 0.0 : gains_.kp[0]) << " 1/s^2, kd " << (gains_.kd.empty() ? 0.0 : gains_.kd[0])
    << " 1/s, nominal of " << gains_.nominal->u.rows() << " samples, sampled at " << gains_.nominal->rate << " Hz)";
  return o.str();
}

}  // namespace flexlink
