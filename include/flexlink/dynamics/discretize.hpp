#pragma once
/// \file discretize.hpp
/// Exact discretisation of a linear time-invariant system under a zero-order-hold input:
/// x_{k+1} = Φ x_k + Γ u_k, Φ = e^{A h}, Γ = ∫₀ʰ e^{A s} ds B, from one exponential of the augmented matrix
/// [A B; 0 0] h (Van Loan 1978). The diagnosis' exact replay and the sampled state observer share it.

#include <Eigen/Core>

namespace flexlink {

//! Φ (n × n) and Γ (n × m) of (A, B) for the hold period h [s].
void zoh_discretisation(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double h, Eigen::MatrixXd& phi,
                        Eigen::MatrixXd& gamma);

}  // namespace flexlink
