#include "flexlink/dynamics/coordinate_partition.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "flexlink/error.hpp"

namespace flexlink {
namespace {

std::string joint_list(const std::vector<int>& joints) {
  std::string s;
  for (std::size_t i = 0; i < joints.size(); ++i) s += (i ? ", " : "") + std::to_string(joints[i] + 1);
  return s;
}

// Smallest singular value of A's columns `cols`, relative to the largest row norm of A's joint block.
double conditioning(const Eigen::MatrixXd& A, const std::vector<int>& cols, int n) {
  Eigen::MatrixXd Ar1(A.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t j = 0; j < cols.size(); ++j) Ar1.col(static_cast<Eigen::Index>(j)) = A.col(cols[j]);
  const double scale = A.leftCols(n).rowwise().norm().maxCoeff();
  if (!(scale > 0.0)) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(Ar1).singularValues().minCoeff() / scale;
}

constexpr double kSingular = 1e-9;  // σ_min(A_r1) / max row norm of A_r below which the partition is refused

}  // namespace

CoordinatePartition::CoordinatePartition(const TipConstraint& constraint, std::vector<int> dependent)
    : c_(&constraint), p_(&constraint.plant()), m_(constraint.size()), nq_(constraint.plant().dofs()), dep_(std::move(dependent)),
      ws_(constraint.plant()) {
  const int n = p_->joints();
  if (static_cast<int>(dep_.size()) != m_)
    throw InputError("contact.dependent: " + std::to_string(dep_.size()) + " joints for " + std::to_string(m_) +
                     " constraint(s); give one dependent joint per surface in contact");
  for (std::size_t i = 0; i < dep_.size(); ++i) {
    if (dep_[i] < 0 || dep_[i] >= n)
      throw InputError("contact.dependent: joint " + std::to_string(dep_[i] + 1) + " out of range 1.." + std::to_string(n));
    for (std::size_t k = 0; k < i; ++k)
      if (dep_[k] == dep_[i]) throw InputError("contact.dependent: joint " + std::to_string(dep_[i] + 1) + " given twice");
  }
  for (int i = 0; i < nq_; ++i)
    if (std::find(dep_.begin(), dep_.end(), i) == dep_.end()) ind_.push_back(i);
  const int nz = independent();
  A_ = Eigen::MatrixXd::Zero(m_, nq_);
  Ar1_ = Eigen::MatrixXd::Zero(m_, m_);
  H_ = Eigen::MatrixXd::Zero(nq_, nq_);
  T_ = HT_ = Eigen::MatrixXd::Zero(nq_, nz);
  Mc_ = Eigen::MatrixXd::Zero(nz, nz);
  HinvAt_ = Eigen::MatrixXd::Zero(nq_, m_);
  S_ = Eigen::MatrixXd::Zero(m_, m_);
  phi_ = bias_ = lam_ = col_ = Eigen::VectorXd::Zero(m_);
  qdd_free_ = f_ = s_ = tmp_ = Eigen::VectorXd::Zero(nq_);
  r_ = zdd_ = Eigen::VectorXd::Zero(nz);
  // the factorisations take their storage here (a sized LLT(n) leaves its info unset, and moving it reads that)
  lu_m_.compute(Eigen::MatrixXd::Identity(m_, m_));
  llt_h_.compute(Eigen::MatrixXd::Identity(nq_, nq_));
  llt_c_.compute(Eigen::MatrixXd::Identity(nz, nz));
  llt_s_.compute(Eigen::MatrixXd::Identity(m_, m_));
}

std::vector<int> CoordinatePartition::choose_dependent(const TipConstraint& constraint, const VecRef& q) {
  const MultilinkPlant& plant = constraint.plant();
  const int n = plant.joints(), m = constraint.size();
  Eigen::MatrixXd A(m, plant.dofs());
  constraint.jacobian(q, A);
  std::vector<int> best, pick(static_cast<std::size_t>(m));
  double best_c = -1.0;
  // every m-subset of the n joints in lexicographic order (n is a handful)
  std::vector<bool> mask(static_cast<std::size_t>(n), false);
  std::fill(mask.begin(), mask.begin() + m, true);
  do {
    pick.clear();
    for (int j = 0; j < n; ++j)
      if (mask[static_cast<std::size_t>(j)]) pick.push_back(j);
    const double c = conditioning(A, pick, n);
    if (c > best_c + 1e-12) best_c = c, best = pick;
  } while (std::prev_permutation(mask.begin(), mask.end()));
  if (!(best_c > kSingular))
    throw InputError("contact: the tip cannot move along the surface normal(s) at this configuration: A_r1 is singular "
                     "for every choice of dependent joints (best: joints " + joint_list(best) + ")");
  return best;
}

void CoordinatePartition::factor(const VecRef& q) const {
  c_->jacobian(q, A_);
  for (int j = 0; j < m_; ++j) Ar1_.col(j) = A_.col(dep_[static_cast<std::size_t>(j)]);
  const double scale = A_.leftCols(p_->joints()).rowwise().norm().maxCoeff();
  lu_m_.compute(Ar1_);
  if (!(scale > 0.0) || !(std::abs(lu_m_.determinant()) > std::pow(kSingular * scale, m_)))
    throw InputError("contact: the partition is singular here: A_r1 of dependent joint(s) " + joint_list(dep_) +
                     " is not invertible (the tip cannot move along the normal by these joints); choose others in "
                     "contact.dependent");
}

void CoordinatePartition::build_tangent() const {
  T_.setZero();
  for (int j = 0; j < independent(); ++j) {
    const int i = ind_[static_cast<std::size_t>(j)];
    T_(i, j) = 1.0;
    col_ = lu_m_.solve(A_.col(i));  // A_r1⁻¹ [A_r2 A_f] (7), with the sign below
    for (int k = 0; k < m_; ++k) T_(dep_[static_cast<std::size_t>(k)], j) = -col_(k);
  }
}

void CoordinatePartition::reduce(const VecRef& q, VecOut z) const {
  for (int j = 0; j < independent(); ++j) z(j) = q(ind_[static_cast<std::size_t>(j)]);
}

int CoordinatePartition::solve_positions(const VecRef& z, VecOut q, double tol) const {
  for (int j = 0; j < independent(); ++j) q(ind_[static_cast<std::size_t>(j)]) = z(j);
  for (int it = 1; it <= 30; ++it) {
    factor(q);
    c_->gap(q, phi_);
    col_ = lu_m_.solve(phi_);
    for (int k = 0; k < m_; ++k) q(dep_[static_cast<std::size_t>(k)]) -= col_(k);
    c_->gap(q, phi_);
    if (phi_.cwiseAbs().maxCoeff() <= tol) return it;
  }
  throw SolverError("contact: Newton on the constraint (6) for joint(s) " + joint_list(dep_) +
                        " did not converge (|Phi| = " + std::to_string(phi_.cwiseAbs().maxCoeff()) + " m)",
                    0.0);
}

void CoordinatePartition::tangent(const VecRef& q, Eigen::Ref<Eigen::MatrixXd> T) const {
  factor(q);
  build_tangent();
  T = T_;
}

void CoordinatePartition::velocities(const VecRef& q, const VecRef& zd, VecOut qd) const {
  factor(q);
  build_tangent();
  qd.noalias() = T_ * zd;
}

void CoordinatePartition::evaluate(const VecRef& q, const VecRef& qd, const VecRef& u) const {
  factor(q);
  build_tangent();
  p_->inertia_matrix(*ws_, q, H_);
  p_->forward_dynamics(*ws_, q, qd, u, qdd_free_);
  f_.noalias() = H_ * qdd_free_;  // f = H q̈_free
  c_->bias(q, qd, bias_);
  s_.setZero();
  col_ = lu_m_.solve(bias_);  // s = Ṫż: −A_r1⁻¹Ȧq̇ on q_r1
  for (int k = 0; k < m_; ++k) s_(dep_[static_cast<std::size_t>(k)]) = -col_(k);
  llt_h_.compute(H_);
}

void CoordinatePartition::solve_multipliers() const {
  HinvAt_ = A_.transpose();
  llt_h_.solveInPlace(HinvAt_);
  S_.noalias() = A_ * HinvAt_;  // A H⁻¹ Aᵀ
  lam_ = -bias_;
  lam_.noalias() -= A_ * qdd_free_;
  llt_s_.compute(S_);
  llt_s_.solveInPlace(lam_);  // (10)
}

void CoordinatePartition::reduced_model(const VecRef& q, const VecRef& qd, const VecRef& u, Eigen::Ref<Eigen::MatrixXd> Mc,
                                        VecOut r) const {
  evaluate(q, qd, u);
  tmp_ = f_;
  tmp_.noalias() -= H_ * s_;
  r.noalias() = T_.transpose() * tmp_;
  HT_.noalias() = H_ * T_;
  Mc.noalias() = T_.transpose() * HT_;
}

void CoordinatePartition::accelerations(const VecRef& q, const VecRef& qd, const VecRef& u, VecOut zdd, VecOut qdd,
                                        VecOut lambda) const {
  reduced_model(q, qd, u, Mc_, r_);
  llt_c_.compute(Mc_);
  zdd = r_;
  llt_c_.solveInPlace(zdd);  // (9)
  qdd = s_;
  qdd.noalias() += T_ * zdd;
  solve_multipliers();
  lambda = lam_;
}

void CoordinatePartition::multipliers(const VecRef& q, const VecRef& qd, const VecRef& u, VecOut lambda) const {
  evaluate(q, qd, u);
  solve_multipliers();
  lambda = lam_;
}

Eigen::VectorXd CoordinatePartition::slow_manifold(const VecRef& q_r, const VecRef& qd_r, const VecRef& u) const {
  const int n = p_->joints(), nf = nq_ - n;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq_), qd = Eigen::VectorXd::Zero(nq_), zd(independent());
  q.head(n) = q_r;
  qd.head(n) = qd_r;
  reduce(qd, zd);  // the independent joint rates, q̇_f = 0
  velocities(q, zd, qd);
  Eigen::VectorXd zdd(independent()), qdd(nq_), lambda(m_);
  accelerations(q, qd, u, zdd, qdd, lambda);  // at q_f = 0 the elastic force Kq_f is zero: a = q̈_f
  const Eigen::MatrixXd Hc = Mc_.inverse();
  return Hc.bottomRightCorner(nf, nf).lu().solve(qdd.tail(nf));  // ζ̄ = H_cff⁻¹ a (13)
}

namespace {
// √eig(K_ff X) for the δ block X of an inverse inertia, ascending.
Eigen::VectorXd fast_roots(const MultilinkPlant& plant, const Eigen::MatrixXd& Hff) {
  const int n = plant.joints(), nf = plant.dofs() - n;
  const Eigen::MatrixXd Kff = plant.stiffness_matrix().bottomRightCorner(nf, nf);
  // K H is similar to the symmetric L ᵀ H L with K = L Lᵀ (K is positive definite on the modes)
  const Eigen::LLT<Eigen::MatrixXd> llt(Kff);
  const Eigen::MatrixXd L = llt.matrixL();
  const Eigen::MatrixXd Ssym = L.transpose() * Hff * L;
  Eigen::VectorXd w = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Ssym + Ssym.transpose()), Eigen::EigenvaluesOnly)
                          .eigenvalues();
  for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = std::sqrt(std::max(0.0, w(i)));
  return w;
}
}  // namespace

void CoordinatePartition::fast_model(const VecRef& q, Eigen::MatrixXd& Hff, Eigen::MatrixXd& G) const {
  Eigen::VectorXd q0 = q;
  q0.tail(nq_ - p_->joints()).setZero();
  factor(q0);
  build_tangent();
  p_->inertia_matrix(*ws_, q0, H_);
  const Eigen::MatrixXd Mc = T_.transpose() * H_ * T_;
  const Eigen::MatrixXd Hc = Mc.inverse();  // H_c = M_c⁻¹ (11)-(12); z's δ entries are its last nq − n
  const int nf = nq_ - p_->joints();
  Hff = Hc.bottomRightCorner(nf, nf);
  G = (Hc * T_.transpose() * p_->input_matrix()).bottomRows(nf);  // B_cᵀ = TᵀBᵀ
}

Eigen::VectorXd CoordinatePartition::fast_frequencies(const VecRef& q) const {
  Eigen::MatrixXd Hff, G;
  fast_model(q, Hff, G);
  return fast_roots(*p_, Hff);
}

void fast_model(const MultilinkPlant& plant, const VecRef& q, Eigen::MatrixXd& Hff, Eigen::MatrixXd& G) {
  Eigen::VectorXd q0 = q;
  const int n = plant.joints(), nf = plant.dofs() - n;
  q0.tail(nf).setZero();
  Eigen::MatrixXd H(plant.dofs(), plant.dofs());
  plant.inertia_matrix(*plant.make_workspace(), q0, H);
  const Eigen::MatrixXd Hinv = H.inverse();
  Hff = Hinv.bottomRightCorner(nf, nf);
  G = (Hinv * plant.input_matrix()).bottomRows(nf);
}

Eigen::VectorXd fast_frequencies(const MultilinkPlant& plant, const VecRef& q) {
  Eigen::MatrixXd Hff, G;
  fast_model(plant, q, Hff, G);
  return fast_roots(plant, Hff);
}

}  // namespace flexlink
