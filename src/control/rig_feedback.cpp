// A rig's joint-level state feedback with filtered derivatives (Quanser 2DSFL, SRV02).
#include "flexlink/control/rig_feedback.hpp"

#include <cmath>
#include <sstream>

#include "flexlink/error.hpp"
#include "control/detail/gains.hpp"

namespace flexlink {
namespace {
const char* kRigWho = "controller 'rig_feedback': ";
}  // namespace

RigFeedback::RigFeedback(RigFeedbackGains gains) : gains_(std::move(gains)) {
  const std::string who = kRigWho;
  if (!(gains_.rate > 0.0) || !std::isfinite(gains_.rate)) throw InputError(who + "is sampled: give a rate > 0 Hz");
  if (gains_.K.empty()) throw InputError(who + "needs the gains K, four per joint (θ, α, θ̇, α̇)");
  if (!gains_.deflection.empty() && gains_.deflection.size() != gains_.K.size())
    throw InputError(who + "needs one deflection channel per joint (\"\" for none), got " + std::to_string(gains_.deflection.size()) +
                     " for " + std::to_string(gains_.K.size()));
  if (!(gains_.filter_frequency > 0.0) || !(gains_.filter_damping > 0.0))
    throw InputError(who + "the derivative filter's frequency and damping must be > 0");
  const double w = 2.0 * 3.14159265358979323846 * gains_.filter_frequency, z = gains_.filter_damping;
  // ż₁ = z₂, ż₂ = −ω²z₁ − 2ζωz₂ + u, rate = ω² z₂; Tustin with h: M = (I − hA/2)⁻¹, Φ = M(I + hA/2), Γ = hMB,
  // c = C M, d = C Γ/2
  const double h = 1.0 / gains_.rate;
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -w * w, -2.0 * z * w;
  const Eigen::Vector2d B(0.0, 1.0), C(0.0, w * w);
  const Eigen::Matrix2d M = (Eigen::Matrix2d::Identity() - 0.5 * h * A).inverse();
  phi_ = M * (Eigen::Matrix2d::Identity() + 0.5 * h * A);
  gamma_ = h * M * B;
  c_ = M.transpose() * C;
  d_ = 0.5 * C.dot(gamma_);
  ss_ = (Eigen::Matrix2d::Identity() - phi_).inverse() * gamma_;  // = −A⁻¹B = (1/ω², 0)
}

ControllerReads RigFeedback::reads() const {
  ControllerReads r;
  r.joint_angles = true;
  for (const std::string& c : gains_.deflection)
    if (!c.empty()) r.sensors.push_back(c);
  return r;
}

void RigFeedback::reset(const Plant& plant) {
  const std::string who = kRigWho;
  const int n = plant.joints();
  if (static_cast<int>(gains_.K.size()) != n)
    throw InputError(who + "has gains for " + std::to_string(gains_.K.size()) + " joints, the arm " + std::to_string(n));
  setpoint_ = detail::per_joint(gains_.setpoint, n, who, "setpoint", true);
  ref_ = ref_rate_ = ref_acc_ = Eigen::VectorXd::Zero(n);
  z_theta_ = z_alpha_ = Eigen::MatrixXd::Zero(2, n);
  alpha_channel_.assign(static_cast<std::size_t>(n), -1);
  int at = 0;
  for (int j = 0; j < n && j < static_cast<int>(gains_.deflection.size()); ++j)
    if (!gains_.deflection[static_cast<std::size_t>(j)].empty()) alpha_channel_[static_cast<std::size_t>(j)] = at++;
  started_ = false;
}

void RigFeedback::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  const Eigen::Index n = tau.size();
  if (gains_.reference) gains_.reference(m.t, ref_, ref_rate_, ref_acc_);
  else ref_ = setpoint_;
  for (Eigen::Index j = 0; j < n; ++j) {
    const int ch = alpha_channel_[static_cast<std::size_t>(j)];
    const double theta = m.joint_angle(j), alpha = ch >= 0 ? m.sensors(ch) : 0.0;
    if (!started_) {  // at rest on the first readings: the filters' steady state, no derivative kick
      z_theta_.col(j) = ss_ * theta;
      z_alpha_.col(j) = ss_ * alpha;
    }
    const double theta_rate = c_.dot(z_theta_.col(j)) + d_ * theta, alpha_rate = c_.dot(z_alpha_.col(j)) + d_ * alpha;
    const Eigen::Vector4d& K = gains_.K[static_cast<std::size_t>(j)];
    tau(j) = -(K(0) * (theta - ref_(j)) + K(1) * alpha + K(2) * theta_rate + K(3) * alpha_rate);
    z_theta_.col(j) = phi_ * z_theta_.col(j) + gamma_ * theta;  // the readings held over the sample
    z_alpha_.col(j) = phi_ * z_alpha_.col(j) + gamma_ * alpha;
  }
  started_ = true;
}

std::string RigFeedback::describe() const {
  std::ostringstream o;
  o.precision(4);
  o << "rig state feedback (u = −K(x − x_ref) on (θ, α, θ̇, α̇) per joint, K1 = (";
  for (int i = 0; i < 4; ++i) o << (i ? ", " : "") << gains_.K[0](i);
  o << ")" << (gains_.K.size() > 1 ? ", …" : "") << "; rates by " << gains_.filter_frequency << " Hz, ζ " << gains_.filter_damping
    << " filtered derivatives; " << (gains_.reference ? "reference from a recording" : "set point") << "; sampled at "
    << gains_.rate << " Hz)";
  return o.str();
}

}  // namespace flexlink
