#include "flexlink/control/force_position.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "flexlink/control/pole_placement.hpp"
#include "flexlink/dynamics/coordinate_partition.hpp"
#include "flexlink/error.hpp"

namespace flexlink {
namespace {

const char* const kForcePositionWho = "controller 'force_position': ";

Eigen::VectorXd per_joint(const std::vector<double>& v, int n, const char* what) {
  if (v.size() == 1) return Eigen::VectorXd::Constant(n, v[0]);
  if (static_cast<int>(v.size()) != n)
    throw InputError(std::string(kForcePositionWho) + what + ": " + std::to_string(v.size()) + " values for " + std::to_string(n) + " joints");
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

// The arm linearised at rest at q (no gravity) under the slow PD: ẋ = A x + B u_f on x = (z, ż), z the partition's
// independent coordinates (free: q; q = T z to first order), whose last n_f are q_f; Y x = (ζ, ζ̇).
struct UnderPd {
  Eigen::MatrixXd A, B, Y;
};

UnderPd linearise_under_pd(const MultilinkPlant& plant, const Eigen::VectorXd& q, const std::vector<Surface>& surfaces,
                           const SlowLoop& slow) {
  const int n = plant.joints(), nq = plant.dofs(), nf = nq - n;
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(nq, nq);
  if (!surfaces.empty()) {
    const TipConstraint con(plant, surfaces);
    const CoordinatePartition part(con, CoordinatePartition::choose_dependent(con, q));
    T.resize(nq, part.independent());
    part.tangent(q, T);
  }
  const int nz = static_cast<int>(T.cols()), nx = 2 * nz;
  Eigen::MatrixXd H(nq, nq), Kq = Eigen::MatrixXd::Zero(nq, nq), C = Eigen::MatrixXd::Zero(n, nq);
  plant.inertia_matrix(*plant.make_workspace(), q, H);
  const Eigen::MatrixXd K = plant.stiffness_matrix().bottomRightCorner(nf, nf);
  Kq.bottomRightCorner(nf, nf) = K;
  for (int k = 0; k < nq; ++k) {  // the rows the PD reads (joint_angle is linear in q)
    Eigen::VectorXd e = q;
    e(k) += 1.0;
    for (int j = 0; j < n; ++j) C(j, k) = slow.chord_angles ? (k == j ? 1.0 : 0.0) : plant.joint_angle(j, e) - plant.joint_angle(j, q);
  }
  const Eigen::MatrixXd Mc = T.transpose() * H * T, CT = C * T;
  const Eigen::MatrixXd Minv_B = Mc.ldlt().solve(T.transpose() * plant.input_matrix());
  UnderPd s;
  s.A = Eigen::MatrixXd::Zero(nx, nx);
  s.A.topRightCorner(nz, nz).setIdentity();
  s.A.bottomLeftCorner(nz, nz) = -Mc.ldlt().solve(T.transpose() * Kq * T) - Minv_B * slow.kp.asDiagonal() * CT;
  s.A.bottomRightCorner(nz, nz) = -Minv_B * slow.kd.asDiagonal() * CT;
  s.B = Eigen::MatrixXd::Zero(nx, n);
  s.B.bottomRows(nz) = Minv_B;
  s.Y = Eigen::MatrixXd::Zero(2 * nf, nx);
  s.Y.block(0, nz - nf, nf, nf) = K;
  s.Y.block(nf, nx - nf, nf, nf) = K;
  return s;
}

// Its fast subsystem on (ζ, ζ̇) (see the header).
void fast_system_under_pd(const MultilinkPlant& plant, const Eigen::VectorXd& q, const std::vector<Surface>& surfaces,
                          const SlowLoop& slow, Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  const int nf = plant.dofs() - plant.joints();
  const UnderPd lin = linearise_under_pd(plant, q, surfaces, slow);
  const Eigen::MatrixXd& Acl = lin.A;
  const Eigen::MatrixXd& Bcl = lin.B;
  const int nx = static_cast<int>(Acl.rows());
  // a real basis of eigenvectors, ordered by the eigenvalues' modulus (a conjugate pair as its real and imaginary parts)
  const Eigen::EigenSolver<Eigen::MatrixXd> es(Acl);
  const Eigen::VectorXcd& ev = es.eigenvalues();
  const Eigen::MatrixXcd& X = es.eigenvectors();
  std::vector<int> order;
  for (int i = 0; i < nx; ++i) if (ev(i).imag() >= 0.0) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(ev(a)) > std::abs(ev(b)); });
  Eigen::MatrixXd V(nx, nx);
  int col = 0;
  double fast_min = 0.0, slow_max = 0.0;
  for (int i : order) {
    if (col < 2 * nf) fast_min = std::abs(ev(i));
    else slow_max = std::max(slow_max, std::abs(ev(i)));
    V.col(col++) = X.col(i).real();
    if (ev(i).imag() > 0.0) V.col(col++) = X.col(i).imag();
    if (col == 2 * nf + 1 && ev(i).imag() > 0.0)
      throw InputError(std::string(kForcePositionWho) + "the slow PD's fast subsystem: a pole pair straddles the fast/slow split");
  }
  if (nx > 2 * nf && !(slow_max < 0.5 * fast_min))
    throw InputError(std::string(kForcePositionWho) + "the fast and slow poles under the slow PD do not separate (" +
                     std::to_string(fast_min) + " against " + std::to_string(slow_max) + " rad/s): lower the position bandwidth");
  const Eigen::PartialPivLU<Eigen::MatrixXd> Vlu(V);
  const Eigen::MatrixXd AV = Vlu.solve(Acl * V), BV = Vlu.solve(Bcl);
  // (ζ, ζ̇) = Y V_f w on the fast subspace: the change of coordinates to the state the fast law reads
  const Eigen::MatrixXd Cf = lin.Y * V.leftCols(2 * nf);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Cf);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv(sv.size() - 1) > 1e-10 * sv(0)))
    throw InputError(std::string(kForcePositionWho) + "(ζ, ζ̇) do not coordinatise the fast subsystem under the slow PD");
  const Eigen::PartialPivLU<Eigen::MatrixXd> Clu(Cf);
  A = Cf * AV.topLeftCorner(2 * nf, 2 * nf) * Clu.inverse();
  B = Cf * BV.topRows(2 * nf);
}

}  // namespace

Eigen::VectorXcd closed_loop_poles(const MultilinkPlant& plant, const Eigen::VectorXd& q_r,
                                   const std::vector<Surface>& surfaces, const SlowLoop& slow, const Eigen::MatrixXd& F) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.dofs());
  q.head(plant.joints()) = q_r;
  const UnderPd lin = linearise_under_pd(plant, q, surfaces, slow);
  const Eigen::MatrixXd A = F.size() ? Eigen::MatrixXd(lin.A + lin.B * F * lin.Y) : lin.A;
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
}

void fast_system(const MultilinkPlant& plant, const Eigen::VectorXd& q_r, const std::vector<Surface>& surfaces,
                 Eigen::MatrixXd& A, Eigen::MatrixXd& B, const SlowLoop* slow) {
  const int n = plant.joints(), nq = plant.dofs(), nf = nq - n;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  q.head(n) = q_r;
  if (slow) return fast_system_under_pd(plant, q, surfaces, *slow, A, B);
  Eigen::MatrixXd Hff, G;
  if (surfaces.empty()) {
    fast_model(plant, q, Hff, G);
  } else {
    const TipConstraint con(plant, surfaces);
    CoordinatePartition(con, CoordinatePartition::choose_dependent(con, q)).fast_model(q, Hff, G);
  }
  const Eigen::MatrixXd K = plant.stiffness_matrix().bottomRightCorner(nf, nf);
  A = Eigen::MatrixXd::Zero(2 * nf, 2 * nf);
  A.topRightCorner(nf, nf).setIdentity();
  A.bottomLeftCorner(nf, nf) = -K * Hff;  // (14)
  B = Eigen::MatrixXd::Zero(2 * nf, n);
  B.bottomRows(nf) = K * G;
}

std::pair<double, double> fast_stability_scan(const MultilinkPlant& plant, const Eigen::MatrixXd& F,
                                              const std::vector<Surface>& surfaces, const Eigen::VectorXd& lo,
                                              const Eigen::VectorXd& hi, int points, const SlowLoop* slow) {
  const int n = plant.joints(), nq = plant.dofs();
  if (points < 2) throw InputError("fast_stability_scan: points must be >= 2");
  Eigen::MatrixXd A, B;
  auto max_re = [&](const Eigen::VectorXd& qr, const std::vector<Surface>& s) {
    if (slow) return closed_loop_poles(plant, qr, s, *slow, F).real().maxCoeff();
    fast_system(plant, qr, s, A, B);
    return Eigen::EigenSolver<Eigen::MatrixXd>(A + B * F, false).eigenvalues().real().maxCoeff();
  };
  // free: the whole grid
  double free_max = -std::numeric_limits<double>::infinity();
  std::vector<int> idx(static_cast<std::size_t>(n), 0);
  Eigen::VectorXd qr(n);
  for (;;) {
    for (int j = 0; j < n; ++j) qr(j) = lo(j) + (hi(j) - lo(j)) * idx[static_cast<std::size_t>(j)] / (points - 1.0);
    free_max = std::max(free_max, max_re(qr, {}));
    int j = 0;
    while (j < n && ++idx[static_cast<std::size_t>(j)] == points) idx[static_cast<std::size_t>(j++)] = 0;
    if (j == n) break;
  }
  // on the surfaces: sweep the independent joints, solve the dependent ones at q_f = 0
  double on_max = -std::numeric_limits<double>::infinity();
  if (!surfaces.empty()) {
    const TipConstraint con(plant, surfaces);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
    q.head(n) = 0.5 * (lo + hi);
    const CoordinatePartition part(con, CoordinatePartition::choose_dependent(con, q));
    const std::vector<int>& ind = part.independent_coordinates();
    const int nr2 = n - con.size();
    std::vector<int> k(static_cast<std::size_t>(nr2), 0);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(part.independent());
    for (;;) {
      for (int j = 0; j < nr2; ++j) {
        const int joint = ind[static_cast<std::size_t>(j)];
        z(j) = lo(joint) + (hi(joint) - lo(joint)) * k[static_cast<std::size_t>(j)] / (points - 1.0);
      }
      Eigen::VectorXd qs = q;
      bool ok = true;
      try {
        part.solve_positions(z, qs);
      } catch (const Error&) {
        ok = false;  // the surface out of reach at these angles
      }
      if (ok) {
        bool inside = true;
        for (int j = 0; j < n; ++j) inside &= qs(j) >= lo(j) - 1e-12 && qs(j) <= hi(j) + 1e-12;
        if (inside) on_max = std::max(on_max, max_re(qs.head(n), surfaces));
      }
      int j = 0;
      while (j < nr2 && ++k[static_cast<std::size_t>(j)] == points) k[static_cast<std::size_t>(j++)] = 0;
      if (j == nr2) break;
    }
  }
  return {free_max, on_max};
}

ForcePosition::ForcePosition(ForcePositionGains gains) : g_(std::move(gains)) {
  if (!(g_.rate > 0.0) || !std::isfinite(g_.rate)) throw InputError(std::string(kForcePositionWho) + "needs a rate > 0 Hz (it reads the contact force)");
  if (!(g_.position_bandwidth > 0.0) || !(g_.position_damping > 0.0)) throw InputError(std::string(kForcePositionWho) + "position_bandwidth and damping must be > 0");
  if (!(g_.force_gain >= 0.0)) throw InputError(std::string(kForcePositionWho) + "force_gain must be >= 0");
  if (!(g_.fast_damping > 0.0) || g_.fast_damping >= 1.0) throw InputError(std::string(kForcePositionWho) + "fast_damping must be in (0, 1)");
  if (g_.force_setpoint.size() != g_.surfaces.size())
    throw InputError(std::string(kForcePositionWho) + std::to_string(g_.force_setpoint.size()) + " force set points for " +
                     std::to_string(g_.surfaces.size()) + " surfaces");
  if (g_.setpoint.empty() && !g_.motion) throw InputError(std::string(kForcePositionWho) + "needs a setpoint or a motion");
  for (double k : g_.kp) if (!(k > 0.0)) throw InputError(std::string(kForcePositionWho) + "kp must be > 0");
  for (double k : g_.kd) if (!(k > 0.0)) throw InputError(std::string(kForcePositionWho) + "kd must be > 0");
}

ControllerReads ForcePosition::reads() const {
  ControllerReads r;
  r.joint_angles = r.joint_rates = true;
  r.full_state = true;
  r.contact_forces = !g_.surfaces.empty();
  return r;
}

void ForcePosition::reset(const Plant& plant) {
  plant_ = dynamic_cast<const MultilinkPlant*>(&plant);
  if (!plant_) throw InputError(std::string(kForcePositionWho) + "needs the multilink model (MultilinkPlant)");
  ws_ = WorkspaceHandle(plant);
  n_ = plant.joints(), nq_ = plant.dofs(), nf_ = nq_ - n_;
  qM_ = qdM_ = Eigen::VectorXd::Zero(n_);
  if (!g_.setpoint.empty()) qM_ = per_joint(g_.setpoint, n_, "setpoint");
  const Eigen::VectorXd design = g_.design.empty() ? (g_.setpoint.empty() ? Eigen::VectorXd(Eigen::VectorXd::Zero(n_)) : qM_)
                                                   : per_joint(g_.design, n_, "design");
  q0_ = Eigen::VectorXd::Zero(nq_);
  q0_.head(n_) = design;
  Eigen::MatrixXd H(nq_, nq_);
  plant.inertia_matrix(*plant.make_workspace(), q0_, H);
  const double w = g_.position_bandwidth, z = g_.position_damping;
  kp_ = g_.kp.empty() ? Eigen::VectorXd(w * w * H.diagonal().head(n_)) : per_joint(g_.kp, n_, "kp");  // 900 M̄_ii
  kd_ = g_.kd.empty() ? Eigen::VectorXd(2 * z * w * H.diagonal().head(n_)) : per_joint(g_.kd, n_, "kd");  // 36 M̄_ii
  lam_d_ = Eigen::Map<const Eigen::VectorXd>(g_.force_setpoint.data(), static_cast<Eigen::Index>(g_.force_setpoint.size()));
  xF_ = uF_ = Eigen::VectorXd::Zero(lam_d_.size());
  // fast gain: pole placement on (14) at the design configuration, each open-loop ω_i at damping ζ_f
  F_ = Eigen::MatrixXd::Zero(n_, 2 * nf_);
  if (g_.fast && nf_ > 0) {
    Eigen::MatrixXd A, B;
    const std::vector<Surface> on = g_.design_in_contact ? g_.surfaces : std::vector<Surface>{};
    fast_system(*plant_, design, on, A, B);  // (14): its eigenvalues ±jω_i are the open-loop frequencies kept
    const Eigen::VectorXcd open = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    Eigen::VectorXcd poles(open.size());
    const double zf = g_.fast_damping;
    for (Eigen::Index i = 0; i < open.size(); ++i) {
      const double wi = std::abs(open(i));
      poles(i) = std::complex<double>(-zf * wi, (open(i).imag() >= 0 ? 1.0 : -1.0) * wi * std::sqrt(1 - zf * zf));
    }
    if (g_.fast_model == ForcePositionGains::FastModel::SlowLoopClosed) {
      const SlowLoop slow = slow_loop();
      fast_system(*plant_, design, on, A, B, &slow);
    }
    F_ = place_poles(A, B, poles);
  }
  Kff_ = plant.stiffness_matrix().bottomRightCorner(nf_, nf_);
  zeta_ = zeta_bar_ = zeta_dot_ = eta_ = Eigen::VectorXd::Zero(nf_);
  uf_ = Eigen::VectorXd::Zero(n_);
  grav_ = Eigen::VectorXd::Zero(nq_);
  J_ = Eigen::MatrixXd::Zero(2, nq_);
  const double wf = g_.filter_frequency > 0.0 ? g_.filter_frequency : g_.position_bandwidth;
  alpha_ = 1.0 - std::exp(-wf / g_.rate);
  first_ = true;
}

void ForcePosition::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  const auto q_r = g_.chord_angles ? m.q.head(n_) : m.joint_angle.head(n_);  // the encoders, see the header
  const auto qd_r = g_.chord_angles ? m.qd.head(n_) : m.joint_rate.head(n_);
  if (g_.motion) g_.motion(m.t, qM_, qdM_);
  q0_.head(n_) = q_r;  // (q_r, 0)
  plant_->gravity_vector(*ws_, q0_, grav_);
  tau = kp_.cwiseProduct(qM_ - q_r) + kd_.cwiseProduct(qdM_ - qd_r) + grav_.head(n_);  // (16)
  // force loop (19)-(21): v^F = Ā_rᵀu^F, the integral reset off the surface
  if (lam_d_.size() > 0) {
    plant_->point_jacobian(*ws_, n_ - 1, plant_->basis(n_ - 1).length(), q0_, J_);
    const double h = 1.0 / g_.rate;
    for (Eigen::Index k = 0; k < lam_d_.size(); ++k) {
      const double lam = m.contact_force(k);
      if (m.t + 1e-12 < g_.force_start || !(lam > 0.0)) {
        xF_(k) = 0.0;
      } else {
        xF_(k) += h * (lam - lam_d_(k));  // (21) with (A.2)'s sign
      }
      uF_(k) = g_.force_gain * xF_(k);
      const Eigen::Vector2d nk = g_.surfaces[static_cast<std::size_t>(k)].normal.normalized();
      for (int j = 0; j < n_; ++j) tau(j) += (nk.x() * J_(0, j) + nk.y() * J_(1, j)) * uF_(k);  // (20)
    }
  }
  // fast control (23) on ζ = K q_f, ζ̄ its low pass
  if (g_.fast && nf_ > 0) {
    zeta_.noalias() = Kff_ * m.q.tail(nf_);
    zeta_dot_.noalias() = Kff_ * m.qd.tail(nf_);
    if (first_) zeta_bar_ = zeta_;
    eta_ = zeta_ - zeta_bar_;  // η₁ (a named buffer: a product with an expression would allocate its temporary)
    uf_.noalias() = F_.leftCols(nf_) * eta_;
    uf_.noalias() += F_.rightCols(nf_) * zeta_dot_;
    tau += uf_;
    zeta_bar_ += alpha_ * (zeta_ - zeta_bar_);
  }
  first_ = false;
}

std::string ForcePosition::describe() const {
  std::ostringstream o;
  o.precision(4);
  o << "force/position (Rocco-Book; position loops " << g_.position_bandwidth << " rad/s, damping " << g_.position_damping;
  if (!g_.surfaces.empty()) {
    o << "; force loop K_I " << g_.force_gain << " to";
    for (Eigen::Index k = 0; k < lam_d_.size(); ++k) o << " " << lam_d_(k) << " N";
  }
  o << "; fast control " << (g_.fast ? (g_.fast_model == ForcePositionGains::FastModel::SlowLoopClosed ? "on, placed under the slow PD" : "on") : "off");
  if (g_.chord_angles) o << "; PD on the chord angles";
  o << ", sampled at " << g_.rate << " Hz)";
  return o.str();
}

}  // namespace flexlink
