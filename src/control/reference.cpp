#include "flexlink/control/reference.hpp"

#include <cmath>
#include <string>

#include "flexlink/error.hpp"

namespace flexlink {

JointReference quintic_reference(const Eigen::VectorXd& from, const Eigen::VectorXd& to, double start, double duration) {
  if (!(duration > 0.0) || !std::isfinite(duration) || !std::isfinite(start))
    throw InputError("quintic reference: duration must be > 0 s, got " + std::to_string(duration));
  if (from.size() != to.size())
    throw InputError("quintic reference: " + std::to_string(from.size()) + " start angles for " + std::to_string(to.size()) +
                     " end angles");
  const Eigen::VectorXd delta = to - from;
  return [from, delta, start, duration](double t, Eigen::Ref<Eigen::VectorXd> th, Eigen::Ref<Eigen::VectorXd> thd,
                                        Eigen::Ref<Eigen::VectorXd> thdd) {
    const double tau = std::min(1.0, std::max(0.0, (t - start) / duration));
    const double s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    const double ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / duration;
    const double dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (duration * duration);
    th = from + s * delta;
    thd = ds * delta;
    thdd = dds * delta;
  };
}

}  // namespace flexlink
