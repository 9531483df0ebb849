#include "flexlink/control/tip_regulation.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "control/detail/gains.hpp"

namespace flexlink {
namespace {
const char* kTip = "controller 'tip_regulation': ";
}

TipRegulation::TipRegulation(TipRegulationGains gains) : gains_(std::move(gains)) {
  detail::check_rate(gains_.rate, kTip);
  if (!gains_.tip.allFinite()) throw InputError(std::string(kTip) + "the tip position must be finite");
}

ControllerReads TipRegulation::reads() const {
  ControllerReads r;
  r.joint_angles = r.joint_rates = true;
  return r;
}

std::unique_ptr<Controller> TipRegulation::clone() const {
  auto c = std::make_unique<TipRegulation>(gains_);
  c->theta_d_ = theta_d_;
  if (pd_) c->pd_ = std::make_unique<JointPd>(*pd_);
  return c;
}

void TipRegulation::reset(const Plant& plant) {
  const int n = plant.joints();
  if (n > 2) throw InputError(std::string(kTip) + "defined for one or two joints (" + std::to_string(n) + " here)");
  const double l1 = plant.basis(0).length(), tip_l = plant.basis(n - 1).length();
  // The tip of the statically deflected arm with its hub angles at θ.
  const auto ws = plant.make_workspace();
  auto tip_at = [&](const Eigen::VectorXd& theta) {
    Eigen::VectorXd q;
    equilibrium_gravity_torque(plant, std::vector<double>(theta.data(), theta.data() + n), &q);
    return Eigen::Vector2d(plant.point_position(*ws, n - 1, tip_l, q));
  };
  const Eigen::Vector2d p = gains_.tip;
  theta_d_ = Eigen::VectorXd::Zero(n);
  if (n == 1) {
    // turn the tip toward p_d: Newton on the angle of the tip, atan2(y, x) = atan2(p_y, p_x)
    double th = std::atan2(p.y(), p.x());
    for (int it = 0; it < 50; ++it) {
      theta_d_(0) = th;
      const Eigen::Vector2d t = tip_at(theta_d_);
      const double miss = std::remainder(std::atan2(p.y(), p.x()) - std::atan2(t.y(), t.x()), 2.0 * M_PI);
      th += miss;  // the sag is a rotation of the tip about the base, nearly rigid in θ: a fixed-point step
      if (std::abs(miss) < 1e-14) break;
    }
    theta_d_(0) = th;
  } else {
    const double l2 = tip_l, r2 = p.squaredNorm();
    const double c2 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if (std::abs(c2) > 1.0)
      throw InputError(std::string(kTip) + "the tip position is out of the arm's reach (" + std::to_string(std::sqrt(r2)) +
                       " m from the base)");
    double th2 = std::acos(c2) * (gains_.elbow_positive ? 1.0 : -1.0);
    theta_d_ << std::atan2(p.y(), p.x()) - std::atan2(l2 * std::sin(th2), l1 + l2 * std::cos(th2)), th2;
    double miss = 1e300;
    for (int it = 0; it < 50 && miss > 1e-12; ++it) {
      const Eigen::Vector2d f = tip_at(theta_d_) - p;
      miss = f.norm();
      if (miss <= 1e-12) break;
      Eigen::Matrix2d J;
      const double h = 1e-7;
      for (int j = 0; j < 2; ++j) {
        Eigen::VectorXd a = theta_d_, b = theta_d_;
        a(j) += h, b(j) -= h;
        J.col(j) = (tip_at(a) - tip_at(b)) / (2.0 * h);
      }
      theta_d_ -= J.partialPivLu().solve(f);
    }
    if (!((tip_at(theta_d_) - p).norm() <= 1e-10))
      throw InputError(std::string(kTip) + "Newton's method on (6.98) did not converge (tip " +
                       std::to_string((tip_at(theta_d_) - p).norm()) + " m off)");
  }
  JointPdGains g;
  g.kp = gains_.kp;
  g.kd = gains_.kd;
  g.setpoint.assign(theta_d_.data(), theta_d_.data() + n);
  g.rate = gains_.rate;
  g.gravity_compensation = true;
  pd_ = std::make_unique<JointPd>(std::move(g));
  pd_->reset(plant);
}

std::string TipRegulation::describe() const {
  std::ostringstream o;
  o.precision(6);
  o << "tip regulation to (" << gains_.tip.x() << ", " << gains_.tip.y() << ") m";
  if (theta_d_.size()) {
    o << ": hub angles";
    for (Eigen::Index j = 0; j < theta_d_.size(); ++j) o << (j ? ", " : " ") << theta_d_(j);
    o << " rad (6.98)";
  }
  if (pd_) o << " held by the " << pd_->describe() << " with gravity compensation";
  return o.str();
}

}  // namespace flexlink
