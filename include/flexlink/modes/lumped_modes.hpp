#pragma once
/// \file lumped_modes.hpp
/// Feliu-Rattan-Brown lumped-mass link (seed 002 sect. 2): a massless Euler-Bernoulli beam (EI constant)
/// clamped to the motor, carrying point masses m_k at x_k. Between masses the deflection is the cubic
/// static deflection (1); the n masses give exactly n modes. Shapes are the static deflection under the
/// modal forces, w(x) = Σ_k F_k G(x, x_k) with the cantilever Green's function
///   G(x, a) = x²(3a − x)/(6EI) for x ≤ a,  a²(3x − a)/(6EI) for x ≥ a,
/// mass-normalised (Σ m_k φ_j(x_k)² = 1), in the hub (motor) frame, sign φ_j(ℓ) > 0.

#include <Eigen/Core>
#include <vector>

#include "flexlink/model/arm.hpp"
#include "flexlink/modes/modal_basis.hpp"

namespace flexlink {

//! The matrices of Feliu (13) and (15): M Θ̈ = EI[A Θ + B θ_m] + P T_n + Q F_n, C = H Θ + h_{n+1} θ_m + h_{n+2} T_n,
//! with Θ the angles θ_i = ŷ(x_i)/x_i of the masses seen from the joint and θ_m the motor angle.
struct FeliuMatrices {
  Eigen::MatrixXd M;  //!< diag(m_i)
  Eigen::MatrixXd A;  //!< n × n, geometry only [1/m³]
  Eigen::VectorXd B;  //!< n [1/m³]
  Eigen::VectorXd P;  //!< n, tip torque [1/m²]
  Eigen::VectorXd Q;  //!< n, tip force (0, …, 0, 1/L_n) [1/m]
  Eigen::RowVectorXd H;  //!< coupling torque on Θ [N m/rad]
  double h_motor = 0.0;  //!< h_{n+1} [N m/rad]
  double h_torque = 0.0; //!< h_{n+2} [-]
};

class LumpedModes final : public ModalBasis {
 public:
  //! `length` ℓ ≥ the last mass position; masses strictly increasing in (0, ℓ] and > 0; EI > 0.
  LumpedModes(double length, double flexural_rigidity, const std::vector<PointMass>& masses);

  int size() const override { return static_cast<int>(x_.size()); }
  double length() const override { return length_; }
  double omega(int j) const override { return omega_[j]; }
  void evaluate(double x, Eigen::Ref<Eigen::MatrixXd> out) const override;
  std::vector<double> breakpoints() const override;
  int polynomial_degree() const override { return 3; }

  //! Feliu (13) and (15) for this geometry and these masses.
  FeliuMatrices feliu_matrices() const;
  const std::vector<PointMass>& masses() const { return masses_; }
  double flexural_rigidity() const { return EI_; }  //!< EI [N m²]

 private:
  double length_, EI_;
  std::vector<PointMass> masses_;
  std::vector<double> x_, omega_;
  Eigen::MatrixXd F_;  // modal forces: column j gives the point forces producing mode j
  Eigen::MatrixXd Ky_; // stiffness at the mass points (inverse flexibility)
};

}  // namespace flexlink
