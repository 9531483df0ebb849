#include "flexlink/dynamics/linear_link.hpp"

#include "flexlink/error.hpp"

namespace flexlink {
namespace {
double zeta_of(const std::vector<double>& zeta, int i) { return zeta.empty() ? 0.0 : zeta.at(i); }
}  // namespace

LinearLinkModel linear_link_model(const BeamModes& modes, const std::vector<double>& zeta, double b) {
  const int n = modes.size();
  if (!zeta.empty() && static_cast<int>(zeta.size()) != n)
    throw InputError("linear_link_model: " + std::to_string(zeta.size()) + " damping ratios for " +
                     std::to_string(n) + " modes");
  const BeamParameters& p = modes.parameters();
  if (p.base == BeamBase::Pinned || p.tip == BeamTip::Pinned)
    throw InputError("linear_link_model: (6.47)/(6.52) need clamped or hub-inertia modes with a loaded tip");
  const double l = p.length;
  LinearLinkModel lm;
  lm.J = p.hub_inertia + p.linear_density * l * l * l / 3.0 + p.tip_mass * l * l + p.tip_inertia;
  lm.M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  lm.D = Eigen::MatrixXd::Zero(n + 1, n + 1);
  lm.K = Eigen::MatrixXd::Zero(n + 1, n + 1);
  lm.B = Eigen::VectorXd::Zero(n + 1);
  lm.B(0) = 1.0;
  lm.M(0, 0) = lm.J;
  lm.D(0, 0) = b;
  for (int i = 0; i < n; ++i) {
    const double w = modes.omega(i);
    lm.K(i + 1, i + 1) = w * w;
    lm.D(i + 1, i + 1) = 2.0 * zeta_of(zeta, i) * w;
  }
  if (p.base == BeamBase::Hub) {
    // (6.47): θ = α + kᵀv turns diag(J, I) of (6.46) into [[J, −J kᵀ], [−J k, I + J k kᵀ]].
    Eigen::VectorXd k(n);
    for (int i = 0; i < n; ++i) k(i) = modes.hub_slope(i);
    lm.M.block(0, 1, 1, n) = -lm.J * k.transpose();
    lm.M.block(1, 0, n, 1) = -lm.J * k;
    lm.M.block(1, 1, n, n) = Eigen::MatrixXd::Identity(n, n) + lm.J * k * k.transpose();
  } else {
    // (6.52) with unit-mass modes: [[J, νᵀ], [ν, I]], ν_i = EI ψ_i''(0) / ζ_i².
    for (int i = 0; i < n; ++i) {
      const double w = modes.omega(i);
      const double nu = p.flexural_rigidity * modes.absolute_shape(i, 0.0, 2) / (w * w);
      lm.M(0, i + 1) = lm.M(i + 1, 0) = nu;
    }
    lm.M.block(1, 1, n, n).setIdentity();
  }
  return lm;
}

LinearSystem hub_state_space(const BeamModes& modes, const std::vector<double>& zeta) {
  if (modes.parameters().base != BeamBase::Hub) throw InputError("hub_state_space: needs unconstrained modes (6.46)");
  const int n = modes.size(), nx = 2 * (n + 1);
  const LinearLinkModel lm = linear_link_model(modes, zeta);
  LinearSystem ss;
  ss.A = Eigen::MatrixXd::Zero(nx, nx);
  ss.b = Eigen::VectorXd::Zero(nx);
  ss.c = Eigen::RowVectorXd::Zero(nx);
  ss.A.block(0, n + 1, n + 1, n + 1).setIdentity();
  ss.b(n + 1) = 1.0 / lm.J;
  ss.c(0) = 1.0;
  for (int i = 0; i < n; ++i) {
    ss.A(n + 2 + i, 1 + i) = -lm.K(i + 1, i + 1);
    ss.A(n + 2 + i, n + 2 + i) = -lm.D(i + 1, i + 1);
    ss.b(n + 2 + i) = modes.hub_slope(i);
    ss.c(1 + i) = modes.hub_slope(i);
  }
  return ss;
}

}  // namespace flexlink
