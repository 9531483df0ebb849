#pragma once
/// \file linear_system.hpp
/// The single-input single-output state space the one-link tools share: the torque-to-output model of
/// transfer.hpp (poles, zeros, Bode), seed 000's (6.48)-(6.50) and the optimal planner's model. The
/// multi-input model about an equilibrium is linearize()'s Linearization.

#include <Eigen/Core>

namespace flexlink {

//! ẋ = A x + b u, y = c x.
struct LinearSystem {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::RowVectorXd c;
};

}  // namespace flexlink
