#pragma once
/// \file one_link.hpp
/// One flexible link on a fixed base, any basis, linearised in δ and δ̇ (the finite-dimensional model
/// of sect. 6.1.3): from the Lagrangian of hub, link (6.64) and payload (6.65) with w = Σ φ_j δ_j,
///   M q̈ + D q̇ + K q + g(q) = B (u + τ_f),   q = (θ, δ),
///   M_θθ = J_0 + I_o + M_p ℓ² + J_p,   M_θδ = J_0 φ'(0) + ν + M_p ℓ φ(ℓ) + J_p φ'(ℓ),
///   M_δδ = J_0 φ'(0)φ'(0)ᵀ + ϱ + M_p φ(ℓ)φ(ℓ)ᵀ + J_p φ'(ℓ)φ'(ℓ)ᵀ,   K_δδ = k (6.79),
///   B = (1, φ'(0)ᵀ)ᵀ (the torque acts on the hub angle θ + φ'(0)ᵀδ; B = e_1 for hub-frame bases).
/// For unconstrained and constrained modes this is exactly (6.47) and (6.52) (tested against the closed
/// forms of linear_link.hpp). Gravity is the exact small-deflection term of (6.71)-(6.72) (g_δ depends on
/// θ only, Property 6.5). Coriolis/centrifugal terms are those of the linear model: none.

#include <Eigen/Cholesky>
#include <limits>
#include <memory>

#include "flexlink/dynamics/linear_link.hpp"
#include "flexlink/dynamics/plant.hpp"
#include "flexlink/modes/modal_integrals.hpp"

namespace flexlink {

class OneLinkPlant final : public Plant {
 public:
  explicit OneLinkPlant(const ArmSpec& arm);

  int joints() const override { return 1; }
  int dofs() const override { return 1 + basis_->size(); }
  const ArmSpec& arm() const override { return arm_; }
  const ModalBasis& basis(int) const override { return *basis_; }
  std::unique_ptr<PlantWorkspace> make_workspace() const override;
  using Plant::curvature;  // the overloads on the plant's own workspace
  using Plant::forward_dynamics;
  using Plant::gravity_vector;
  using Plant::inertia_matrix;
  using Plant::kinetic_energy;
  using Plant::point_position;
  using Plant::potential_energy;
  using Plant::tip_normal_acceleration;

  void forward_dynamics(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const override;
  double kinetic_energy(PlantWorkspace& ws, const VecRef& q, const VecRef& qd) const override;
  double potential_energy(PlantWorkspace& ws, const VecRef& q) const override;

  double joint_angle(int, const VecRef& q) const override { return q(0) + s0_.dot(q.tail(q.size() - 1)); }
  double joint_rate(int, const VecRef&, const VecRef& qd) const override { return qd(0) + s0_.dot(qd.tail(qd.size() - 1)); }
  Eigen::Vector2d point_position(PlantWorkspace& ws, int link, double x, const VecRef& q) const override;
  double curvature(PlantWorkspace& ws, int link, double x, const VecRef& q) const override;
  double tip_normal_acceleration(PlantWorkspace& ws, int link, const VecRef& q, const VecRef& qd, const VecRef& qdd) const override;

  //! The linear model M, D, K, B it integrates (D holds the modal damping and the joint viscous term).
  const LinearLinkModel& linear_model() const { return lin_; }
  const ModalIntegrals& integrals() const { return mi_; }
  //! Gravity vector g(q) = ∂U_g/∂q.
  void gravity_vector(PlantWorkspace& ws, const VecRef& q, VecOut g) const override;
  const Eigen::MatrixXd& stiffness_matrix() const override { return lin_.K; }
  void inertia_matrix(PlantWorkspace&, const VecRef&, Eigen::Ref<Eigen::MatrixXd> H) const override { H = lin_.M; }
  //! Smoothed Coulomb joint torque −F_c tanh(θ̇_hub / v_c) (the viscous part is in linear_model().D).
  double coulomb_torque(double hub_rate) const;

 private:
  ArmSpec arm_;
  std::unique_ptr<ModalBasis> basis_;
  LinearLinkModel lin_;
  ModalIntegrals mi_;
  Eigen::VectorXd s0_;               // φ'(0): hub rotation per unit δ (0 for hub-frame bases)
  Eigen::LLT<Eigen::MatrixXd> llt_;  // M is constant: factorised once
  double first_moment_ = 0.0;        // ∫ρx dx + Σ m_k x_k + M_p ℓ
  Eigen::VectorXd gravity_modal_;    // μ_j + M_p φ_j(ℓ)
  Eigen::MatrixXd tip_phi_;          // the shapes (n_e × 4: φ, φ', φ'', φ''') at the tip, computed once
  struct Workspace final : PlantWorkspace {
    explicit Workspace(const OneLinkPlant& p) : PlantWorkspace(p) {}
    Eigen::VectorXd rhs;  // dofs
    Eigen::MatrixXd phi;  // the shapes at phi_x
    double phi_x = std::numeric_limits<double>::quiet_NaN();
  };
  // The shapes at the tip, or at the last other x this workspace was asked for: the sensors read at fixed
  // points, and evaluating the shapes (sin, cos, exp of βx) was most of a replay's time.
  const Eigen::MatrixXd& shapes_at(Workspace& w, double x) const;
};

}  // namespace flexlink
