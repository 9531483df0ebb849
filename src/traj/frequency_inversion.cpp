// Non-causal (stable) inversion of the tip output of a one-link arm, sect. 6.5.1 (6.135)-(6.142),
// evaluated in the time domain by splitting the zero dynamics into causal and anti-causal modes.
#include "flexlink/traj/frequency_inversion.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "flexlink/error.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {

using cd = std::complex<double>;

}  // namespace

// ---- desired output ---------------------------------------------------------------------------------

OutputTrajectory::OutputTrajectory(std::vector<Piece> pieces, double y_start) : pieces_(std::move(pieces)) {
  if (pieces_.empty()) throw InputError("desired trajectory: needs at least one piece");
  double y = y_start, yd = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    const Piece& p = pieces_[k];
    if (!(p.h > 0.0) || !std::isfinite(p.h) || !std::isfinite(p.t0)) throw InputError("desired trajectory: piece lengths must be > 0");
    if (k > 0) {
      const double prev = pieces_[k - 1].t0 + pieces_[k - 1].h;
      if (std::abs(p.t0 - prev) > 1e-12 * std::max(1.0, std::abs(prev))) throw InputError("desired trajectory: pieces must be contiguous");
    }
    vel_.push_back(p.acc.integral());
    pos_.push_back(vel_.back().integral());
    y0_.push_back(y);
    yd0_.push_back(yd);
    y += p.h * yd + p.h * p.h * pos_.back()(1.0);
    yd += p.h * vel_.back()(1.0);
    for (double c : p.acc.coefficients()) scale = std::max(scale, std::abs(c) * p.h);
  }
  y0_.push_back(y);
  yd0_.push_back(yd);
  if (std::abs(yd) > 1e-10 * scale) throw InputError("desired trajectory: must end at rest (ẏ_d = " + format_number(yd) + " at the end)");
}

int OutputTrajectory::locate(double t, double& s) const {
  int k = 0;
  while (k + 1 < static_cast<int>(pieces_.size()) && t > pieces_[k].t0 + pieces_[k].h) ++k;
  s = std::min(1.0, std::max(0.0, (t - pieces_[k].t0) / pieces_[k].h));
  return k;
}

double OutputTrajectory::value(double t, int k) const {
  if (t <= start() || t >= end()) {
    if (k > 0) return 0.0;
    return t <= start() ? y0_.front() : y0_.back();
  }
  double s;
  const int p = locate(t, s);
  const double h = pieces_[p].h;
  if (k == 0) return y0_[p] + h * yd0_[p] * s + h * h * pos_[p](s);
  if (k == 1) return yd0_[p] + h * vel_[p](s);
  Bernstein d = pieces_[p].acc;
  for (int j = 2; j < k; ++j) d = d.derivative();
  return std::pow(h, -(k - 2)) * d(s);
}

OutputTrajectory smooth_rest_to_rest(double displacement, double T, int order, double start) {
  if (displacement == 0.0 || !std::isfinite(displacement)) throw InputError("trajectory.displacement: must be non-zero and finite");
  if (!(T > 0.0) || !std::isfinite(T)) throw InputError("trajectory.duration: must be > 0, got " + format_number(T));
  if (order < 1 || order > 20) throw InputError("desired trajectory: smoothstep order must be in [1, 20]");
  const Bernstein acc = Bernstein::smoothstep(order).derivative().derivative();
  std::vector<double> c = acc.coefficients();
  for (double& x : c) x *= displacement / (T * T);
  return OutputTrajectory({{start, T, Bernstein(std::move(c))}});
}

// ---- model ------------------------------------------------------------------------------------------

InversionModel tip_inversion_model(const OneLinkPlant& plant) {
  const LinearLinkModel& lm = plant.linear_model();
  const ModalBasis& b = plant.basis(0);
  InversionModel m{lm.M, lm.D, lm.K, lm.B, Eigen::RowVectorXd::Zero(lm.M.rows())};
  m.c(0) = 1.0;
  m.c.tail(b.size()) = b.shape(b.length(), 0).transpose() / b.length();  // (6.136) with φ(ℓ)/ℓ
  return m;
}

std::complex<double> inverse_response(const InversionModel& m, double omega) {
  if (!(omega > 0.0)) throw InputError("inverse_response: ω must be > 0");
  const cd s(0.0, omega);
  const Eigen::MatrixXcd Z = m.M.cast<cd>() * (s * s) + m.D.cast<cd>() * s + m.K.cast<cd>();
  const Eigen::VectorXcd x = Z.partialPivLu().solve(m.B.cast<cd>());
  const cd G = (m.c.cast<cd>() * x)(0);
  return 1.0 / (s * s * G);  // (6.141): U = r Ÿ, Y = G U
}

// ---- the plan ----------------------------------------------------------------------------------------

FrequencyInversionPlan::FrequencyInversionPlan(const InversionModel& model, OutputTrajectory desired, double tol)
    : model_(model), desired_(std::move(desired)) {
  const int nq = static_cast<int>(model_.M.rows());
  n_ = nq - 1;
  if (n_ < 1 || model_.D.rows() != nq || model_.K.rows() != nq || model_.B.size() != nq || model_.c.size() != nq)
    throw InputError("frequency inversion: model sizes do not match (needs at least one flexible coordinate)");
  if (!(tol > 0.0) || !(tol < 1.0)) throw InputError("frequency inversion: tolerance must be in (0, 1), got " + format_number(tol));
  const double Bt = model_.B(0), ct = model_.c(0);
  if (Bt == 0.0 || ct == 0.0) throw InputError("frequency inversion: needs B_θ ≠ 0 and c_θ ≠ 0");
  // q = T z with z = (y, δ) (6.137); N eliminates u (N B = 0)
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(nq, nq);
  T(0, 0) = 1.0 / ct;
  T.block(0, 1, 1, n_) = -model_.c.tail(n_) / ct;
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n_, nq);
  N.col(0) = -model_.B.tail(n_) / Bt;
  N.rightCols(n_).setIdentity();
  const Eigen::MatrixXd MT = N * model_.M * T, DT = N * model_.D * T, KT = N * model_.K * T;
  if (KT.col(0).norm() > 1e-12 * std::max(1.0, model_.K.norm()))
    throw InputError("frequency inversion: the model has stiffness on the rigid coordinate (gravity?): not a rest-to-rest inverse");
  const Eigen::MatrixXd Mz = MT.rightCols(n_), Dz = DT.rightCols(n_), Kz = KT.rightCols(n_);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(Mz);
  if (!lu.isInvertible() || lu.rcond() < 1e-13)
    throw InputError("frequency inversion: M_z of (6.137) is singular (the output has relative degree > 2)");
  Az_ = Eigen::MatrixXd::Zero(2 * n_, 2 * n_);
  Az_.topRightCorner(n_, n_).setIdentity();
  Az_.bottomLeftCorner(n_, n_) = -lu.solve(Kz);
  Az_.bottomRightCorner(n_, n_) = -lu.solve(Dz);
  ba_ = Eigen::VectorXd::Zero(2 * n_);
  bv_ = Eigen::VectorXd::Zero(2 * n_);
  ba_.tail(n_) = -lu.solve(Eigen::VectorXd(MT.col(0)));
  bv_.tail(n_) = -lu.solve(Eigen::VectorXd(DT.col(0)));

  // the zeros: eigenvalues of the zero dynamics, stable ones first
  const Eigen::EigenSolver<Eigen::MatrixXd> es(Az_);
  if (es.info() != Eigen::Success) throw Error("frequency inversion: eigenvalues of the zero dynamics failed");
  std::vector<int> order(2 * n_);
  for (int k = 0; k < 2 * n_; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return es.eigenvalues()(a).real() < es.eigenvalues()(b).real(); });
  V_.resize(2 * n_, 2 * n_);
  for (int k = 0; k < 2 * n_; ++k) {
    const cd l = es.eigenvalues()(order[k]);
    if (std::abs(l.real()) <= 1e-9 * std::abs(l) + 1e-12) {
      std::ostringstream o;
      o << "frequency inversion: the tip output has a zero on the imaginary axis (" << l.real() << " + " << l.imag()
        << "j): no bounded inverse; add damping or choose another output";
      throw InputError(o.str());
    }
    lambda_.push_back(l);
    stable_.push_back(l.real() < 0.0);
    V_.col(k) = es.eigenvectors().col(order[k]);
  }
  const Eigen::PartialPivLU<Eigen::MatrixXcd> vlu(V_);
  const Eigen::MatrixXcd Vinv = vlu.inverse();
  if (!(V_.norm() * Vinv.norm() < 1e12)) throw Error("frequency inversion: the zero dynamics is (nearly) defective");
  const Eigen::VectorXcd Ba = Vinv * ba_.cast<cd>(), Bv = Vinv * bv_.cast<cd>();
  for (int k = 0; k < 2 * n_; ++k) beta_a_.push_back(Ba(k)), beta_v_.push_back(Bv(k));

  // ÿ_d and its s-derivatives per piece
  for (const auto& p : desired_.pieces()) {
    std::vector<Bernstein> d{p.acc};
    for (int j = 1; j <= p.acc.degree(); ++j) d.push_back(d.back().derivative());
    dacc_.push_back(std::move(d));
  }

  // η at the piece boundaries: causal modes forward from rest, anti-causal ones backward from rest
  const int P = static_cast<int>(desired_.pieces().size());
  eta_.assign(2 * n_, std::vector<cd>(P + 1, cd(0.0)));
  auto particular = [&](int k, int p, double s) {
    // η_p = −(1/λ) Σ_j (λh)^{−j} P^{(j)}(s) for η̇ = λη + β_a ÿ + β_v ẏ on piece p
    const auto& piece = desired_.pieces()[p];
    const double h = piece.h;
    const cd lam = lambda_[k], lh = lam * h;
    const double v = desired_.rate_at_start(p) + h * desired_.velocity_integral(p)(s);
    cd sum = beta_a_[k] * dacc_[p][0](s) + beta_v_[k] * v, w = 1.0;
    const int deg = static_cast<int>(dacc_[p].size());
    for (int j = 1; j <= deg; ++j) {
      w /= lh;
      cd term = beta_v_[k] * h * dacc_[p][j - 1](s);
      if (j < deg) term += beta_a_[k] * dacc_[p][j](s);
      sum += w * term;
    }
    return -sum / lam;
  };
  for (int k = 0; k < 2 * n_; ++k) {
    if (stable_[k]) {
      for (int p = 0; p < P; ++p) {
        const double h = desired_.pieces()[p].h;
        eta_[k][p + 1] = particular(k, p, 1.0) + std::exp(lambda_[k] * h) * (eta_[k][p] - particular(k, p, 0.0));
      }
    } else {
      for (int p = P - 1; p >= 0; --p) {
        const double h = desired_.pieces()[p].h;
        eta_[k][p] = particular(k, p, 0.0) + std::exp(-lambda_[k] * h) * (eta_[k][p + 1] - particular(k, p, 1.0));
      }
    }
  }
  // window: the anti-causal tail before the motion decays like e^{σ_u (t − start)}, the causal one after it
  double su = 0.0, ss = 0.0;
  for (int k = 0; k < 2 * n_; ++k) {
    const double r = std::abs(lambda_[k].real());
    double& m = stable_[k] ? ss : su;
    m = m == 0.0 ? r : std::min(m, r);
  }
  lead_ = su > 0.0 ? std::log(1.0 / tol) / su : 0.0;
  lag_ = ss > 0.0 ? std::log(1.0 / tol) / ss : 0.0;
  const double motion = desired_.end() - desired_.start();
  if (std::max(lead_, lag_) > 1e3 * std::max(1.0, motion))
    throw InputError("frequency inversion: a zero of the output is too close to the imaginary axis (|Re| = " +
                     format_number(std::min(su > 0.0 ? su : 1e300, ss > 0.0 ? ss : 1e300)) + " 1/s): the window would last " +
                     format_number(std::max(lead_, lag_)) + " s");
}

void FrequencyInversionPlan::state(double t, Eigen::VectorXd& x, Eigen::VectorXd& xdot) const {
  const int P = static_cast<int>(desired_.pieces().size());
  Eigen::VectorXcd eta(2 * n_);
  if (t <= desired_.start() || t >= desired_.end()) {
    const bool before = t <= desired_.start();
    const double ref = before ? desired_.start() : desired_.end();
    for (int k = 0; k < 2 * n_; ++k)
      eta(k) = stable_[k] == before ? cd(0.0) : eta_[k][before ? 0 : P] * std::exp(lambda_[k] * (t - ref));
  } else {
    int p = 0;
    while (p + 1 < P && t > desired_.pieces()[p].t0 + desired_.pieces()[p].h) ++p;
    const auto& piece = desired_.pieces()[p];
    const double h = piece.h, s = std::min(1.0, std::max(0.0, (t - piece.t0) / h));
    // the values ÿ^{(j)}(s) once, shared by every mode
    std::vector<double> a;
    for (const Bernstein& d : dacc_[p]) a.push_back(d(s));
    std::vector<double> a0, a1;
    for (const Bernstein& d : dacc_[p]) a0.push_back(d(0.0)), a1.push_back(d(1.0));
    const double v = desired_.rate_at_start(p) + h * desired_.velocity_integral(p)(s);
    const double v0 = desired_.rate_at_start(p), v1 = desired_.rate_at_start(p + 1);
    const int deg = static_cast<int>(a.size());
    auto particular = [&](int k, const std::vector<double>& av, double vv) {
      const cd lam = lambda_[k], lh = lam * h;
      cd sum = beta_a_[k] * av[0] + beta_v_[k] * vv, w = 1.0;
      for (int j = 1; j <= deg; ++j) {
        w /= lh;
        cd term = beta_v_[k] * h * av[j - 1];
        if (j < deg) term += beta_a_[k] * av[j];
        sum += w * term;
      }
      return -sum / lam;
    };
    for (int k = 0; k < 2 * n_; ++k) {
      const cd ep = particular(k, a, v);
      if (stable_[k])
        eta(k) = ep + std::exp(lambda_[k] * (s * h)) * (eta_[k][p] - particular(k, a0, v0));
      else
        eta(k) = ep + std::exp(lambda_[k] * ((s - 1.0) * h)) * (eta_[k][p + 1] - particular(k, a1, v1));
    }
  }
  x = (V_ * eta).real();
  xdot = Az_ * x + ba_ * desired_.value(t, 2) + bv_ * desired_.value(t, 1);
}

void FrequencyInversionPlan::full_state(double tp, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const {
  const double t = tp - lead_ + desired_.start();
  Eigen::VectorXd x, xd;
  state(t, x, xd);
  const double ct = model_.c(0);
  const Eigen::RowVectorXd cd_ = model_.c.tail(n_);
  auto assemble = [&](Eigen::VectorXd* out, double y, const Eigen::VectorXd& d) {
    if (!out) return;
    out->resize(n_ + 1);
    (*out)(0) = (y - cd_.dot(d)) / ct;  // θ = (y − c_δᵀδ)/c_θ (6.136)
    out->tail(n_) = d;
  };
  assemble(q, desired_.value(t, 0), x.head(n_));
  assemble(qd, desired_.value(t, 1), x.tail(n_));
  assemble(qdd, desired_.value(t, 2), xd.tail(n_));
}

Eigen::VectorXd FrequencyInversionPlan::q(double t) const {
  Eigen::VectorXd v;
  full_state(t, &v, nullptr, nullptr);
  return v;
}
Eigen::VectorXd FrequencyInversionPlan::qd(double t) const {
  Eigen::VectorXd v;
  full_state(t, nullptr, &v, nullptr);
  return v;
}
Eigen::VectorXd FrequencyInversionPlan::qdd(double t) const {
  Eigen::VectorXd v;
  full_state(t, nullptr, nullptr, &v);
  return v;
}

double FrequencyInversionPlan::torque(double t) const {
  Eigen::VectorXd q, qd, qdd;
  full_state(t, &q, &qd, &qdd);
  // the hub row of M q̈ + D q̇ + K q = B u; the other rows hold by the zero dynamics
  return (model_.M.row(0).dot(qdd) + model_.D.row(0).dot(qd) + model_.K.row(0).dot(q)) / model_.B(0);
}

std::vector<double> FrequencyInversionPlan::breakpoints() const {
  std::vector<double> b{0.0};
  for (const auto& p : desired_.pieces()) b.push_back(lead_ + p.t0 - desired_.start());
  b.push_back(lead_ + desired_.end() - desired_.start());
  b.push_back(duration());
  return b;
}

double FrequencyInversionPlan::hub_angle(double t) const {
  const Eigen::VectorXd v = q(t);
  return v(0) + model_.B.tail(n_).dot(v.tail(n_)) / model_.B(0);  // θ + φ'(0)ᵀδ (B = (1, φ'(0)))
}

double FrequencyInversionPlan::hub_rate(double t) const {
  const Eigen::VectorXd v = qd(t);
  return v(0) + model_.B.tail(n_).dot(v.tail(n_)) / model_.B(0);
}

}  // namespace flexlink
