// Modal analysis of one link: (6.12)-(6.34) and seed 003 sect. 2.
#include <gtest/gtest.h>

#include <cmath>

#include "flexlink/modes/beam_modes.hpp"
#include "flexlink/error.hpp"
#include "flexlink/modes/modal_integrals.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {
BeamParameters unit_beam(bool clamped) {
  BeamParameters p;
  p.length = 1.0;
  p.linear_density = 1.0;
  p.flexural_rigidity = 1.0;
  p.base = clamped ? BeamBase::Clamped : BeamBase::Hub;
  return p;
}
// The printed characteristic equation of seed 003, divided by cosh(λ)·max(1, β⁷ scale) to stay bounded.
double deluca_panzer_printed(const BeamParameters& p, double beta) {
  const double l = p.length, r = p.linear_density, M = p.tip_mass, J0 = p.hub_inertia, Jp = p.tip_inertia;
  const double s = std::sin(beta * l), c = std::cos(beta * l), sh = std::sinh(beta * l), ch = std::cosh(beta * l);
  return ((c * sh - s * ch) - 2 * M / r * beta * s * sh - 2 * Jp / r * std::pow(beta, 3) * c * ch -
          J0 / r * std::pow(beta, 3) * (1 + c * ch) - M / (r * r) * std::pow(beta, 4) * (J0 + Jp) * (c * sh - s * ch) +
          J0 * Jp / (r * r) * std::pow(beta, 6) * (c * sh + s * ch) -
          J0 * Jp * M / (r * r * r) * std::pow(beta, 7) * (1 - c * ch)) / ch;
}
}  // namespace

// (6.20): βℓ = 1.875104, 4.694091, 7.854757, 10.995541 (to 1e-6).
TEST(BeamModes, ClampedFreeRoots) {
  const auto lam = beam_eigenvalues(unit_beam(true), 4);
  const double expected[] = {1.875104069, 4.694091133, 7.854757438, 10.995540735};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(lam[i], expected[i], 1e-6) << "mode " << i + 1;
}

// 25 modes: every root satisfies the printed (6.20) (scaled by cosh to 1e-12), none missed or duplicated
// (spacing from the third root on within 0.05 of π, and the asymptote (2i − 1)π/2 is met to 1e-6 from mode 6 on).
TEST(BeamModes, ClampedFreeTwentyFiveModesNoneMissed) {
  const auto lam = beam_eigenvalues(unit_beam(true), 25);
  ASSERT_EQ(lam.size(), 25u);
  for (int i = 0; i < 25; ++i) {
    EXPECT_NEAR((1.0 + std::cos(lam[i]) * std::cosh(lam[i])) / std::cosh(lam[i]), 0.0, 1e-12);
    if (i >= 5) {
      EXPECT_NEAR(lam[i], (2 * i + 1) * M_PI / 2, 1e-6) << "mode " << i + 1;
    }
    if (i > 1) {
      EXPECT_NEAR(lam[i] - lam[i - 1], M_PI, 0.05) << "gap before mode " << i + 1;
    }
  }
}

// (6.33) → (6.20) as I_h → ∞: with I_h = 1e6 ρℓ³ the unconstrained roots are the clamped ones to 1e-6.
TEST(BeamModes, UnconstrainedTendsToClampedAsHubInertiaGrows) {
  BeamParameters p = unit_beam(false);
  p.hub_inertia = 1e6;
  const auto lam = beam_eigenvalues(p, 4), ref = beam_eigenvalues(unit_beam(true), 4);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(lam[i] / ref[i], 1.0, 1e-6);
}

// Our boundary conditions reproduce the printed (6.33) when there is no payload (residual of the
// printed equation, scaled by cosh γℓ and the hub term, below 1e-12).
TEST(BeamModes, UnconstrainedRootsSolvePrinted633) {
  for (double Ih : {0.01, 0.3, 5.0}) {
    BeamParameters p = unit_beam(false);
    p.hub_inertia = Ih;
    for (double g : beam_eigenvalues(p, 8)) {
      const double r = Ih * g * g * g * (1 + std::cos(g) * std::cosh(g)) + (std::sin(g) * std::cosh(g) - std::cos(g) * std::sinh(g));
      EXPECT_NEAR(r / (std::cosh(g) * (1 + Ih * g * g * g)), 0.0, 1e-12) << "I_h = " << Ih << ", γ = " << g;
    }
  }
}

// De Luca-Panzer arm: f = 4.05, 12.34, 22.87 Hz (published; within 0.5 %).
TEST(BeamModes, DeLucaPanzerFrequencies) {
  const BeamModes m(test::deluca_panzer_beam(), 3);
  const double f[] = {4.05, 12.34, 22.87};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.omega(i) / (2 * M_PI) / f[i], 1.0, 5e-3) << "mode " << i + 1;
}

// The printed characteristic equation of seed 003 (J_p = 0 and J_p > 0) has the same roots as our
// boundary-value problem: every root of ours solves it to 1e-9 (scaled), and a fine independent scan of
// the printed equation finds the same number of roots below λ_20 (none missed, none extra).
TEST(BeamModes, DeLucaPanzerPrintedCharacteristicEquation) {
  for (double Jp : {0.0, 2e-4}) {
    BeamParameters p = test::deluca_panzer_beam();
    p.tip_inertia = Jp;
    const auto lam = beam_eigenvalues(p, 20);
    double scale = 1.0;
    for (double l : lam) {
      const double beta = l / p.length;
      scale = 1.0 + std::pow(beta, 7) * p.hub_inertia * Jp * p.tip_mass / std::pow(p.linear_density, 3) +
              std::pow(beta, 4) * p.tip_mass * (p.hub_inertia + Jp) / std::pow(p.linear_density, 2) +
              std::pow(beta, 3) * (p.hub_inertia + 2 * Jp) / p.linear_density + beta * p.tip_mass / p.linear_density;
      EXPECT_NEAR(deluca_panzer_printed(p, beta) / scale, 0.0, 1e-9) << "J_p = " << Jp << ", λ = " << l;
    }
    int sign_changes = 0;
    const double top = lam.back() + 0.5 * (lam.back() - lam[lam.size() - 2]);
    double prev = deluca_panzer_printed(p, 0.05 / p.length);
    for (double l = 0.05; l < top; l += 1e-3) {
      const double v = deluca_panzer_printed(p, l / p.length);
      if ((v > 0) != (prev > 0)) ++sign_changes;
      prev = v;
    }
    EXPECT_EQ(sign_changes, 20) << "J_p = " << Jp;
  }
}

// Each shape satisfies the four boundary conditions of beam_modes.hpp (relative to the terms' size).
TEST(BeamModes, ShapesSatisfyBoundaryConditions) {
  BeamParameters p = test::deluca_panzer_beam();
  p.tip_inertia = 1e-4;
  const BeamModes m(p, 6);
  const double EI = p.flexural_rigidity, l = p.length;
  for (int i = 0; i < m.size(); ++i) {
    const double w2 = m.omega(i) * m.omega(i);
    auto Y = [&](double x, int d) { return m.absolute_shape(i, x, d); };
    const double s2 = std::abs(EI * Y(0, 2)) + std::abs(w2 * p.hub_inertia * Y(0, 1));
    EXPECT_NEAR(Y(0, 0), 0.0, 1e-12);
    EXPECT_NEAR((EI * Y(0, 2) + w2 * p.hub_inertia * Y(0, 1)) / s2, 0.0, 1e-10);
    const double s3 = std::abs(EI * Y(l, 2)) + std::abs(w2 * p.tip_inertia * Y(l, 1));
    EXPECT_NEAR((EI * Y(l, 2) - w2 * p.tip_inertia * Y(l, 1)) / s3, 0.0, 1e-10);
    const double s4 = std::abs(EI * Y(l, 3)) + std::abs(w2 * p.tip_mass * Y(l, 0));
    EXPECT_NEAR((EI * Y(l, 3) + w2 * p.tip_mass * Y(l, 0)) / s4, 0.0, 1e-10);
    // Hub frame: φ(0) = φ'(0) = 0 and k_i = Y_i'(0) (6.34), with k_i = −EI φ''(0)/(I_h ω²).
    const Eigen::VectorXd d0 = m.shape(0.0, 0), d1 = m.shape(0.0, 1);
    EXPECT_NEAR(d0(i), 0.0, 1e-12);
    EXPECT_NEAR(d1(i), 0.0, 1e-9 * std::abs(m.hub_slope(i)));
    EXPECT_NEAR(m.hub_slope(i), -EI * Y(0, 2) / (p.hub_inertia * w2), 1e-9 * std::abs(m.hub_slope(i)));
  }
}

// Derivatives agree with central differences of the next lower one (h = 1e-5 ℓ, tolerance 1e-6 of the
// derivative's scale β^d max|φ|).
TEST(BeamModes, DerivativesMatchFiniteDifferences) {
  const BeamModes m(test::deluca_panzer_beam(), 5);
  const double h = 1e-5 * m.length();
  for (double x : {0.1, 0.33, 0.5, 0.69}) {
    const Eigen::MatrixXd lo = [&] { Eigen::MatrixXd a(5, 4); m.evaluate(x - h, a); return a; }();
    const Eigen::MatrixXd hi = [&] { Eigen::MatrixXd a(5, 4); m.evaluate(x + h, a); return a; }();
    Eigen::MatrixXd mid(5, 4);
    m.evaluate(x, mid);
    for (int j = 0; j < 5; ++j)
      for (int d = 1; d < 4; ++d) {
        const double fd = (hi(j, d - 1) - lo(j, d - 1)) / (2 * h);
        const double scale = std::pow(m.beta(j), d) * 3.0;
        EXPECT_NEAR(fd, mid(j, d), 1e-6 * scale) << "x = " << x << ", mode " << j + 1 << ", d = " << d;
      }
  }
}

// Normalisation and (6.79) for clamped-free modes: ϱ_jk = δ_jk, k_jk = ω_j² δ_jk (unit-mass modes),
// ν_j = ψ_j''(0) EI/ζ_j² (6.53 times ρ), to 1e-10 relative, for 20 modes.
TEST(ModalIntegrals, ClampedFreeOrthonormality) {
  BeamParameters p = unit_beam(true);
  p.linear_density = 2.0;
  p.flexural_rigidity = 3.0;
  p.length = 0.8;
  const BeamModes m(p, 20);
  const ModalIntegrals mi = modal_integrals(m, p.linear_density, p.flexural_rigidity);
  for (int j = 0; j < 20; ++j) {
    for (int k = 0; k < 20; ++k) {
      EXPECT_NEAR(mi.rho(j, k), j == k ? 1.0 : 0.0, 1e-10) << j << "," << k;
      const double w2 = m.omega(j) * m.omega(j);
      EXPECT_NEAR(mi.k(j, k) / w2, j == k ? 1.0 : 0.0, 1e-9) << j << "," << k;
    }
    EXPECT_NEAR(mi.nu(j), p.flexural_rigidity * m.absolute_shape(j, 0, 2) / (m.omega(j) * m.omega(j)), 1e-10);
  }
  EXPECT_NEAR(mi.m, 1.6, 1e-14);
  EXPECT_NEAR(mi.I_o, 2.0 * std::pow(0.8, 3) / 3.0, 1e-14);
}

// Unconstrained modes are orthonormal in the full generalised mass (hub and payload included) and
// orthogonal to the rigid rotation Y_0 = x.
TEST(ModalIntegrals, UnconstrainedOrthogonality) {
  BeamParameters p = test::deluca_panzer_beam();
  p.tip_inertia = 3e-4;
  const BeamModes m(p, 12);
  const ModalIntegrals mi = modal_integrals(m, p.linear_density, p.flexural_rigidity);
  const double l = p.length;
  for (int j = 0; j < 12; ++j) {
    const double kj = m.hub_slope(j);
    // ∫ρ x Y_j + J_0 Y_j'(0) + M_p ℓ Y_j(ℓ) + J_p Y_j'(ℓ) = 0 with Y = φ + k x.
    const double rigid = mi.nu(j) + kj * mi.I_o + p.hub_inertia * kj + p.tip_mass * l * m.absolute_shape(j, l, 0) +
                         p.tip_inertia * m.absolute_shape(j, l, 1);
    EXPECT_NEAR(rigid, 0.0, 1e-10 * std::abs(kj));
    for (int k = 0; k < 12; ++k) {
      const double kk = m.hub_slope(k);
      const double mass = mi.rho(j, k) + kj * mi.nu(k) + kk * mi.nu(j) + kj * kk * mi.I_o + p.hub_inertia * kj * kk +
                          p.tip_mass * m.absolute_shape(j, l, 0) * m.absolute_shape(k, l, 0) +
                          p.tip_inertia * m.absolute_shape(j, l, 1) * m.absolute_shape(k, l, 1);
      EXPECT_NEAR(mass, j == k ? 1.0 : 0.0, 1e-10) << j << "," << k;
      EXPECT_NEAR(mi.k(j, k) / (m.omega(j) * m.omega(k)), j == k ? 1.0 : 0.0, 1e-9) << j << "," << k;
    }
  }
}

TEST(BeamModes, RejectsNonPhysicalData) {
  BeamParameters p = unit_beam(true);
  p.flexural_rigidity = -1.0;
  EXPECT_THROW(BeamModes(p, 3), InputError);
  p = unit_beam(true);
  EXPECT_THROW(BeamModes(p, 0), InputError);
  p.tip_mass = -0.1;
  EXPECT_THROW(BeamModes(p, 3), InputError);
}
