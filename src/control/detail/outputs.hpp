#pragma once
// Private to the control layer: the output matrices y = C q the tracking laws use (inversion, nonlinear regulation).
#include <Eigen/Core>

#include "flexlink/dynamics/plant.hpp"

namespace flexlink::detail {

// The joint encoders' angles, linear in q: central differences of Plant::joint_angle are exact up to round-off
// (pinned bases read θ + φ'(0)ᵀδ).
inline Eigen::MatrixXd encoder_output_matrix(const Plant& plant) {
  const int n = plant.joints(), nq = plant.dofs();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, nq);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(nq);
  for (int i = 0; i < nq; ++i) {
    e(i) = 1.0;
    for (int j = 0; j < n; ++j) C(j, i) = 0.5 * (plant.joint_angle(j, e) - plant.joint_angle(j, -e));
    e(i) = 0.0;
  }
  return C;
}

// Each link's tip angle in its own frame, θ_i + φ_i(ℓ_i)ᵀδ_i/ℓ_i ((6.136), (6.143)).
inline Eigen::MatrixXd tip_output_matrix(const Plant& plant) {
  const int n = plant.joints();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, plant.dofs());
  int at = n;
  for (int i = 0; i < n; ++i) {
    const ModalBasis& b = plant.basis(i);
    C(i, i) = 1.0;
    C.block(i, at, 1, b.size()) = b.shape(b.length()).transpose() / b.length();
    at += b.size();
  }
  return C;
}

}  // namespace flexlink::detail
