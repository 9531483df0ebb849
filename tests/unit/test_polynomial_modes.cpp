// Rayleigh-Ritz polynomial basis (polynomial_modes.hpp): convergence to the exact modes of beam_modes.hpp
// (clamped, unconstrained De Luca-Panzer, pinned), orthonormality through modal_integrals, sections,
// derivatives and allocation-free evaluation.
#define EIGEN_RUNTIME_NO_MALLOC  // before any Eigen include: Eigen's allocations assert while disallowed
#include <cstdlib>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "flexlink/error.hpp"
#include "flexlink/modes/beam_modes.hpp"
#include "flexlink/modes/fem_modes.hpp"
#include "flexlink/modes/modal_integrals.hpp"
#include "flexlink/modes/polynomial_modes.hpp"
#include "support/count_malloc.hpp"
#include "support/arms.hpp"
using flexlink::test::g_heap_allocations;

using namespace flexlink;

namespace {

using test::unit_beam;

//! Largest |value| of shape j's derivative d over the points.
double peak(const ModalBasis& b, int j, int d, const std::vector<double>& xs) {
  double m = 0.0;
  for (double x : xs) m = std::max(m, std::abs(b.shape(x, d)(j)));
  return m;
}

std::vector<double> points(double l, int n) {
  std::vector<double> xs;
  for (int i = 1; i <= n; ++i) xs.push_back(l * i / n);
  return xs;
}

}  // namespace

// Clamped uniform link, 3 modes: ω_1 within 0.1 % of (6.20) from 6 functions on; ω_1..3 are upper
// bounds that decrease as functions are added (nested Ritz spaces), down to 1e-12 at 12 functions.
TEST(PolynomialModes, ClampedConvergesFromAboveAsFunctionsGrow) {
  const BeamModes exact(unit_beam(BeamBase::Clamped), 3);
  std::vector<double> previous(3, 1e300);
  for (int n : {4, 5, 6, 8, 10, 12}) {
    const PolynomialModes poly(unit_beam(BeamBase::Clamped), {}, 3, n);
    ASSERT_EQ(poly.size(), 3);
    EXPECT_EQ(poly.polynomial_degree(), n + 1);
    std::printf("[ polynomial clamped ] %2d functions: relative error of ω1..3 = %.3e %.3e %.3e\n", n,
                poly.omega(0) / exact.omega(0) - 1, poly.omega(1) / exact.omega(1) - 1,
                poly.omega(2) / exact.omega(2) - 1);
    for (int j = 0; j < 3; ++j) {
      const double err = poly.omega(j) / exact.omega(j) - 1.0;
      EXPECT_GT(err, -1e-14) << n << " functions, mode " << j + 1 << " below the exact value";
      if (previous[j] > 1e-13) {
        EXPECT_LT(err, previous[j]) << n << " functions, mode " << j + 1;
      }
      previous[j] = err;
      if (n == 12) {
        EXPECT_LT(err, 1e-11) << "mode " << j + 1;
      }
    }
    if (n >= 6) {
      EXPECT_LT(poly.omega(0) / exact.omega(0) - 1.0, 1e-3);
    }
  }
}

// Unconstrained De Luca-Panzer arm, 24 functions (+ the rigid rotation): ω_1..3, k_j and φ_j at 5
// points to 1e-10 of BeamModes; hub frame φ(0) = φ'(0) = 0. (The shapes converge more slowly than the
// frequencies, whose error is quadratic in the shapes': at 16 functions φ_3 is off by 3e-11.)
TEST(PolynomialModes, DeLucaPanzerMatchesTheExactUnconstrainedModes) {
  const BeamModes exact(test::deluca_panzer_beam(), 3);
  const PolynomialModes poly(test::deluca_panzer_beam(), {}, 3, 24);
  const std::vector<double> xs = points(0.7, 5);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(poly.omega(j) / exact.omega(j), 1.0, 1e-10) << "mode " << j + 1;
    EXPECT_NEAR(poly.hub_slope(j) / exact.hub_slope(j), 1.0, 1e-10) << "mode " << j + 1;
    const double scale = peak(exact, j, 0, xs);
    for (double x : xs) {
      EXPECT_NEAR(poly.shape(x)(j), exact.shape(x)(j), 1e-10 * scale) << "mode " << j + 1 << ", x = " << x;
      EXPECT_NEAR(poly.absolute_shape(j, x, 0), exact.absolute_shape(j, x, 0), 1e-10 * scale);
    }
    EXPECT_NEAR(poly.shape(0.0, 0)(j), 0.0, 1e-15);
    EXPECT_NEAR(poly.shape(0.0, 1)(j), 0.0, 1e-13 * std::abs(poly.hub_slope(j)));
    EXPECT_NEAR(poly.absolute_shape(j, 0.0, 1), poly.hub_slope(j), 1e-13 * std::abs(poly.hub_slope(j)));
    EXPECT_GT(poly.shape(0.7)(j), 0.0);  // sign rule
  }
  // Fewer functions: still close, and never below the exact frequencies.
  const PolynomialModes coarse(test::deluca_panzer_beam(), {}, 3, 6);
  for (int j = 0; j < 3; ++j) EXPECT_GT(coarse.omega(j), exact.omega(j) * (1 - 1e-14));
  EXPECT_NEAR(coarse.omega(0) / exact.omega(0), 1.0, 1e-5);
}

// A payload with first moment and inertia about the tip (S_p = 0.02, J_p = 3e-3) on a hub base and a
// pinned-tip variant: 24 functions match BeamModes' ω to 1e-10, k_j and the shapes to 1e-9.
TEST(PolynomialModes, PayloadWithFirstMomentAndInertia) {
  BeamParameters p = test::deluca_panzer_beam();
  p.tip_mass = 0.2;
  p.tip_first_moment = 0.02;
  p.tip_inertia = 3e-3;
  BeamParameters pinned = p;
  pinned.tip = BeamTip::Pinned;
  pinned.tip_mass = pinned.tip_first_moment = 0.0;
  const std::vector<double> xs = points(0.7, 5);
  for (const BeamParameters& q : {p, pinned}) {
    const BeamModes exact(q, 3);
    const PolynomialModes poly(q, {}, 3, 24);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(poly.omega(j) / exact.omega(j), 1.0, 1e-10) << "mode " << j + 1;
      EXPECT_NEAR(poly.hub_slope(j) / exact.hub_slope(j), 1.0, 1e-9) << "mode " << j + 1;
      for (double x : xs) EXPECT_NEAR(poly.shape(x)(j), exact.shape(x)(j), 1e-9 * peak(exact, j, 0, xs));
    }
  }
}

// Pinned-pinned uniform link, 24 functions: ω_j = (jπ)² √(EI/ρℓ⁴) and Y_j = √(2/ρℓ) sin(jπx/ℓ) to 1e-10;
// pinned base with a free tip matches BeamModes to 1e-10 (the rigid mode is dropped).
TEST(PolynomialModes, PinnedBasesGiveTheExactModes) {
  BeamParameters p = test::deluca_panzer_beam();
  p.hub_inertia = p.tip_mass = 0.0;
  p.base = BeamBase::Pinned;
  p.tip = BeamTip::Pinned;
  const double l = p.length, c = std::sqrt(p.flexural_rigidity / (p.linear_density * std::pow(l, 4)));
  const PolynomialModes poly(p, {}, 3, 24);
  for (int j = 0; j < 3; ++j) {
    const double n = (j + 1) * M_PI;
    EXPECT_NEAR(poly.omega(j) / (n * n * c), 1.0, 1e-10) << "mode " << j + 1;
    EXPECT_GT(poly.hub_slope(j), 0.0);
    for (double x : points(l, 7))
      EXPECT_NEAR(poly.shape(x)(j), std::sqrt(2.0 / (p.linear_density * l)) * std::sin(n * x / l), 1e-10);
  }
  BeamParameters free_tip = test::deluca_panzer_beam();
  free_tip.base = BeamBase::Pinned;
  const BeamModes exact(free_tip, 3);
  const PolynomialModes pf(free_tip, {}, 3, 24);
  const std::vector<double> xs = points(l, 5);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(pf.omega(j) / exact.omega(j), 1.0, 1e-10) << "mode " << j + 1;
    for (double x : xs) EXPECT_NEAR(pf.shape(x)(j), exact.shape(x)(j), 1e-10 * peak(exact, j, 0, xs));
  }
}

// Clamped link, no payload: ϱ = I and k = diag(ω²) to 1e-10 by modal_integrals (exact quadrature for the
// reported degree); also for a stepped link given by sections.
TEST(PolynomialModes, ModalIntegralsAreOrthonormal) {
  LinkSpec link;
  link.length = 1.0;
  link.linear_density = 1.0;
  link.flexural_rigidity = 1.0;
  LinkSpec stepped = link;
  stepped.sections = {{0.0, 0.4, 1.5, 3.0}, {0.4, 1.0, 0.5, 0.8}};
  for (const LinkSpec* l : {&link, &stepped}) {
    const PolynomialModes poly(unit_beam(BeamBase::Clamped), l->sections, 6, 20);
    const ModalIntegrals mi = modal_integrals(poly, *l);
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k) {
        EXPECT_NEAR(mi.rho(j, k), j == k ? 1.0 : 0.0, 1e-10) << j << "," << k;
        EXPECT_NEAR(mi.k(j, k) / (poly.omega(j) * poly.omega(k)), j == k ? 1.0 : 0.0, 1e-10) << j << "," << k;
      }
  }
}

// Non-uniform links: three sections with the same properties give the uniform modes to 1e-12. A stepped
// link (light stiff section ρ 1, EI 2, then heavy soft ρ 2, EI 1) converges only algebraically, ω_1 error
// ~ 1/functions (a global polynomial cannot follow the jump of w'' at the step; FEM with 256 elements as
// reference), and ω_1 lies between the uniform links of each section's properties.
TEST(PolynomialModes, SectionsIdenticalAndStepped) {
  const BeamParameters p = test::deluca_panzer_beam();
  const double r = p.linear_density, ei = p.flexural_rigidity;
  const PolynomialModes uniform(p, {}, 4, 12);
  const PolynomialModes split(p, {{0.0, 0.14, r, ei}, {0.14, 0.35, r, ei}, {0.35, 0.7, r, ei}}, 4, 12);
  EXPECT_EQ(split.breakpoints(), (std::vector<double>{0.0, 0.14, 0.35, 0.7}));
  const std::vector<double> xs = points(0.7, 9);
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(split.omega(j) / uniform.omega(j), 1.0, 1e-12);
    for (double x : xs) EXPECT_NEAR(split.shape(x)(j), uniform.shape(x)(j), 1e-12 * peak(uniform, j, 0, xs));
  }

  const std::vector<LinkSection> steps = {{0.0, 0.5, 1.0, 2.0}, {0.5, 1.0, 2.0, 1.0}};
  BeamParameters base = unit_beam(BeamBase::Clamped);
  FemParameters f;
  f.beam = base;
  f.sections = steps;
  f.elements = 256;
  const double reference = FemModes(f, 1).omega(0);
  double previous = 0.0;
  for (int n : {8, 16, 32, 64}) {
    const double error = PolynomialModes(base, steps, 1, n).omega(0) / reference - 1.0;
    EXPECT_GT(error, 0.0);
    if (n > 8) {
      const double rate = std::log2(previous / error);
      std::printf("[ polynomial stepped ] %2d functions: ω1 relative error %.3e, rate %.2f\n", n, error, rate);
      EXPECT_GT(rate, 0.8);
    } else {
      std::printf("[ polynomial stepped ] %2d functions: ω1 relative error %.3e\n", n, error);
    }
    previous = error;
  }
  BeamParameters stiff = base, soft = base;
  stiff.flexural_rigidity = 2.0;
  soft.linear_density = 2.0;
  const double w = PolynomialModes(base, steps, 1, 32).omega(0);
  EXPECT_GT(w, BeamModes(soft, 1).omega(0));
  EXPECT_LT(w, BeamModes(stiff, 1).omega(0));
}

// Each derivative is the central difference of the one below (h = 1e-6 ℓ), to 1e-7 of its peak, for φ
// (hub frame) and for the absolute Y.
TEST(PolynomialModes, DerivativesAgreeWithCentralDifferences) {
  const PolynomialModes poly(test::deluca_panzer_beam(), {}, 4, 10);
  const std::vector<double> xs = {0.03, 0.17, 0.35, 0.52, 0.69};
  const double h = 1e-6 * poly.length();
  for (int j = 0; j < poly.size(); ++j)
    for (int d = 0; d < 3; ++d) {
      const double scale = peak(poly, j, d + 1, xs);
      for (double x : xs) {
        const double fd = (poly.shape(x + h, d)(j) - poly.shape(x - h, d)(j)) / (2 * h);
        EXPECT_NEAR(fd, poly.shape(x, d + 1)(j), 1e-7 * scale) << "mode " << j + 1 << ", d = " << d << ", x = " << x;
        const double fy = (poly.absolute_shape(j, x + h, d) - poly.absolute_shape(j, x - h, d)) / (2 * h);
        EXPECT_NEAR(fy, poly.absolute_shape(j, x, d + 1), 1e-7 * std::max(scale, std::abs(poly.hub_slope(j))));
      }
    }
}

// evaluate() is called in inner loops: no heap allocation at all (counted at malloc), and none by Eigen
// in this file's code (EIGEN_RUNTIME_NO_MALLOC), into a full matrix or a strided block.
TEST(PolynomialModes, EvaluateAllocatesNothing) {
  const PolynomialModes poly(test::deluca_panzer_beam(), {}, 5, 12);
  Eigen::MatrixXd out(poly.size(), 4), big(poly.size() + 3, 6);
  double sum = 0.0;
#if FLEXLINK_COUNT_MALLOC
  const long before = g_heap_allocations;
#endif
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i <= 200; ++i) {
    const double x = poly.length() * i / 200.0;
    poly.evaluate(x, out);
    poly.evaluate(x, big.block(1, 1, poly.size(), 4));
    sum += out(0, 0) + big(1, 1) + poly.absolute_shape(1, x, 2);
  }
  Eigen::internal::set_is_malloc_allowed(true);
#if FLEXLINK_COUNT_MALLOC
  EXPECT_EQ(g_heap_allocations - before, 0);
  const long control = g_heap_allocations;
  EXPECT_EQ(poly.shape(0.3).size(), poly.size());  // ModalBasis::shape() allocates, inside the library
  EXPECT_GT(g_heap_allocations, control) << "the counter misses the library's allocations";
#endif
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(out, big.block(1, 1, poly.size(), 4));
#if !FLEXLINK_COUNT_MALLOC
  GTEST_SKIP() << "malloc not interposable here (sanitizer build): only Eigen allocations in this file were checked";
#endif
}

TEST(PolynomialModes, BadInputIsRefusedWithAMessage) {
  auto message = [](const std::vector<LinkSection>& s, int count, int functions) {
    try {
      PolynomialModes(unit_beam(BeamBase::Hub), s, count, functions);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({}, 4, 4), "");
  EXPECT_EQ(PolynomialModes(unit_beam(BeamBase::Hub), {}, 3).functions(), 7);  // default count + 4
  EXPECT_NE(message({}, 5, 4).find("5 modes asked from 4 admissible functions"), std::string::npos);
  EXPECT_NE(message({{0.0, 0.4, 1, 1}, {0.5, 1.0, 1, 1}}, 2, 6).find("polynomial modes: gap of 0.1 m"),
            std::string::npos);
  EXPECT_NE(message({{0.0, 0.6, 1, 1}, {0.5, 1.0, 1, 1}}, 2, 6).find("overlaps section 0 (ends at 0.6) by 0.1 m"),
            std::string::npos);
  EXPECT_NE(message({{0.0, 1.0, 1, -1}}, 2, 6).find("EI"), std::string::npos);
  // Every boundary-condition pair carries exactly `functions` flexible modes.
  for (BeamBase b : {BeamBase::Clamped, BeamBase::Hub, BeamBase::Pinned})
    for (BeamTip t : {BeamTip::Loaded, BeamTip::Pinned}) EXPECT_EQ(PolynomialModes(unit_beam(b, t), {}, 5, 5).size(), 5);
}
