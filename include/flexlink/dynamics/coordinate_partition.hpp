#pragma once
/// \file coordinate_partition.hpp
/// The constrained flexible arm reduced to its free coordinates, Rocco-Book (4)-(10). With the tip on m surfaces
/// (TipConstraint) the model (6.77) gains the reaction, H q̈ = f(q, q̇, u) + Aᵀλ (4), f = Bᵀ(u + τ_c) − c − g −
/// Dq̇ − Kq. The joints split into m dependent ones q_r1 and the rest q_r2 (5); the independent coordinates are
/// z = (q_r2, q_f) in the order of q, and q_r1 = Ω(z) solves Φ = 0 (6), here by Newton on A_r1.
///   q̇ = T ż,   T = [T_rr T_rf; 0 I] with the q_r1 rows −A_r1⁻¹[A_r2 A_f] and identity rows on z   (7), [A_r A_f]T ≡ 0 (8).
/// (9) is garbled in the extraction (its h_cf has M_rf where M_rfᵀ belongs, and the Ṫ terms are not defined);
/// derived here from (7): differentiating A q̇ = 0 gives the dependent accelerations, so q̈ = T z̈ + s with
///   s = Ṫż = (−A_r1⁻¹ Ȧq̇ on the q_r1 rows, 0 on z),
/// and TᵀAᵀ = 0 (8) removes λ from Tᵀ(4):
///   M_c z̈ = Tᵀ(f − H s),   M_c = TᵀHT                                                   (9)
/// (M_c's blocks are (9)'s M_crr, M_crf, M_cff; Tᵀ(f − H s) is its B_cᵀu − h_c − g_c − [0; Kq_f], h_c with the Ṫ
/// terms). The multipliers (10):
///   λ = (A H⁻¹ Aᵀ)⁻¹ (−Ȧq̇ − A H⁻¹ f),   with H⁻¹f the unconstrained q̈ of forward_dynamics().
/// Fast frequencies (14): in contact the fast system is ζ̈ = −K H_cff ζ (H_c = M_c⁻¹ at (q_r, q_f = 0)); free, the
/// same with H = M⁻¹ (Siciliano-Book): √eig(K_ff H_cff), √eig(K_ff H_ff).
/// reduce, solve_positions, velocities, tangent, reduced_model, accelerations and multipliers do not allocate (the
/// contact right-hand side); slow_manifold, fast_frequencies and choose_dependent do (offline). One object per
/// thread, like the plant.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

#include "flexlink/dynamics/constraint.hpp"

namespace flexlink {

class CoordinatePartition {
 public:
  //! `dependent`: the m joints q_r1 (0-based, distinct); InputError for a wrong count or index.
  CoordinatePartition(const TipConstraint& constraint, std::vector<int> dependent);

  //! The m joints whose A_r1 is best conditioned at q (largest smallest singular value over the m-subsets);
  //! InputError naming the joints when even the best is singular (the tip cannot move along the normal(s)).
  static std::vector<int> choose_dependent(const TipConstraint& constraint, const VecRef& q);

  const TipConstraint& constraint() const { return *c_; }
  int constraints() const { return m_; }
  //! nq − m, the size of z.
  int independent() const { return static_cast<int>(ind_.size()); }
  //! The joints q_r1 (0-based).
  const std::vector<int>& dependent() const { return dep_; }
  //! Indices into q of z's entries (q_r2 then q_f, in the order of q).
  const std::vector<int>& independent_coordinates() const { return ind_; }

  //! z from q.
  void reduce(const VecRef& q, VecOut z) const;
  //! q with z's entries from `z` and q_r1 = Ω(z) (6) by Newton from q's own q_r1 (at least one step, until
  //! |Φ| ≤ tol); returns the iterations. SolverError when it does not converge in 30, InputError naming the joints
  //! when A_r1 is singular.
  int solve_positions(const VecRef& z, VecOut q, double tol = 1e-12) const;
  //! q̇ = T(q) ż (7).
  void velocities(const VecRef& q, const VecRef& zd, VecOut qd) const;
  //! T(q) (dofs × independent()) (7).
  void tangent(const VecRef& q, Eigen::Ref<Eigen::MatrixXd> T) const;
  //! M_c = TᵀHT and r = Tᵀ(f − H s) of (9) at a consistent (q, q̇) under joint torques u.
  void reduced_model(const VecRef& q, const VecRef& qd, const VecRef& u, Eigen::Ref<Eigen::MatrixXd> Mc, VecOut r) const;
  //! z̈ of (9), the full q̈ = T z̈ + s and λ of (10) at a consistent (q, q̇) under u.
  void accelerations(const VecRef& q, const VecRef& qd, const VecRef& u, VecOut zdd, VecOut qdd, VecOut lambda) const;
  //! λ of (10) alone.
  void multipliers(const VecRef& q, const VecRef& qd, const VecRef& u, VecOut lambda) const;

  //! ζ̄ of (13), the elastic forces K q_f on the slow manifold: with μ → 0 the fast rows of (9) read q̈_f = a − H_cff ζ = 0,
  //! so ζ̄ = H_cff⁻¹ a, a the q_f accelerations of (9) at (q_r, q_f = 0) with the rigid rates (q̇_f = 0, q̇_r1 from (7))
  //! under u and without the elastic force. `q_r` should put the tip on the surfaces at q_f = 0 (q̄_r1 = Ω(q̄_r2, 0)).
  Eigen::VectorXd slow_manifold(const VecRef& q_r, const VecRef& qd_r, const VecRef& u) const;
  //! The matrices of the fast system (14) in contact at (q_r, q_f = 0): q̈_f = −H_cff ζ + G u, H_cff the q_f block of
  //! M_c⁻¹ and G the q_f rows of M_c⁻¹B_cᵀ (B_cᵀ = TᵀBᵀ).
  void fast_model(const VecRef& q, Eigen::MatrixXd& Hff, Eigen::MatrixXd& G) const;
  //! √eig(K_ff H_cff) at (q_r, q_f = 0) [rad/s], ascending: the fast system (14) in contact.
  Eigen::VectorXd fast_frequencies(const VecRef& q) const;

 private:
  const TipConstraint* c_;
  const MultilinkPlant* p_;
  int m_ = 0, nq_ = 0;
  std::vector<int> dep_, ind_;
  // workspace (the plant's included: a partition is one run's)
  WorkspaceHandle ws_;
  mutable Eigen::MatrixXd A_, Ar1_, H_, T_, HT_, Mc_, HinvAt_, S_;
  mutable Eigen::VectorXd phi_, bias_, qdd_free_, f_, s_, r_, zdd_, lam_, tmp_, col_;
  mutable Eigen::PartialPivLU<Eigen::MatrixXd> lu_m_;
  mutable Eigen::LLT<Eigen::MatrixXd> llt_h_, llt_c_, llt_s_;

  //! A, A_r1 (factorised) at q; InputError naming the joints when A_r1 is singular.
  void factor(const VecRef& q) const;
  //! After factor(): T into T_.
  void build_tangent() const;
  //! H, q̈_free, f, Ȧq̇, s and the factorisations at (q, q̇, u) (after factor()).
  void evaluate(const VecRef& q, const VecRef& qd, const VecRef& u) const;
  //! After evaluate(): λ into lam_.
  void solve_multipliers() const;
};

//! The same free: H_ff the q_f block of M⁻¹ and G the q_f rows of M⁻¹Bᵀ at (q_r, q_f = 0).
void fast_model(const MultilinkPlant& plant, const VecRef& q, Eigen::MatrixXd& Hff, Eigen::MatrixXd& G);

//! √eig(K_ff H_ff) at (q_r, q_f = 0) [rad/s], ascending: the unconstrained fast system (Siciliano-Book).
Eigen::VectorXd fast_frequencies(const MultilinkPlant& plant, const VecRef& q);

}  // namespace flexlink
