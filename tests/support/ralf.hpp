#pragma once
// RALF (Rocco-Book, seed 001 sect. 5) for the contact tests: the arm of data/scenarios/ralf_rocco_book.yaml, its rigid
// inverse kinematics and the wall x = −3.6 m of the contact point (−3.6, 2.5) m.
#include <Eigen/Core>
#include <cmath>

#include "flexlink/io/scenario.hpp"
#include "support/paths.hpp"

namespace flexlink::test {

constexpr double kRalfLink = 3.048;  // both links [m]

//! RALF's arm, every mode with damping ratio `zeta` (the seed's model has none).
inline ArmSpec ralf_arm(double zeta = 0.0) {
  ArmSpec arm = load_scenario(source_dir() + "/data/scenarios/ralf_rocco_book.yaml").arm;
  for (LinkSpec& l : arm.links) l.modes.damping_ratio.assign(static_cast<std::size_t>(l.modes.count), zeta);
  return arm;
}

//! The rigid arm's joint angles that put the tip at (x, y), elbow as at the contact point (θ_2 > 0).
inline Eigen::Vector2d ralf_ik(double x, double y) {
  const double L = kRalfLink, t2 = std::acos((x * x + y * y - 2 * L * L) / (2 * L * L));
  return {std::atan2(y, x) - std::atan2(L * std::sin(t2), L + L * std::cos(t2)), t2};
}

//! The wall of sect. 5: the line x = −3.6 m, free towards +x.
inline Surface ralf_wall() { return Surface{"wall", Eigen::Vector2d(-3.6, 2.5), Eigen::Vector2d(1.0, 0.0)}; }

}  // namespace flexlink::test
