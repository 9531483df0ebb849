// Transfer functions: finite (state space, Rosenbrock zeros), distributed (6.35)-(6.41), Feliu (34)-(35).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "flexlink/dynamics/transfer.hpp"
#include "flexlink/error.hpp"
#include "flexlink/modes/lumped_modes.hpp"
#include "flexlink/modes/root_finding.hpp"
#include "support/arms.hpp"
#include "support/feliu.hpp"

using namespace flexlink;

namespace {
// The De Luca-Panzer beam with tip mass Mp, on its hub or clamped (no hub then).
BeamParameters beam(BeamBase base, double Mp) {
  BeamParameters p = test::deluca_panzer_beam(base == BeamBase::Clamped);
  p.tip_mass = Mp;
  if (base == BeamBase::Clamped) p.hub_inertia = 0.0;
  return p;
}
// Sign changes of f on a fine grid in (a, b), refined by Brent.
template <class F>
std::vector<double> roots(F f, double a, double b, double step) {
  std::vector<double> r;
  double x = a, fx = f(x);
  while (x < b) {
    const double y = x + step, fy = f(y);
    if ((fx > 0) != (fy > 0) && std::isfinite(fx) && std::isfinite(fy)) r.push_back(brent_root(f, x, y, fx, fy, 1e-13));
    x = y;
    fx = fy;
  }
  return r;
}
std::vector<std::complex<double>> sorted_by_magnitude(std::vector<std::complex<double>> v) {
  std::sort(v.begin(), v.end(), [](auto a, auto b) {
    if (std::abs(std::abs(a) - std::abs(b)) > 1e-9 * std::abs(a)) return std::abs(a) < std::abs(b);
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return v;
}
}  // namespace

// Distributed hub response (6.39): zeros at the clamped frequencies (6.41), poles at the unconstrained
// ones (roots of (6.33)), both to 1e-6 relative, with and without the De Luca-Panzer payload: the response
// changes sign across ω_i(1 ± 1e-6) and vanishes (zeros) or blows up (poles) there, and there are no other
// sign changes below the fourth clamped frequency.
TEST(Distributed, HubZerosAreClampedAndPolesUnconstrained) {
  for (double Mp : {0.0, 0.117}) {
    const BeamParameters p = beam(BeamBase::Hub, Mp);
    const TransferOutput hub;
    const BeamModes free_modes(p, 4), clamped(beam(BeamBase::Clamped, Mp), 4);
    const double J = p.hub_inertia + p.linear_density * std::pow(p.length, 3) / 3 + Mp * p.length * p.length;
    auto g = [&](double w) { return distributed_response(p, hub, w) * J * w * w; };  // dimensionless
    for (int i = 0; i < 4; ++i) {
      const double z = clamped.omega(i);
      EXPECT_LT(g(z * (1 - 1e-6)) * g(z * (1 + 1e-6)), 0.0) << "zero " << i;
      EXPECT_LT(std::abs(g(z)), 1e-6) << "zero " << i;
    }
    int poles_below = 0;
    for (int i = 0; i < 4; ++i) {
      const double w = free_modes.omega(i);
      if (w > clamped.omega(3)) break;
      ++poles_below;
      EXPECT_LT(g(w * (1 - 1e-6)) * g(w * (1 + 1e-6)), 0.0) << "pole " << i;
      EXPECT_GT(std::abs(g(w * (1 + 1e-9))), 1e5) << "pole " << i;
    }
    int changes = 0;
    double prev = g(0.5);
    for (double w = 0.5; w < clamped.omega(3) * 1.01; w += 0.01) {
      const double v = g(w);
      if ((v > 0) != (prev > 0)) ++changes;
      prev = v;
    }
    EXPECT_EQ(changes, 4 + poles_below) << "M_p = " << Mp;
  }
}

// (6.37)-(6.39) as printed, with σ complex (2σ² = √(ρ/EI) s): W_1 is right, but W_2 carries a factor 2 too
// many — with W_2/2 the printed formula equals the exact response to 1e-9; as printed it does not.
TEST(Distributed, PrintedFormulaNeedsHalfW2) {
  const BeamParameters p = beam(BeamBase::Hub, 0.0);
  const double rho = p.linear_density, EI = p.flexural_rigidity, l = p.length, Ih = p.hub_inertia;
  for (double w : {3.0, 17.0, 60.0, 400.0}) {
    const std::complex<double> s(0.0, w), sigma = std::sqrt(std::sqrt(rho / EI) * s / 2.0);
    const std::complex<double> W1 = std::pow(std::cos(sigma * l), 2) + std::pow(std::cosh(sigma * l), 2);
    const std::complex<double> W2 = rho / (EI * std::pow(sigma, 3)) *
                                    (std::sinh(sigma * l) * std::cosh(sigma * l) - std::sin(sigma * l) * std::cos(sigma * l));
    const std::complex<double> printed = W1 / (s * s * (Ih * W1 + EI * W2));
    const std::complex<double> corrected = W1 / (s * s * (Ih * W1 + EI * W2 / 2.0));
    const double exact = distributed_response(p, TransferOutput{}, w);
    EXPECT_NEAR(std::abs(corrected / exact - 1.0), 0.0, 1e-9) << "ω = " << w;
    EXPECT_GT(std::abs(printed / exact - 1.0), 1e-3) << "ω = " << w;
  }
}

// Finite model: hub zeros purely imaginary (minimum phase), tip zeros include a real pair ±z (non-minimum
// phase, sect. 6.5), and G(s) rebuilt from poles, zeros and gain equals c (sI − A)⁻¹ b (1e-8).
TEST(Finite, HubMinimumPhaseTipNonMinimumPhase) {
  const OneLinkPlant plant(test::deluca_panzer(5));
  for (auto kind : {TransferOutput::Kind::Hub, TransferOutput::Kind::Tip}) {
    TransferOutput out;
    out.kind = kind;
    out.x = 0.7;
    const LinearSystem sys = torque_system(plant, out);
    const TransferFunction tf = transfer_function(sys);
    EXPECT_EQ(tf.poles.size(), 12u);
    bool real_pair = false;
    for (const auto& z : tf.zeros) {
      if (kind == TransferOutput::Kind::Hub) {
        EXPECT_LT(std::abs(z.real()), 1e-6 * std::abs(z)) << z;
      }
      if (std::abs(z.imag()) < 1e-6 * std::abs(z) && z.real() > 0.0) real_pair = true;
    }
    EXPECT_EQ(real_pair, kind == TransferOutput::Kind::Tip);
    for (std::complex<double> s : {std::complex<double>(0.3, 2.0), std::complex<double>(-1.0, 90.0)}) {
      const Eigen::MatrixXcd sIA = s * Eigen::MatrixXcd::Identity(sys.A.rows(), sys.A.cols()) - sys.A.cast<std::complex<double>>();
      const std::complex<double> ref = sys.c.cast<std::complex<double>>() * sIA.partialPivLu().solve(sys.b.cast<std::complex<double>>());
      EXPECT_NEAR(std::abs(tf(s) / ref - 1.0), 0.0, 1e-8) << s;
    }
  }
}

// With many unconstrained modes the finite hub zeros approach the clamped frequencies (6.41): the first
// two within 1e-3 with 12 modes.
TEST(Finite, HubZerosApproachClampedFrequencies) {
  const OneLinkPlant plant(test::deluca_panzer(12));
  const TransferFunction tf = transfer_function(torque_system(plant, TransferOutput{}));
  const BeamModes clamped(beam(BeamBase::Clamped, 0.117), 2);
  std::vector<double> w;
  for (const auto& z : tf.zeros)
    if (z.imag() > 0) w.push_back(z.imag());
  std::sort(w.begin(), w.end());
  ASSERT_GE(w.size(), 2u);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(w[i] / clamped.omega(i), 1.0, 1e-3);
}

// Feliu two-mass arm (seed 002 (34)-(35)): poles 6.014 and 40.0116 rad/s (0.2 %); θ2/θm zeros ±35.683
// (real: non-minimum phase, 0.2 %); θ1/θm zeros ±j√106.1 (0.5 %).
TEST(Feliu, TwoMassPolesAndZeros) {
  const OneLinkPlant plant(test::feliu_arm());
  EXPECT_NEAR(plant.basis(0).omega(0) / 6.014, 1.0, 2e-3);
  EXPECT_NEAR(plant.basis(0).omega(1) / 40.0116, 1.0, 2e-3);
  const TransferFunction g2 = motor_angle_transfer(plant, 12 * test::kInch);
  const TransferFunction g1 = motor_angle_transfer(plant, 6 * test::kInch);
  ASSERT_EQ(g2.poles.size(), 4u);
  const auto p = sorted_by_magnitude(g2.poles);
  EXPECT_NEAR(std::abs(p[0]) / 6.014, 1.0, 2e-3);
  EXPECT_NEAR(std::abs(p[3]) / 40.0116, 1.0, 2e-3);
  ASSERT_EQ(g2.zeros.size(), 2u);
  for (const auto& z : g2.zeros) {
    EXPECT_NEAR(std::abs(z.real()) / 35.683, 1.0, 2e-3) << z;
    EXPECT_NEAR(z.imag(), 0.0, 1e-9 * 35.683);
  }
  EXPECT_GT(std::max(g2.zeros[0].real(), g2.zeros[1].real()), 0.0);
  ASSERT_EQ(g1.zeros.size(), 2u);
  for (const auto& z : g1.zeros) {
    EXPECT_NEAR(std::abs(z.imag()) / std::sqrt(106.1), 1.0, 5e-3) << z;
    EXPECT_NEAR(z.real(), 0.0, 1e-9);
  }
  // The printed gains 545.7 and −45.5 of (34)-(35): high-frequency coefficients of s^2 in the numerator.
  EXPECT_NEAR(g1.gain / 545.7, 1.0, 5e-3);
  EXPECT_NEAR(g2.gain / -45.5, 1.0, 5e-3);
}

// Zeros-invariance property (seed 002 sect. 3, 4.): the zeros of θ_tip/θ_m do not move with the tip mass (1e-9).
TEST(Feliu, TipZerosIndependentOfPayload) {
  const auto z0 = sorted_by_magnitude(motor_angle_transfer(OneLinkPlant(test::feliu_arm()), 12 * test::kInch).zeros);
  for (double m2 : {0.01, 0.2, 1.5}) {
    const auto z = sorted_by_magnitude(motor_angle_transfer(OneLinkPlant(test::feliu_arm(m2)), 12 * test::kInch).zeros);
    ASSERT_EQ(z.size(), z0.size());
    for (std::size_t i = 0; i < z.size(); ++i) EXPECT_NEAR(std::abs(z[i] - z0[i]) / std::abs(z0[i]), 0.0, 1e-9) << m2;
  }
}

// Feliu (32)-(33) in closed form for l1 ≠ l2: A, B to 1e-12 relative; A·1 + B = 0 (rigid rotation stores
// nothing). The printed symbolic second rows of 𝔄 and 𝔅 carry a spurious factor (l1 + l2)/l1: the paper's own
// numbers (𝔄 = [−176.6032 110.377; 27.59425 −22.0754], 𝔅 = [66.2262 −5.51885], l1 = l2) agree with the
// corrected rows (ratio row2/row1 of −6.4 and −1/12), not with the printed formula (−3.2, −1/6). Coupling torque (33) H = 6EI(l1+l2)/(l2(3l1+4l2)) [−(1 + 2 l2/l1), 1], h3 = 12EI(l1+l2)/(l1(3l1+4l2)),
// h4 = −l2/(3l1+4l2).
TEST(Feliu, MatricesMatchClosedForm) {
  const double l1 = 0.1, l2 = 0.25, EI = 0.7;
  const LumpedModes m(l1 + l2, EI, {{l1, 0.03}, {l1 + l2, 0.05}});
  const FeliuMatrices f = m.feliu_matrices();
  const double k = 6.0 / (l1 * l1 * l2 * (3 * l1 + 4 * l2));
  Eigen::Matrix2d A;
  A << -(6 * l1 + 6 * l2 + 2 * l2 * l2 / l1 + 2 * l1 * l1 / l2), (l1 + l2) * (3 + 2 * l1 / l2),
      (2 * l1 + 3 * l2) * l1 / l2, -2 * (l1 + l2) * l1 / l2;
  A *= k;
  A.row(1) *= l1 / (l1 + l2);  // the correction
  const Eigen::Vector2d B = k * Eigen::Vector2d(l1 + 3 * l2 + 2 * l2 * l2 / l1, -l1 * l1 / (l1 + l2));
  EXPECT_LT((f.A - A).norm(), 1e-12 * A.norm());
  EXPECT_LT((f.B - B).norm(), 1e-12 * B.norm());
  EXPECT_LT((f.A * Eigen::Vector2d::Ones() + f.B).norm(), 1e-9 * B.norm());
  const double c = 6 * EI * (l1 + l2) / (l2 * (3 * l1 + 4 * l2));
  EXPECT_NEAR(f.H(0), -c * (1 + 2 * l2 / l1), 1e-10 * c);
  EXPECT_NEAR(f.H(1), c, 1e-10 * c);
  EXPECT_NEAR(f.h_motor, 12 * EI * (l1 + l2) / (l1 * (3 * l1 + 4 * l2)), 1e-10 * c);
  EXPECT_NEAR(f.h_torque, -l2 / (3 * l1 + 4 * l2), 1e-12);
  EXPECT_NEAR(f.Q(1), 1.0 / (l1 + l2), 1e-14);
  // The paper's numbers for l1 = l2 fix the shape of 𝔄 and 𝔅 up to one common factor.
  const FeliuMatrices g = LumpedModes(0.3, 0.7, {{0.15, 0.05}, {0.3, 0.05}}).feliu_matrices();
  const double s = -176.6032 / g.A(0, 0);
  EXPECT_NEAR(g.A(0, 1) * s / 110.377, 1.0, 1e-5);
  EXPECT_NEAR(g.A(1, 0) * s / 27.59425, 1.0, 1e-5);
  EXPECT_NEAR(g.A(1, 1) * s / -22.0754, 1.0, 1e-5);
  EXPECT_NEAR(g.B(0) * s / 66.2262, 1.0, 1e-5);
  EXPECT_NEAR(g.B(1) * s / -5.51885, 1.0, 1e-5);
}

TEST(Transfer, BadPointOutput) {
  EXPECT_THROW(parse_transfer_output("point:0", 0.7), InputError);
  EXPECT_THROW(parse_transfer_output("point:0.8", 0.7), InputError);
  EXPECT_THROW(parse_transfer_output("point:abc", 0.7), InputError);
  EXPECT_THROW(parse_transfer_output("elbow", 0.7), InputError);
  EXPECT_NEAR(parse_transfer_output("point:0.35", 0.7).x, 0.35, 1e-15);
}
