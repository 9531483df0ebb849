#pragma once
/// \file pole_placement.hpp
/// Multi-input pole placement by robust eigenstructure assignment: Kautsky, Nichols & Van Dooren, "Robust pole
/// assignment in linear state feedback", Int. J. Control 41 (1985), method 0. Of all gains giving the poles it
/// seeks the one whose closed-loop eigenvectors are closest to orthogonal (the eigenvalues least sensitive to
/// model error): each eigenvector x_j is chosen in the admissible space S_j = ker U₁ᵀ(A − λ_jI) (B = [U₀ U₁][Z; 0])
/// as the projection onto S_j of the direction orthogonal to the other eigenvectors, sweep after sweep. Complex
/// poles are handled in complex arithmetic with each conjugate's eigenvector kept the conjugate of its partner's,
/// so the gain is real. With one input the gain is unique and no sweep is needed.

#include <Eigen/Core>

namespace flexlink {

//! F (m × n) with eig(A + BF) = `poles` (Δu = F Δx, the sign of (6.103)). InputError for wrong sizes, a pole set
//! that is not closed under conjugation, a pole repeated more often than B has columns (rank B), a B without
//! full column rank, or an uncontrollable pair (A, B) (a mode λ with rank [A − λI, B] < n, relative 1e-10);
//! SolverError when the closed loop misses a pole by more than 1e-6 relative (an ill-conditioned request).
Eigen::MatrixXd place_poles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXcd& poles,
                            int sweeps = 50);

}  // namespace flexlink
