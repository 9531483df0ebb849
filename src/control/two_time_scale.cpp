#include "flexlink/control/two_time_scale.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "flexlink/control/pole_placement.hpp"
#include "flexlink/error.hpp"
#include "control/detail/gains.hpp"

namespace flexlink {
namespace {

const char* kTts = "controller 'two_time_scale': ";

}  // namespace

void fast_subsystem(const Plant& plant, const Eigen::VectorXd& q, Eigen::MatrixXd& A_f, Eigen::MatrixXd& B_f) {
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  Eigen::MatrixXd H(nq, nq);
  plant.inertia_matrix(*plant.make_workspace(), q, H);
  const Eigen::MatrixXd M = H.llt().solve(Eigen::MatrixXd::Identity(nq, nq));  // (6.123)
  const Eigen::MatrixXd K = plant.stiffness_matrix().bottomRightCorner(ne, ne);
  A_f = Eigen::MatrixXd::Zero(2 * ne, 2 * ne);
  A_f.topRightCorner(ne, ne).setIdentity();
  A_f.bottomLeftCorner(ne, ne) = -M.bottomRightCorner(ne, ne) * K;
  B_f = Eigen::MatrixXd::Zero(2 * ne, n);
  B_f.bottomRows(ne) = M.topRightCorner(n, ne).transpose();
}

TwoTimeScale::TwoTimeScale(TwoTimeScaleGains gains) : gains_(std::move(gains)) {
  // a default-constructed LLT leaves its status unset, and copying it (clone()) would read it
  for (Eigen::LLT<Eigen::MatrixXd>* f : {&h_llt_, &mdd_llt_, &k_llt_}) f->compute(Eigen::MatrixXd::Identity(1, 1));
  detail::check_rate(gains_.rate, kTts);
  if (gains_.fast_rate_from_deflection && !(gains_.rate > 0.0))
    throw InputError(std::string(kTts) + "fast_rate: backward_difference needs a sampled controller (rate > 0)");
  if (!(gains_.fast_damping > 0.0 && gains_.fast_damping < 1.0))
    throw InputError(std::string(kTts) + "fast_damping must be in (0, 1), got " + std::to_string(gains_.fast_damping));
}

ControllerReads TwoTimeScale::reads() const {
  ControllerReads r;
  r.full_state = true;
  return r;
}

void TwoTimeScale::reset(const Plant& plant) {
  plant_ = &plant;
  ws_ = WorkspaceHandle(plant);
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  if (ne == 0) throw InputError(std::string(kTts) + "the arm has no deflection coordinates (a rigid arm needs no fast control)");
  for (const LinkSpec& l : plant.arm().links)
    if (l.modes.basis == BasisKind::PinnedPinned || l.modes.basis == BasisKind::PinnedFree)
      throw InputError(std::string(kTts) + "(6.124) assumes hub-frame bases (the torque does not enter the flexible "
                                            "equations); a pinned basis does");
  kp_ = detail::per_joint(gains_.kp, n, kTts, "kp", false);
  kd_ = detail::per_joint(gains_.kd, n, kTts, "kd", false);
  setpoint_ = detail::per_joint(gains_.setpoint, n, kTts, "setpoint", true);
  K_ = plant.stiffness_matrix().bottomRightCorner(ne, ne);
  const double k_m = K_.diagonal().minCoeff();  // the smallest stiffness coefficient: K = K_m K̄ (6.126)
  if (!(k_m > 0.0)) throw InputError(std::string(kTts) + "the stiffness K must be positive definite");
  epsilon_ = 1.0 / std::sqrt(k_m);
  k_llt_.compute(K_);

  // the fast design at θ* (δ = 0)
  Eigen::VectorXd theta_star = gains_.design_theta;
  if (theta_star.size() == 0) {
    theta_star = setpoint_;
    if (gains_.reference) {
      Eigen::VectorXd a(n), b(n);
      gains_.reference(1e300, theta_star, a, b);
    }
  }
  if (theta_star.size() != n) throw InputError(std::string(kTts) + "design_theta needs one angle per joint");
  Eigen::VectorXd q_star = Eigen::VectorXd::Zero(nq);
  q_star.head(n) = theta_star;
  fast_subsystem(plant, q_star, A_f_, B_f_);
  Eigen::VectorXcd p = gains_.fast_poles;
  if (!gains_.fast_control) p = A_f_.eigenvalues();
  if (p.size() == 0) {
    const Eigen::VectorXcd open = A_f_.eigenvalues();
    p.resize(open.size());
    const double z = gains_.fast_damping;
    for (Eigen::Index i = 0; i < open.size(); ++i) {
      const double w = std::abs(open(i));
      p(i) = std::complex<double>(-z * w, (open(i).imag() >= 0.0 ? 1.0 : -1.0) * w * std::sqrt(1.0 - z * z));
    }
  }
  if (p.size() != 2 * ne)
    throw InputError(std::string(kTts) + std::to_string(p.size()) + " fast poles for " + std::to_string(2 * ne) +
                     " fast states (2 × the deflection coordinates)");
  try {
    F_f_ = gains_.fast_control ? place_poles(A_f_, B_f_, p) : Eigen::MatrixXd::Zero(n, 2 * ne);
  } catch (const InputError& e) {
    throw InputError(std::string(kTts) + "fast design: " + e.what());
  }
  if (!gains_.fast_control) F_f_.setZero();
  fast_poles_ = (A_f_ + B_f_ * F_f_).eigenvalues();

  H_ = M_ = Eigen::MatrixXd::Zero(nq, nq);
  h_llt_.compute(Eigen::MatrixXd::Identity(nq, nq));  // sized (and initialised: a default LLT's info is not)
  mdd_llt_.compute(Eigen::MatrixXd::Identity(ne, ne));
  th_d_ = thd_d_ = thdd_d_ = a_ = u_s_ = u_f_ = zero_u_ = Eigen::VectorXd::Zero(n);
  q0_ = qd0_ = qdd0_ = b_ = Eigen::VectorXd::Zero(nq);
  z_s_ = w_ = previous_delta_ = Eigen::VectorXd::Zero(ne);
  first_sample_ = true;
  x_f_ = Eigen::VectorXd::Zero(2 * ne);
}

void TwoTimeScale::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  const Eigen::Index n = kp_.size(), nq = q0_.size(), ne = nq - n;
  if (gains_.reference) {
    gains_.reference(m.t, th_d_, thd_d_, thdd_d_);
  } else {
    th_d_ = setpoint_;
    thd_d_.setZero();
    thdd_d_.setZero();
  }
  // the equivalent rigid arm at (θ, δ = 0, θ̇, δ̇ = 0): H, and b = c + g (+ friction) = −H q̈₀
  q0_.setZero();
  q0_.head(n) = m.q.head(n);
  qd0_.setZero();
  qd0_.head(n) = m.qd.head(n);
  plant_->inertia_matrix(*ws_, q0_, H_);
  plant_->forward_dynamics(*ws_, q0_, qd0_, zero_u_, qdd0_);
  b_.noalias() = -H_ * qdd0_;
  // slow control (6.132)
  a_ = thdd_d_;
  a_.array() += kd_.array() * (thd_d_ - m.qd.head(n)).array() + kp_.array() * (th_d_ - m.q.head(n)).array();
  u_s_ = b_.head(n);
  u_s_.noalias() += H_.topLeftCorner(n, n) * a_;
  // the slow manifold (6.129) z_s = M_δδ⁻¹ M_θδᵀ (u_s − b_θ) − b_δ (M = H⁻¹), evaluated along the reference: u_s − b_θ
  // = H_θθ θ̈_d there. With the measured θ, θ̇ instead, the fast gains would act on the vibration the hub rate carries
  // through u_s — a fast loop the boundary-layer design (6.133) does not see, and which destabilised the two-link arm.
  q0_.head(n) = th_d_;
  qd0_.head(n) = thd_d_;
  plant_->inertia_matrix(*ws_, q0_, H_);
  plant_->forward_dynamics(*ws_, q0_, qd0_, zero_u_, qdd0_);
  b_.noalias() = -H_ * qdd0_;
  h_llt_.compute(H_);
  M_.setIdentity();
  h_llt_.solveInPlace(M_);
  mdd_llt_.compute(M_.bottomRightCorner(ne, ne));
  a_.noalias() = H_.topLeftCorner(n, n) * thdd_d_;
  w_.noalias() = M_.topRightCorner(n, ne).transpose() * a_;
  mdd_llt_.solveInPlace(w_);
  z_s_ = w_ - b_.tail(ne);
  k_llt_.solveInPlace(z_s_);  // δ_s = K⁻¹ z_s
  // fast control on (δ − δ_s, δ̇) (6.133)-(6.134)
  x_f_.head(ne) = m.q.tail(ne) - z_s_;
  if (gains_.fast_rate_from_deflection) {  // output feedback: δ̇ from two samples of δ
    if (first_sample_) x_f_.tail(ne).setZero();
    else x_f_.tail(ne) = (m.q.tail(ne) - previous_delta_) * gains_.rate;
    previous_delta_ = m.q.tail(ne);
  } else {
    x_f_.tail(ne) = m.qd.tail(ne);
  }
  first_sample_ = false;
  u_f_.noalias() = F_f_ * x_f_;
  tau = u_s_ + u_f_;
}

std::string TwoTimeScale::describe() const {
  std::ostringstream o;
  o.precision(4);
  o << "two-time-scale composite control (eps " << epsilon_ << " = 1/sqrt(K_m); slow inverse dynamics kp "
    << (gains_.kp.empty() ? 0.0 : gains_.kp[0]) << " 1/s^2, kd " << (gains_.kd.empty() ? 0.0 : gains_.kd[0]) << " 1/s";
  if (fast_poles_.size()) o << "; fast poles placed, slowest decay " << -fast_poles_.real().maxCoeff() << " 1/s";
  o << (gains_.reference ? "; tracking a reference" : "")
    << (gains_.fast_rate_from_deflection ? ", deflection rates by backward difference" : ", full state");
  if (gains_.rate > 0.0) o << ", sampled at " << gains_.rate << " Hz";
  o << ")";
  return o.str();
}

CsvTable fast_pole_scan(const Plant& plant, const Eigen::MatrixXd& fast_gain, int points) {
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  if (points < 1) throw InputError("fast_pole_scan: points must be >= 1");
  CsvTable t;
  for (int j = 1; j <= n; ++j) t.names.push_back("theta" + std::to_string(j));
  for (int k = 1; k <= 2 * ne; ++k) t.names.push_back("re" + std::to_string(k)), t.names.push_back("im" + std::to_string(k));
  t.columns.assign(t.names.size(), {});
  long count = 1;
  for (int j = 0; j < n; ++j) count *= points;
  Eigen::MatrixXd A, B;
  for (long c = 0; c < count; ++c) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
    long r = c;
    for (int j = 0; j < n; ++j, r /= points) q(j) = -M_PI + 2.0 * M_PI * static_cast<double>(r % points) / points;
    fast_subsystem(plant, q, A, B);
    Eigen::VectorXcd e = (A + B * fast_gain).eigenvalues();
    std::sort(e.data(), e.data() + e.size(), [](const std::complex<double>& x, const std::complex<double>& y) {
      return x.imag() != y.imag() ? x.imag() < y.imag() : x.real() < y.real();
    });
    std::size_t col = 0;
    for (int j = 0; j < n; ++j) t.columns[col++].push_back(q(j));
    for (Eigen::Index k = 0; k < e.size(); ++k) t.columns[col++].push_back(e(k).real()), t.columns[col++].push_back(e(k).imag());
  }
  return t;
}

}  // namespace flexlink
