#pragma once
/// \file lqr.hpp
/// Linear-quadratic regulator design for the linearised arm (6.102)-(6.103). The continuous algebraic Riccati
/// equation AᵀP + PA − PBR⁻¹BᵀP + Q = 0 is solved by Laub's Schur method (IEEE TAC 24, 1979): the real Schur
/// form of the Hamiltonian Z = [A, −BR⁻¹Bᵀ; −Q, −Aᵀ] with its n stable eigenvalues ordered first (LAPACK dgees
/// with an eigenvalue selector), P = U₂₁U₁₁⁻¹ from the Schur vectors spanning the stable invariant subspace, then
/// refined by up to three Newton (Kleinman) steps, each a Lyapunov equation solved by Bartels-Stewart.

#include <Eigen/Core>

namespace flexlink {

//! The stabilising solution P (n × n, symmetric) of the CARE for (A, B, Q, R). InputError for wrong sizes, a
//! non-symmetric Q or R, or an R that is not positive definite; InputError "not stabilisable/detectable" when
//! the Hamiltonian has eigenvalues on the imaginary axis (to 1e-10 of its norm) or the ordered Schur vectors
//! give a singular U₁₁.
Eigen::MatrixXd care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R);

//! The LQR gain F = −R⁻¹BᵀP: Δu = F Δx minimises ∫ ΔxᵀQΔx + ΔuᵀRΔu dt subject to Δẋ = AΔx + BΔu (sign of
//! (6.103): the closed loop is A + BF).
Eigen::MatrixXd lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R);

}  // namespace flexlink
