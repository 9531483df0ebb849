#include "flexlink/modes/polynomial_modes.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <string>

#include "flexlink/error.hpp"
#include "flexlink/modes/fem_modes.hpp"
#include "flexlink/modes/quadrature.hpp"

namespace flexlink {
namespace {

//! Legendre coefficients of ∫_{-1}^s f (one longer): ∫P_0 = P_0 + P_1, ∫P_k = (P_{k+1} − P_{k−1})/(2k+1).
Eigen::VectorXd antiderivative(const Eigen::VectorXd& c) {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(c.size() + 1);
  r(0) += c(0);
  r(1) += c(0);
  for (Eigen::Index k = 1; k < c.size(); ++k) {
    r(k + 1) += c(k) / (2.0 * k + 1.0);
    r(k - 1) -= c(k) / (2.0 * k + 1.0);
  }
  return r;
}

//! Legendre coefficients of df/ds (same length, top one 0): d_{k−1} = (2k−1)(c_k + d_{k+1}/(2k+3)).
Eigen::VectorXd derivative(const Eigen::VectorXd& c) {
  const Eigen::Index n = c.size();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n + 1);
  for (Eigen::Index k = n - 1; k >= 1; --k) d(k - 1) = (2.0 * k - 1.0) * (c(k) + d(k + 1) / (2.0 * k + 3.0));
  return d.head(n);
}

//! P_0(s) … P_n(s).
Eigen::VectorXd legendre(int n, double s) {
  Eigen::VectorXd p(n + 1);
  p(0) = 1.0;
  if (n >= 1) p(1) = s;
  for (int k = 1; k < n; ++k) p(k + 1) = ((2.0 * k + 1.0) * s * p(k) - k * p(k - 1)) / (k + 1.0);
  return p;
}

}  // namespace

PolynomialModes::PolynomialModes(const BeamParameters& beam, const std::vector<LinkSection>& sections_in, int count,
                                 int functions)
    : p_(beam), functions_(functions == 0 ? count + 4 : functions) {
  const std::vector<LinkSection> sections = checked_sections(beam, sections_in, "polynomial modes");
  if (count < 1) throw InputError("polynomial modes: mode count = " + std::to_string(count) + " should be >= 1");
  if (functions_ < 1 || functions_ > 200)
    throw InputError("polynomial modes: functions = " + std::to_string(functions_) + " should be in [1, 200]");
  if (count > functions_)
    throw InputError("polynomial modes: " + std::to_string(count) + " modes asked from " + std::to_string(functions_) +
                     " admissible functions (count must be <= functions)");
  const double l = beam.length;
  const bool rigid_in_space = beam.base != BeamBase::Clamped;
  const bool pinned_tip = beam.tip == BeamTip::Pinned;
  const int m = functions_ + (!rigid_in_space && pinned_tip ? 1 : 0);
  degree_ = m + 1;
  const int nc = degree_ + 1;                    // Legendre coefficients per function
  const int nfam = m + (rigid_in_space ? 1 : 0);  // family size before the tip constraint

  // Family: columns of G[d] are the Legendre coefficients (in s) of d^d g / dx^d.
  std::array<Eigen::MatrixXd, 4> G;
  G[0] = Eigen::MatrixXd::Zero(nc, nfam);
  int col = 0;
  if (rigid_in_space) {  // ξ = (P_0 + P_1)/2
    G[0](0, col) = G[0](1, col) = 0.5;
    ++col;
  }
  for (int k = 0; k < m; ++k, ++col) {  // d²g/ds² = P_k/4, g = dg/ds = 0 at s = −1
    Eigen::VectorXd c = Eigen::VectorXd::Zero(k + 1);
    c(k) = 0.25;
    const Eigen::VectorXd g = antiderivative(antiderivative(c));
    G[0].col(col).head(g.size()) = g;
  }
  for (int d = 1; d < 4; ++d) {
    G[d].resize(nc, nfam);
    for (int f = 0; f < nfam; ++f) G[d].col(f) = (2.0 / l) * derivative(G[d - 1].col(f));
  }

  // Ritz matrices: sections by Gauss-Legendre, then the hub and payload point terms.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nfam, nfam), M = Eigen::MatrixXd::Zero(nfam, nfam);
  double mass = beam.tip_mass + 2.0 * std::abs(beam.tip_first_moment) / l + beam.tip_inertia / (l * l);
  double ei_min = sections[0].flexural_rigidity;
  breakpoints_.push_back(0.0);
  for (const LinkSection& s : sections) {
    const Quadrature q = gauss_legendre(degree_ + 1, s.start, s.end);
    for (std::size_t i = 0; i < q.x.size(); ++i) {
      const Eigen::VectorXd p = legendre(degree_, 2.0 * q.x[i] / l - 1.0);
      const Eigen::VectorXd v0 = G[0].transpose() * p, v2 = G[2].transpose() * p;
      M.noalias() += (q.w[i] * s.linear_density) * v0 * v0.transpose();
      K.noalias() += (q.w[i] * s.flexural_rigidity) * v2 * v2.transpose();
    }
    mass += s.linear_density * (s.end - s.start);
    ei_min = std::min(ei_min, s.flexural_rigidity);
    breakpoints_.push_back(s.end);
  }
  const Eigen::VectorXd p0 = legendre(degree_, -1.0), p1 = legendre(degree_, 1.0);
  const Eigen::VectorXd slope0 = G[1].transpose() * p0, tip = G[0].transpose() * p1, tip_slope = G[1].transpose() * p1;
  if (beam.base == BeamBase::Hub) M.noalias() += beam.hub_inertia * slope0 * slope0.transpose();
  if (!pinned_tip) {
    M.noalias() += beam.tip_mass * tip * tip.transpose();
    M.noalias() += beam.tip_first_moment * (tip * tip_slope.transpose() + tip_slope * tip.transpose());
  }
  M.noalias() += beam.tip_inertia * tip_slope * tip_slope.transpose();

  // Pinned tip: coefficients a = Z v with Z an orthonormal basis of {a : Y(ℓ) = tipᵀa = 0}.
  Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(nfam, nfam);
  if (pinned_tip) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(tip);
    const Eigen::MatrixXd Q = qr.householderQ();
    Z = Q.rightCols(nfam - 1);
  }
  const Eigen::MatrixXd Kr = Z.transpose() * K * Z, Mr = Z.transpose() * M * Z;
  const int n = static_cast<int>(Kr.rows());
  const int rigid_expected = rigid_in_space && !pinned_tip ? 1 : 0;

  // Shift-inverted, Jacobi-scaled generalised problem, as in fem_modes.hpp.
  const double sigma = ei_min / (mass * l * l * l);
  Eigen::MatrixXd B = Kr + sigma * Mr;
  const Eigen::VectorXd scale = B.diagonal().cwiseSqrt().cwiseInverse();
  B = scale.asDiagonal() * B * scale.asDiagonal();
  const Eigen::MatrixXd A = scale.asDiagonal() * Mr * scale.asDiagonal();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(A, B);
  if (es.info() != Eigen::Success) throw Error("polynomial modes: the generalised eigensolver failed");

  for (int d = 0; d < 4; ++d) y_coef_[d].resize(count, nc);
  int rigid = 0;
  for (int i = n - 1; i >= 0 && size() < count; --i) {
    const double w2 = 1.0 / es.eigenvalues()(i) - sigma;
    if (std::abs(w2) <= 1e-6 * sigma) {
      ++rigid;
      continue;
    }
    if (w2 < 0.0) throw Error("polynomial modes: negative eigenvalue ω² = " + std::to_string(w2));
    Eigen::VectorXd a = Z * scale.cwiseProduct(es.eigenvectors().col(i));
    a /= std::sqrt(a.dot(M * a));  // unit generalised mass, hub and payload included
    double k = beam.base == BeamBase::Clamped ? 0.0 : slope0.dot(a);
    const double tip_phi = tip.dot(a) - (beam.hub_frame() ? l * k : 0.0);  // φ(ℓ)
    if (pinned_tip ? k < 0.0 : tip_phi < 0.0) {
      a = -a;
      k = -k;
    }
    const int j = size();
    for (int d = 0; d < 4; ++d) y_coef_[d].row(j) = (G[d] * a).transpose();
    omega_.push_back(std::sqrt(w2));
    k_.push_back(k);
  }
  if (rigid != rigid_expected || size() < count)
    throw Error("polynomial modes: found " + std::to_string(rigid) + " rigid modes where the boundary conditions give " +
                std::to_string(rigid_expected) + " (ill-conditioned data?)");
  phi_coef_ = y_coef_;
  if (beam.hub_frame()) {  // φ = Y − x Y'(0), x = ℓ(P_0 + P_1)/2
    for (int j = 0; j < count; ++j) {
      phi_coef_[0](j, 0) -= 0.5 * l * k_[j];
      phi_coef_[0](j, 1) -= 0.5 * l * k_[j];
      phi_coef_[1](j, 0) -= k_[j];
    }
  }
}

void PolynomialModes::evaluate(double x, Eigen::Ref<Eigen::MatrixXd> out) const {
  const double s = 2.0 * x / p_.length - 1.0;
  out.setZero();
  double previous = 0.0, p = 1.0;  // P_{k−1}(s), P_k(s)
  for (int k = 0; k <= degree_; ++k) {
    for (int d = 0; d < 4; ++d) out.col(d) += p * phi_coef_[d].col(k);
    const double next = ((2.0 * k + 1.0) * s * p - k * previous) / (k + 1.0);
    previous = p;
    p = next;
  }
}

double PolynomialModes::absolute_shape(int j, double x, int d) const {
  const double s = 2.0 * x / p_.length - 1.0;
  double sum = 0.0, previous = 0.0, p = 1.0;
  for (int k = 0; k <= degree_; ++k) {
    sum += p * y_coef_[d](j, k);
    const double next = ((2.0 * k + 1.0) * s * p - k * previous) / (k + 1.0);
    previous = p;
    p = next;
  }
  return sum;
}

}  // namespace flexlink
