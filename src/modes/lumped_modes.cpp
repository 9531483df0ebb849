#include "flexlink/modes/lumped_modes.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "flexlink/error.hpp"

namespace flexlink {
namespace {

// d-th derivative of the cantilever Green's function G(x, a) times EI.
double green(double x, double a, int d) {
  if (x <= a) {
    switch (d) {
      case 0: return x * x * (3.0 * a - x) / 6.0;
      case 1: return (2.0 * a * x - x * x) / 2.0;
      case 2: return a - x;
      default: return -1.0;
    }
  }
  switch (d) {
    case 0: return a * a * (3.0 * x - a) / 6.0;
    case 1: return a * a / 2.0;
    default: return 0.0;
  }
}

}  // namespace

LumpedModes::LumpedModes(double length, double EI, const std::vector<PointMass>& masses)
    : length_(length), EI_(EI), masses_(masses) {
  if (!(EI > 0.0)) throw InputError("lumped basis: EI = " + std::to_string(EI) + " should be > 0");
  if (masses.empty()) throw InputError("lumped basis: needs at least one point mass");
  for (std::size_t k = 0; k < masses.size(); ++k) {
    const PointMass& m = masses[k];
    if (!(m.position > 0.0) || m.position > length * (1.0 + 1e-12) || (k > 0 && !(m.position > masses[k - 1].position)))
      throw InputError("lumped basis: point mass " + std::to_string(k) + " at x = " + std::to_string(m.position) +
                       " m must lie in (0, " + std::to_string(length) + "] after the previous one");
    if (!(m.mass > 0.0)) throw InputError("lumped basis: point mass " + std::to_string(k) + " should be > 0 kg");
    x_.push_back(m.position);
  }
  const int n = size();
  Eigen::MatrixXd flex(n, n), M = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    M(i, i) = masses[i].mass;
    for (int k = 0; k < n; ++k) flex(i, k) = green(x_[i], x_[k], 0) / EI;
  }
  Ky_ = flex.inverse();
  Ky_ = 0.5 * (Ky_ + Ky_.transpose());
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Ky_, M);  // K v = ω² M v, vᵀ M v = 1
  F_.resize(n, n);
  for (int j = 0; j < n; ++j) {
    omega_.push_back(std::sqrt(es.eigenvalues()(j)));
    Eigen::VectorXd v = es.eigenvectors().col(j);
    // φ_j(ℓ): deflection beyond the last mass continues linearly
    Eigen::VectorXd f = Ky_ * v;
    double tip = 0.0;
    for (int k = 0; k < n; ++k) tip += f(k) * green(length_, x_[k], 0) / EI_;
    if (tip < 0.0) f = -f;
    F_.col(j) = f;
  }
}

void LumpedModes::evaluate(double x, Eigen::Ref<Eigen::MatrixXd> out) const {
  const int n = size();
  for (int d = 0; d < 4; ++d)
    for (int j = 0; j < n; ++j) {
      double s = 0.0;
      for (int k = 0; k < n; ++k) s += F_(k, j) * green(x, x_[k], d);
      out(j, d) = s / EI_;
    }
}

std::vector<double> LumpedModes::breakpoints() const {
  std::vector<double> b{0.0};
  for (double x : x_)
    if (x < length_ * (1.0 - 1e-12)) b.push_back(x);
  b.push_back(length_);
  return b;
}

FeliuMatrices LumpedModes::feliu_matrices() const {
  const int n = size();
  FeliuMatrices f;
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(x_.data(), n);
  const Eigen::MatrixXd Khat = Ky_ / EI_;  // geometry only
  f.M = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) f.M(i, i) = masses_[i].mass;
  // m_i x_i θ̈_i = −[K_y X (Θ − θ_m 1)]_i + [K_y g_T]_i T + δ_in F with g_T(x) = x²/(2EI).
  const Eigen::VectorXd inv_x = x.cwiseInverse();
  f.A = -(inv_x.asDiagonal() * Khat * x.asDiagonal());
  f.B = inv_x.asDiagonal() * (Khat * x);
  f.P = inv_x.asDiagonal() * (Khat * (0.5 * x.cwiseProduct(x)));
  f.Q = Eigen::VectorXd::Zero(n);
  f.Q(n - 1) = 1.0 / x(n - 1);
  // C = −EI w''(0) = −Σ x_k f_k − T with beam forces f = K_y (y − g_T T), y = X (Θ − θ_m 1).
  f.H = -(x.transpose() * Ky_ * x.asDiagonal());
  f.h_motor = x.dot(Ky_ * x);
  f.h_torque = x.dot(Khat * (0.5 * x.cwiseProduct(x))) - 1.0;
  return f;
}

}  // namespace flexlink
