#pragma once
/// \file constraint.hpp
/// Tip contact with straight surfaces, Rocco-Book (3): Φ(q_r, q_f) = 0, one row per surface the tip touches,
/// written through the direct kinematics (6.56) of the multilink model, so every coordinate — joints and modal
/// amplitudes — enters through the tip position. Surface k is the line through p_k with unit normal n_k pointing
/// to the free side; its row is the signed gap
///   Φ_k(q) = n_kᵀ(p_tip(q) − p_k)          (> 0: free, 0: touching),
/// A = ∂Φ/∂q = [A_r A_f] = n_kᵀ J_tip (the tip rows of point_jacobian()), and the velocity-product term of
/// Φ̈ = A q̈ + Ȧq̇ is Ȧq̇ = n_kᵀ p̈_tip(q, q̇, q̈ = 0) (tip_acceleration()), all exact for the model's kinematics.
/// The reaction on the tip is λ_k n_k, so λ_k (10) is the normal force in newtons, > 0 while the surface pushes.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/model/surface.hpp"

namespace flexlink {

//! Φ, A and Ȧq̇ of the tip on m surfaces (m ≤ joints). Does not allocate after construction; like the plant it
//! evaluates, one object per thread.
class TipConstraint {
 public:
  //! InputError for no surface, more surfaces than joints, a zero normal or parallel normals.
  TipConstraint(const MultilinkPlant& plant, std::vector<Surface> surfaces);

  int size() const { return static_cast<int>(surfaces_.size()); }
  const std::vector<Surface>& surfaces() const { return surfaces_; }
  const MultilinkPlant& plant() const { return *plant_; }

  //! Φ(q) (3), the signed gaps [m].
  void gap(const VecRef& q, VecOut phi) const;
  //! A(q) = ∂Φ/∂q (m × dofs).
  void jacobian(const VecRef& q, Eigen::Ref<Eigen::MatrixXd> A) const;
  //! Ȧ(q, q̇)q̇ (m), the constraint acceleration at q̈ = 0.
  void bias(const VecRef& q, const VecRef& qd, VecOut a) const;

 private:
  const MultilinkPlant* plant_;
  std::vector<Surface> surfaces_;
  WorkspaceHandle ws_;          // the plant evaluated in a workspace of the constraint's own (one run's)
  mutable Eigen::MatrixXd J_;   // 2 × dofs tip Jacobian
  mutable Eigen::VectorXd zero_;
};

}  // namespace flexlink
