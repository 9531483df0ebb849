#pragma once
// Private to the control layer: the laws' per-joint gains and rate check, one wording for every controller.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "flexlink/error.hpp"

namespace flexlink::detail {

// One value per joint: n given, one for all, or none (zeros) where `optional`.
// InputError "WHO WHAT has k values for n joint(s)" otherwise (`who` ends in ": ").
inline Eigen::VectorXd per_joint(const std::vector<double>& v, int n, const std::string& who, const char* what,
                                 bool optional) {
  if (v.empty() && optional) return Eigen::VectorXd::Zero(n);
  if (v.size() == 1) return Eigen::VectorXd::Constant(n, v[0]);
  if (static_cast<int>(v.size()) != n)
    throw InputError(who + what + " has " + std::to_string(v.size()) + " values for " + std::to_string(n) +
                     (n == 1 ? " joint" : " joints"));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

// InputError "WHO rate must be > 0 Hz (or 0 for a continuous law), got R" for a negative or non-finite rate.
inline void check_rate(double rate, const std::string& who) {
  if (!std::isfinite(rate) || rate < 0.0)
    throw InputError(who + "rate must be > 0 Hz (or 0 for a continuous law), got " + std::to_string(rate));
}

}  // namespace flexlink::detail
