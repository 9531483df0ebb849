// Linear one-link models (6.46)-(6.53) and the state space (6.48)-(6.50).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "flexlink/dynamics/linear_link.hpp"
#include "flexlink/modes/modal_integrals.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {
// The inertia matrix a Lagrangian of (θ, δ) gives from the modal integrals (6.79) and the payload (6.65),
// linearised at δ = 0: an independent route to (6.47)/(6.52).
Eigen::MatrixXd lagrangian_inertia(const BeamModes& m) {
  const BeamParameters& p = m.parameters();
  const ModalIntegrals mi = modal_integrals(m, p.linear_density, p.flexural_rigidity);
  const int n = m.size();
  const double l = p.length;
  Eigen::MatrixXd H(n + 1, n + 1);
  H(0, 0) = p.hub_inertia + mi.I_o + p.tip_mass * l * l + p.tip_inertia;
  const Eigen::VectorXd h = mi.nu + p.tip_mass * l * mi.phi_tip + p.tip_inertia * mi.phi_tip_slope;
  H.block(0, 1, 1, n) = h.transpose();
  H.block(1, 0, n, 1) = h;
  H.block(1, 1, n, n) = mi.rho + p.tip_mass * mi.phi_tip * mi.phi_tip.transpose() +
                        p.tip_inertia * mi.phi_tip_slope * mi.phi_tip_slope.transpose();
  return H;
}
Eigen::VectorXd generalized_eigenvalues(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  return es.eigenvalues();
}
}  // namespace

// (6.47) equals the Lagrangian inertia from quadrature to 1e-10 (relative to J), unconstrained modes,
// with and without payload inertia; (6.52) likewise for constrained modes with ν_i = EI ψ_i''(0)/ζ_i².
TEST(LinearLink, ClosedFormMatchesModalIntegrals) {
  for (bool clamped : {false, true})
    for (double Jp : {0.0, 5e-4}) {
      const BeamModes m(test::deluca_panzer_beam(clamped, Jp), 6);
      const LinearLinkModel lm = linear_link_model(m);
      const Eigen::MatrixXd H = lagrangian_inertia(m);
      EXPECT_LT((lm.M - H).cwiseAbs().maxCoeff(), 1e-10 * lm.J) << "clamped = " << clamped << ", J_p = " << Jp;
    }
}

// (6.47) is a change of coordinates of (6.46): its frequencies are exactly 0 and the ω_i (1e-10).
TEST(LinearLink, UnconstrainedModelKeepsExactFrequencies) {
  const BeamModes m(test::deluca_panzer_beam(), 5);
  const LinearLinkModel lm = linear_link_model(m);
  const Eigen::VectorXd ev = generalized_eigenvalues(lm.K, lm.M);
  EXPECT_NEAR(ev(0), 0.0, 1e-10);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(std::sqrt(ev(i + 1)) / m.omega(i), 1.0, 1e-10);
}

// (6.52) "displays a slightly different pattern of eigenvalues": its ω_1 is above the exact one, and
// the Rayleigh-Ritz error falls as constrained modes are added (below 1e-3 with 8 modes).
TEST(LinearLink, ConstrainedModelConvergesToUnconstrainedFrequencies) {
  const BeamModes exact(test::deluca_panzer_beam(), 3);
  double previous = 1e9;
  for (int n : {1, 2, 4, 8}) {
    const BeamModes m(test::deluca_panzer_beam(true), n);
    const LinearLinkModel lm = linear_link_model(m);
    const double w1 = std::sqrt(generalized_eigenvalues(lm.K, lm.M)(1));
    const double err = w1 / exact.omega(0) - 1.0;
    EXPECT_GT(err, -1e-12) << n;  // Rayleigh-Ritz bounds from above
    EXPECT_LT(err, previous) << n;
    previous = err;
  }
  EXPECT_LT(previous, 1e-3);
}

// (6.48)-(6.50), corrected: A has eigenvalues 0, 0, ±jω_i; and c (sI − A)⁻¹ b equals the modal sum
// 1/(J s²) + Σ k_i²/(s² + ω_i²) of (6.44)-(6.45) with θ = α + Σ k_i v_i, to 1e-12 relative.
TEST(LinearLink, StateSpaceTransferFunction) {
  const BeamModes m(test::deluca_panzer_beam(), 4);
  const LinearSystem ss = hub_state_space(m);
  const LinearLinkModel lm = linear_link_model(m);
  Eigen::EigenSolver<Eigen::MatrixXd> es(ss.A);
  std::vector<double> im;
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    EXPECT_NEAR(es.eigenvalues()(i).real(), 0.0, 1e-9);
    im.push_back(std::abs(es.eigenvalues()(i).imag()));
  }
  std::sort(im.begin(), im.end());
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(im[2 + 2 * i] / m.omega(i), 1.0, 1e-10);
  for (double s : {0.7, 13.0, 250.0}) {
    const Eigen::MatrixXd sIA = s * Eigen::MatrixXd::Identity(ss.A.rows(), ss.A.cols()) - ss.A;
    const double g = ss.c * sIA.partialPivLu().solve(ss.b);
    double ref = 1.0 / (lm.J * s * s);
    for (int i = 0; i < 4; ++i) ref += m.hub_slope(i) * m.hub_slope(i) / (s * s + m.omega(i) * m.omega(i));
    EXPECT_NEAR(g / ref, 1.0, 1e-12) << "s = " << s;
  }
}
