// The one-link plant for every analytic basis: (6.47)/(6.52) closed forms, pinned bases, gravity.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "flexlink/dynamics/linear_link.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/modes/beam_modes.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {
double first_arm_frequency(const OneLinkPlant& plant) {
  const LinearLinkModel& lm = plant.linear_model();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(lm.K, lm.M);
  return std::sqrt(es.eigenvalues()(1));
}
}  // namespace

// The plant's integral-built M equals (6.47) (unconstrained) and (6.52) (constrained) to 1e-10·J, with K, B too.
TEST(OneLink, MatchesClosedFormLinearModels) {
  for (BasisKind kind : {BasisKind::Unconstrained, BasisKind::Constrained}) {
    const OneLinkPlant plant(test::deluca_panzer(5, kind));
    const BeamModes modes(test::deluca_panzer_beam(kind == BasisKind::Constrained), 5);
    const LinearLinkModel ref = linear_link_model(modes);
    const LinearLinkModel& lm = plant.linear_model();
    EXPECT_LT((lm.M - ref.M).cwiseAbs().maxCoeff(), 1e-10 * ref.J) << to_string(kind);
    EXPECT_LT((lm.K - ref.K).cwiseAbs().maxCoeff(), 1e-9 * ref.K.maxCoeff()) << to_string(kind);
    EXPECT_LT((lm.B - ref.B).norm(), 1e-12) << to_string(kind);
  }
}

// Pinned-free roots solve tan λ = tanh λ (λ = 3.926602, 7.068583, 10.210176, 1e-6); pinned-pinned ones are jπ
// with shapes √(2/(ρℓ)) sin(jπx/ℓ) (1e-10).
TEST(OneLink, PinnedBasesClosedForms) {
  BeamParameters p;
  p.length = 1.3;
  p.linear_density = 2.0;
  p.flexural_rigidity = 5.0;
  p.base = BeamBase::Pinned;
  const BeamModes pf(p, 3);
  const double pf_ref[] = {3.926602, 7.068583, 10.210176};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(pf.lambda(i), pf_ref[i], 1e-6);
  p.tip = BeamTip::Pinned;
  const BeamModes pp(p, 4);
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(pp.lambda(j), (j + 1) * M_PI, 1e-10);
    for (double x : {0.2, 0.65, 1.1}) {
      const double ref = std::sqrt(2.0 / (p.linear_density * p.length)) * std::sin((j + 1) * M_PI * x / p.length);
      EXPECT_NEAR(pp.shape(x)(j), ref, 1e-10) << "mode " << j + 1 << " x " << x;
    }
  }
}

// Rocco-Book sect. 5: with pinned-pinned modes the tip position depends on the joint angle only (1e-15),
// the torque also acts on the flexible equations (B = (1, φ'(0))), and the joint angle seen by an encoder is
// θ + φ'(0)ᵀδ.
TEST(OneLink, PinnedPinnedTipDependsOnJointAngleOnly) {
  const OneLinkPlant plant(test::deluca_panzer(3, BasisKind::PinnedPinned));
  Eigen::VectorXd q(4);
  q << 0.4, 0.01, -0.02, 0.005;
  const Eigen::Vector2d tip = plant.point_position(0, 0.7, q);
  EXPECT_NEAR(tip.x(), 0.7 * std::cos(0.4), 1e-15);
  EXPECT_NEAR(tip.y(), 0.7 * std::sin(0.4), 1e-15);
  const Eigen::VectorXd& B = plant.linear_model().B;
  EXPECT_GT(B.tail(3).cwiseAbs().minCoeff(), 0.0);
  EXPECT_NEAR(plant.joint_angle(0, q), q(0) + B.tail(3).dot(q.tail(3)), 1e-15);
}

// Every analytic basis converges to the exact unconstrained first frequency of the De Luca-Panzer arm
// (Rayleigh-Ritz: from above, monotonically): constrained, pinned-free and pinned-pinned with 1, 2, 4, 8 modes,
// within 1 % at 8 modes; the unconstrained basis is exact with one mode (1e-10).
TEST(OneLink, AnalyticBasesConvergeToExactFrequency) {
  const double exact = BeamModes(test::deluca_panzer_beam(), 1).omega(0);
  EXPECT_NEAR(first_arm_frequency(OneLinkPlant(test::deluca_panzer(1))) / exact, 1.0, 1e-10);
  for (BasisKind kind : {BasisKind::Constrained, BasisKind::PinnedFree, BasisKind::PinnedPinned}) {
    double previous = 1e9;
    for (int n : {1, 2, 4, 8}) {
      const double w = first_arm_frequency(OneLinkPlant(test::deluca_panzer(n, kind)));
      EXPECT_GE(w, exact * (1 - 1e-9)) << to_string(kind) << " " << n;
      EXPECT_LE(w, previous * (1 + 1e-12)) << to_string(kind) << " " << n;
      previous = w;
    }
    EXPECT_LT(previous / exact - 1.0, 0.01) << to_string(kind);
  }
}

// Gravity: g = ∂U/∂q by central differences of potential_energy (h = 1e-6, 1e-7 relative), in a tilted plane.
TEST(OneLink, GravityIsGradientOfPotential) {
  ArmSpec arm = test::deluca_panzer(3);
  arm.gravity = {3.0, -9.0};
  const OneLinkPlant plant(arm);
  Eigen::VectorXd q(4), g(4);
  q << 0.7, 0.003, -0.001, 0.0005;
  plant.gravity_vector(q, g);
  const Eigen::VectorXd K = plant.linear_model().K * q;
  for (int i = 0; i < 4; ++i) {
    Eigen::VectorXd a = q, b = q;
    a(i) += 1e-6;
    b(i) -= 1e-6;
    const double fd = (plant.potential_energy(a) - plant.potential_energy(b)) / 2e-6;
    EXPECT_NEAR(fd, g(i) + K(i), 1e-7 * (std::abs(fd) + 1.0)) << i;
  }
}

// The plant keeps the mode shapes at the tip and at the last other point asked for: points and curvatures read in
// any order equal the basis' own shapes (φ, φ'') at each point, exactly, the tip included.
TEST(OneLink, ShapesReadInAnyOrderAreTheBasis) {
  const ArmSpec arm = test::deluca_panzer(3);
  const OneLinkPlant plant(arm);
  Eigen::VectorXd q(4);
  q << 0.4, 0.003, -0.001, 0.0005;
  const double l = plant.basis(0).length();
  Eigen::MatrixXd phi(3, 4);
  for (double x : {0.02, 0.35, l, 0.02, l, 0.35, 0.35, 0.0}) {
    plant.basis(0).evaluate(x, phi);
    const double w = phi.col(0).dot(q.tail(3));
    EXPECT_EQ(plant.curvature(0, x, q), phi.col(2).dot(q.tail(3))) << x;
    const Eigen::Vector2d p = plant.point_position(0, x, q);
    EXPECT_EQ(p.x(), x * std::cos(q(0)) - w * std::sin(q(0))) << x;
    EXPECT_EQ(p.y(), x * std::sin(q(0)) + w * std::cos(q(0))) << x;
  }
}
