// Feliu-Rattan-Brown's Wiener-optimal reference and motor-angle feedforward on the two-mass arm (seed 002).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>

#include "flexlink/error.hpp"
#include "flexlink/modes/quadrature.hpp"
#include "flexlink/traj/wiener_feedforward.hpp"
#include "support/feliu.hpp"
#include "support/errors.hpp"

using namespace flexlink;
using cd = std::complex<double>;

namespace {

WienerDesign feliu_design() {
  const OneLinkPlant plant(test::feliu_arm());
  return wiener_design(motor_angle_transfer(plant, plant.basis(0).length()));
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// J of (17) for a filter F by quadrature on the jω axis: (1/π) ∫_0^∞ |(1 − F(jω)) 2/(jω)³|² dω on
// log-spaced panels from 1e-2 to 1e5 rad/s, [0, 1e-2] with E held at its value at 1e-2 (E is smooth at 0
// when 1 − F has a triple zero; below 1e-2 the difference 1 − F would drown in round-off), plus the tail
// 4 q_2²/W (|E| → 2 q_2/ω).
template <class F>
double cost17(F filter, double q2) {
  const cd s0(0.0, 1e-2);
  double J = 1e-2 * std::norm((1.0 - filter(s0)) * 2.0 / (s0 * s0 * s0));
  const double lo = std::log(1e-2), hi = std::log(1e5);
  const Quadrature q = gauss_legendre_composite(20, 400, lo, hi);
  for (std::size_t k = 0; k < q.x.size(); ++k) {
    const double w = std::exp(q.x[k]);
    const cd s(0.0, w);
    const cd E = (1.0 - filter(s)) * 2.0 / (s * s * s);
    J += q.w[k] * w * std::norm(E);
  }
  J += 4.0 * q2 * q2 / 1e5;
  return J / M_PI;
}

}  // namespace

// (36) and (38) from our lumped model (motor_angle_transfer of the Feliu arm): Q(s) = 1 + 0.0561 s + 0.00157 s²,
// the zero 35.683, D(s) = s⁴ + 1637.1 s² + 57903.3 and the gain 45.5 of Ĝ_n, each within 1 %; Q is the closed
// form 1 + 2s/b + 2s²/b² (1e-12) and the filter is (36): G_n Ĝ_n = Q(s)(b − s)/(b + s) at test points (1e-12).
TEST(WienerFeedforward, ReproducesPublishedFilterAndFeedforward) {
  const WienerDesign d = feliu_design();
  ASSERT_EQ(d.unstable_zeros.size(), 1u);
  ASSERT_EQ(d.stable_zeros.size(), 1u);
  const double b = d.unstable_zeros[0].real();
  EXPECT_LT(rel(b, 35.683), 0.01);
  EXPECT_LT(rel(-d.stable_zeros[0].real(), 35.683), 0.01);
  ASSERT_EQ(d.realisable.size(), 3u);
  EXPECT_LT(rel(d.realisable[1], 0.0561), 0.01);
  EXPECT_LT(rel(d.realisable[2], 0.00157), 0.01);
  EXPECT_NEAR(d.realisable[1], 2.0 / b, 1e-12);
  EXPECT_NEAR(d.realisable[2], 2.0 / (b * b), 1e-12);
  // D(s) of (38): s⁴ + 1637.1 s² + 57903.3 (odd coefficients vanish)
  ASSERT_EQ(d.poles.size(), 5u);
  EXPECT_LT(rel(d.poles[2], 1637.1), 0.01);
  EXPECT_LT(rel(d.poles[0], 57903.3), 0.01);
  EXPECT_NEAR(d.poles[4], 1.0, 1e-15);
  EXPECT_LT(std::abs(d.poles[1]) + std::abs(d.poles[3]), 1e-9);
  // Ĝ_n = D Q / (45.5 (s + 35.683)²)
  EXPECT_LT(rel(d.feedforward_gain, 45.5), 0.01);
  ASSERT_EQ(d.feedforward_den.size(), 3u);
  EXPECT_NEAR(d.feedforward_den[2], d.feedforward_gain, 1e-12);
  EXPECT_NEAR(d.feedforward_den[1], 2.0 * b * d.feedforward_gain, 1e-9 * d.feedforward_den[1]);
  EXPECT_NEAR(d.feedforward_den[0], b * b * d.feedforward_gain, 1e-9 * d.feedforward_den[0]);
  const OneLinkPlant plant(test::feliu_arm());
  const TransferFunction G = motor_angle_transfer(plant, plant.basis(0).length());
  for (cd s : {cd(0.3, 2.0), cd(-1.0, 30.0), cd(5.0, -80.0)}) {
    const cd Q = 1.0 + d.realisable[1] * s + d.realisable[2] * s * s;
    EXPECT_LT(std::abs(d.filter(s) - Q * (b - s) / (b + s)), 1e-12 * std::abs(d.filter(s))) << s;
    EXPECT_LT(std::abs(G(s) * d.feedforward(s) - d.filter(s)), 1e-10 * std::abs(d.filter(s))) << s;
    // (38) with the printed numbers, 1 % of |Ĝ_n|
    const cd printed = (std::pow(s, 4) + 1637.1 * s * s + 57903.3) * (1.0 + 0.0561 * s + 0.00157 * s * s) /
                       (45.5 * (s + 35.683) * (s + 35.683));
    EXPECT_LT(std::abs(d.feedforward(s) - printed), 0.01 * std::abs(printed)) << s;
  }
}

// The filter is optimal for (17): the parabola's error is square-integrable (1 − F has a triple zero at 0:
// |1 − F(jω)|/ω³ → q_2/b, 1e-4), the optimal cost is the closed form 2 q_2²/b (1e-6), and any other
// realisable filter F + ε s³ B/(1 + s/20)³ has a larger
// J (by quadrature of (17)), and the first variation vanishes: |J(ε) − J(−ε)| < 1e-4 (J(ε) + J(−ε) − 2J(0)).
TEST(WienerFeedforward, FilterMinimisesCost17) {
  const WienerDesign d = feliu_design();
  const double b = d.unstable_zeros[0].real();
  auto F = [&](double eps) {
    return [&, eps](cd s) { return d.filter(s) + eps * s * s * s * (b - s) / ((b + s) * std::pow(1.0 + s / 20.0, 3)); };
  };
  const double small1 = std::abs(1.0 - d.filter(cd(0.0, 1e-2))) / 1e-6, small2 = std::abs(1.0 - d.filter(cd(0.0, 1e-1))) / 1e-3;
  const double q2 = d.realisable[2];
  // 1 − F = q_2 s³/(b + s) exactly when q_1 = 2/b, q_2 = 2/b² (derived), so |1 − F|/ω³ → q_2/b
  EXPECT_NEAR(small1, q2 / b, 1e-4 * q2 / b);
  EXPECT_NEAR(small2, q2 / b, 1e-4 * q2 / b);
  const double J0 = cost17(F(0.0), q2), Jp = cost17(F(1e-4), q2), Jm = cost17(F(-1e-4), q2);
  EXPECT_NEAR(J0, 2.0 * q2 * q2 / b, 1e-6 * J0);  // (1/π)∫|2q_2/(b + jω)|² dω, closed form
  EXPECT_GT(Jp, J0);
  EXPECT_GT(Jm, J0);
  EXPECT_LT(std::abs(Jp - Jm), 1e-4 * (Jp + Jm - 2.0 * J0));
}

// Quasi-parabolic profile of 6.4.1: acceleration 7.875 rad/s² (printed "7875"), 2nd derivative of the
// acceleration 8648.646 rad/s⁴, −0.1 → 0.1 rad: ends at rest at 0.1 (1e-12), |ÿ| ≤ A reached on the coasts,
// |y⁗| = C, ÿ continuous (1e-12). Duration 0.3800 s (the text says 0.36 s for this motion).
TEST(WienerFeedforward, QuasiParabolicProfile) {
  const double A = 7.875, C = 8648.646;
  const OutputTrajectory P = quasi_parabolic_profile(0.2, A, C, -0.1);
  EXPECT_NEAR(P.value(P.end()), 0.1, 1e-12);
  EXPECT_NEAR(P.value(P.end() - 1e-13, 1), 0.0, 1e-10);
  EXPECT_NEAR(P.end(), 0.380029031593, 1e-9);
  const double t1 = std::sqrt(A / C), t2 = std::sqrt(2.0 * A / C);
  EXPECT_NEAR(P.pieces()[2].h, 0.5 * (P.end() - 4 * t1 - 2 * t2), 1e-12);  // the first coast
  double amax = 0.0, smax = 0.0, jump = 0.0;
  for (int k = 1; k < 4000; ++k) {
    const double t = P.end() * k / 4000.0;
    amax = std::max(amax, std::abs(P.value(t, 2)));
    smax = std::max(smax, std::abs(P.value(t, 4)));
  }
  for (const auto& piece : P.pieces())
    jump = std::max(jump, std::abs(P.value(piece.t0 - 1e-12, 2) - P.value(piece.t0 + 1e-12, 2)));
  EXPECT_NEAR(amax, A, 1e-12 * A);
  EXPECT_NEAR(smax, C, 1e-9 * C);
  EXPECT_LT(jump, 1e-6);
}

// The feedforward in time: driving our lumped model with the motor angle θ_mr = Ĝ_n P_p (imposed, inner loop
// of transfer 1) makes its tip follow θ_nr = G_n Ĝ_n P_p (16) to 1e-9 rad. The tip model is independent of
// the transfer function: M_δδ z̈ + K z = K M_δδ⁻¹ M_δθ θ_m with z = δ + M_δδ⁻¹M_δθ θ_m, tip θ_m + φ(ℓ)ᵀδ/ℓ, by
// Duhamel's integral per mode with Gauss-Legendre between the profile's breakpoints.
TEST(WienerFeedforward, MotorReferenceMakesTipFollowRealisableReference) {
  const OneLinkPlant plant(test::feliu_arm());
  const WienerDesign d = wiener_design(motor_angle_transfer(plant, plant.basis(0).length()));
  const OutputTrajectory P = quasi_parabolic_profile(0.2, 7.875, 8648.646, -0.1);
  const WienerFeedforward ff(d, P);
  const LinearLinkModel& lm = plant.linear_model();
  const Eigen::MatrixXd M = lm.M.bottomRightCorner(2, 2), K = lm.K.bottomRightCorner(2, 2);
  const Eigen::VectorXd m = M.ldlt().solve(Eigen::VectorXd(lm.M.bottomLeftCorner(2, 1)));  // M_δδ⁻¹ M_δθ
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  const Eigen::MatrixXd Phi = es.eigenvectors();
  const Eigen::VectorXd f = Phi.transpose() * K * m, c = plant.basis(0).shape(0.3048, 0) / 0.3048;
  const double th0 = ff.motor_reference(0.0);
  std::vector<double> breaks{0.0};
  for (const auto& piece : P.pieces()) breaks.push_back(piece.t0 + piece.h);
  double worst = 0.0, dev = 0.0;
  for (double t = 0.02; t <= 0.8; t += 0.02) {
    Eigen::Vector2d xi = Eigen::Vector2d::Zero();  // response to θ_m − θ_m(0) from the equilibrium
    std::vector<double> b = breaks;
    b.push_back(std::max(t, breaks.back()));
    for (std::size_t k = 0; k + 1 < b.size(); ++k) {
      const double lo = b[k], hi = std::min(b[k + 1], t);
      if (hi <= lo) continue;
      const Quadrature q = gauss_legendre_composite(20, 4, lo, hi);
      for (std::size_t j = 0; j < q.x.size(); ++j)
        for (int i = 0; i < 2; ++i) {
          const double w = std::sqrt(es.eigenvalues()(i));
          xi(i) += q.w[j] * std::sin(w * (t - q.x[j])) / w * f(i) * (ff.motor_reference(q.x[j]) - th0);
        }
    }
    const double thm = ff.motor_reference(t);
    const Eigen::VectorXd z = m * th0 + Phi * xi, delta = z - m * thm;
    const double tip = thm + c.dot(delta);
    worst = std::max(worst, std::abs(tip - ff.tip_reference(t)));
    dev = std::max(dev, std::abs(ff.tip_reference(t) - P.value(t)));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(dev, 1e-3);  // the realisable reference differs from P_p (non-minimum phase) …
  EXPECT_LT(dev, 0.02);  // … but stays close: 10 mrad for the 0.2 rad move
  EXPECT_NEAR(ff.tip_reference(5.0), 0.1, 1e-9);
  EXPECT_NEAR(ff.motor_reference(5.0), 0.1, 1e-9);
}

// Bad input names the parameter; the middle mass (zeros ±j√106.1) has no bounded Ĝ_n.
TEST(WienerFeedforward, BadInput) {
  EXPECT_NE(test::input_error_of([] { quasi_parabolic_profile(0.0, 1.0, 100.0); }).find("displacement"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { quasi_parabolic_profile(0.2, -1.0, 100.0); }).find("acceleration"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { quasi_parabolic_profile(0.2, 7875.0, 8648.646); }).find("acceleration"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { quasi_parabolic_profile(0.2, 1.0, 0.0); }).find("snap"), std::string::npos);
  const OneLinkPlant plant(test::feliu_arm());
  EXPECT_NE(test::input_error_of([&] { wiener_design(motor_angle_transfer(plant, 0.1524)); }).find("imaginary axis"), std::string::npos);
}
