// Hermite-cubic FEM basis (fem_modes.hpp): convergence to the exact modes of beam_modes.hpp (clamped,
// unconstrained De Luca-Panzer, pinned), orthonormality through modal_integrals, sections, derivatives and
// allocation-free evaluation.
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
#include "support/count_malloc.hpp"
#include "support/arms.hpp"
using flexlink::test::g_heap_allocations;

using namespace flexlink;

namespace {

using test::unit_beam;

FemModes fem(const BeamParameters& beam, int elements, int count, const std::vector<LinkSection>& sections = {}) {
  FemParameters f;
  f.beam = beam;
  f.sections = sections;
  f.elements = elements;
  return FemModes(f, count);
}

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

// Clamped uniform link: ω_N ≥ ω exact and ω_N decreasing as the mesh is halved (nested conforming Ritz
// spaces), first three modes; relative error of ω_1 below 1e-6 at 32 elements.
TEST(FemModes, ClampedConvergesMonotonicallyFromAboveToTheExactFrequencies) {
  const BeamModes exact(unit_beam(BeamBase::Clamped), 3);
  std::vector<double> previous(3, 1e300);
  for (int n : {4, 8, 16, 32}) {
    const FemModes f = fem(unit_beam(BeamBase::Clamped), n, 3);
    ASSERT_EQ(f.size(), 3);
    std::printf("[ fem clamped ] N = %2d: relative error of ω1..3 = %.3e %.3e %.3e\n", n,
                f.omega(0) / exact.omega(0) - 1, f.omega(1) / exact.omega(1) - 1, f.omega(2) / exact.omega(2) - 1);
    for (int j = 0; j < 3; ++j) {
      const double err = f.omega(j) / exact.omega(j) - 1.0;
      EXPECT_GT(err, 0.0) << "N = " << n << ", mode " << j + 1 << " below the exact value";
      EXPECT_LT(err, previous[j]) << "N = " << n << ", mode " << j + 1 << " did not improve";
      previous[j] = err;
    }
    if (n == 32) {
      EXPECT_LT(f.omega(0) / exact.omega(0) - 1.0, 1e-6);
    }
  }
}

// Unconstrained De Luca-Panzer arm, 32 elements: ω_1..3 to 1e-5, k_j = Y_j'(0) and φ_j at 5 points
// (relative to the shape's peak there) to 1e-4 of BeamModes.
TEST(FemModes, DeLucaPanzerMatchesTheExactUnconstrainedModes) {
  const BeamModes exact(test::deluca_panzer_beam(), 3);
  const FemModes f = fem(test::deluca_panzer_beam(), 32, 3);
  const std::vector<double> xs = points(0.7, 5);
  for (int j = 0; j < 3; ++j) {
    double shape_error = 0.0;
    for (double x : xs) shape_error = std::max(shape_error, std::abs(f.shape(x)(j) - exact.shape(x)(j)));
    std::printf("[ fem De Luca-Panzer ] mode %d: ω %.3e, k %.3e, φ %.3e (relative)\n", j + 1,
                f.omega(j) / exact.omega(j) - 1, f.hub_slope(j) / exact.hub_slope(j) - 1,
                shape_error / peak(exact, j, 0, xs));
    EXPECT_NEAR(f.omega(j) / exact.omega(j), 1.0, 1e-5) << "mode " << j + 1;
    EXPECT_NEAR(f.hub_slope(j) / exact.hub_slope(j), 1.0, 1e-4) << "mode " << j + 1;
    const double scale = peak(exact, j, 0, xs);
    for (double x : xs) {
      EXPECT_NEAR(f.shape(x)(j), exact.shape(x)(j), 1e-4 * scale) << "mode " << j + 1 << ", x = " << x;
      EXPECT_NEAR(f.absolute_shape(j, x, 0), exact.absolute_shape(j, x, 0), 1e-4 * scale);
    }
  }
  // Hub frame: φ(0) = φ'(0) = 0, φ = Y − x Y'(0).
  const Eigen::VectorXd phi0 = f.shape(0.0, 0), dphi0 = f.shape(0.0, 1);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(phi0(j), 0.0);
    EXPECT_NEAR(dphi0(j), 0.0, 1e-14 * std::abs(f.hub_slope(j)));
    EXPECT_NEAR(f.absolute_shape(j, 0.0, 1), f.hub_slope(j), 1e-14 * std::abs(f.hub_slope(j)));
    EXPECT_NEAR(f.shape(0.5)(j), f.absolute_shape(j, 0.5, 0) - 0.5 * f.hub_slope(j), 1e-14);
    EXPECT_GT(f.shape(0.7)(j), 0.0);  // sign rule
  }
}

// A payload with first moment and inertia about the tip (S_p = 0.02, J_p = 3e-3: the [[M_p, S_p], [S_p, J_p]]
// block) on a hub base and a pinned-tip variant: 64 elements match BeamModes' ω to 1e-6 and k_j to 1e-5.
TEST(FemModes, PayloadWithFirstMomentAndInertia) {
  BeamParameters p = test::deluca_panzer_beam();
  p.tip_mass = 0.2;
  p.tip_first_moment = 0.02;
  p.tip_inertia = 3e-3;
  BeamParameters pinned = p;
  pinned.tip = BeamTip::Pinned;
  pinned.tip_mass = pinned.tip_first_moment = 0.0;
  for (const BeamParameters& q : {p, pinned}) {
    const BeamModes exact(q, 3);
    const FemModes f = fem(q, 64, 3);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(f.omega(j) / exact.omega(j), 1.0, 1e-6) << "mode " << j + 1;
      EXPECT_NEAR(f.hub_slope(j) / exact.hub_slope(j), 1.0, 1e-5) << "mode " << j + 1;
    }
  }
}

// Pinned-pinned uniform link: ω_j → (jπ)² √(EI/ρℓ⁴) from above as the mesh is halved (1e-6 at 64
// elements) and Y_j → √(2/ρℓ) sin(jπx/ℓ) (unit mass, φ'(0) > 0), 1e-6 at 64 elements.
TEST(FemModes, PinnedPinnedGivesTheSineModes) {
  BeamParameters p = test::deluca_panzer_beam();
  p.hub_inertia = p.tip_mass = 0.0;
  p.base = BeamBase::Pinned;
  p.tip = BeamTip::Pinned;
  const double l = p.length, c = std::sqrt(p.flexural_rigidity / (p.linear_density * std::pow(l, 4)));
  std::vector<double> previous(3, 1e300);
  for (int elements : {16, 32, 64}) {
    const FemModes f = fem(p, elements, 3);
    for (int j = 0; j < 3; ++j) {
      const double n = (j + 1) * M_PI, err = f.omega(j) / (n * n * c) - 1.0;
      EXPECT_GT(err, 0.0);
      EXPECT_LT(err, previous[j]);
      previous[j] = err;
      if (elements < 64) continue;
      EXPECT_LT(err, 1e-6) << "mode " << j + 1;
      EXPECT_GT(f.hub_slope(j), 0.0);
      for (double x : points(l, 7)) {
        EXPECT_NEAR(f.shape(x)(j), std::sqrt(2.0 / (p.linear_density * l)) * std::sin(n * x / l), 1e-6)
            << "mode " << j + 1 << ", x = " << x;
      }
    }
  }
  std::printf("[ fem pinned-pinned ] 64 elements: relative error of ω1..3 = %.3e %.3e %.3e\n", previous[0],
              previous[1], previous[2]);
}

// Pinned base, free tip (the rigid mode about the pin is dropped), 64 elements: frequencies to 1e-6 and
// absolute shapes to 1e-6 of BeamModes.
TEST(FemModes, PinnedFreeMatchesBeamModesAndDropsTheRigidMode) {
  BeamParameters p = test::deluca_panzer_beam();
  p.base = BeamBase::Pinned;
  const BeamModes exact(p, 3);
  const FemModes f = fem(p, 64, 3);
  const std::vector<double> xs = points(p.length, 5);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(f.omega(j) / exact.omega(j), 1.0, 1e-6) << "mode " << j + 1;
    for (double x : xs) EXPECT_NEAR(f.shape(x)(j), exact.shape(x)(j), 1e-6 * peak(exact, j, 0, xs));
  }
}

// Clamped link, no payload: ϱ = I and k = diag(ω²) to 1e-10 by modal_integrals (exact quadrature of the
// cubic shapes between nodes); also for a stepped link given by sections.
TEST(FemModes, ModalIntegralsAreOrthonormal) {
  LinkSpec link;
  link.length = 1.0;
  link.linear_density = 1.0;
  link.flexural_rigidity = 1.0;
  LinkSpec stepped = link;
  stepped.sections = {{0.0, 0.4, 1.5, 3.0}, {0.4, 1.0, 0.5, 0.8}};
  for (const LinkSpec* l : {&link, &stepped}) {
    const FemModes f = fem(unit_beam(BeamBase::Clamped), 16, 6, l->sections);
    const ModalIntegrals mi = modal_integrals(f, *l);
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k) {
        EXPECT_NEAR(mi.rho(j, k), j == k ? 1.0 : 0.0, 1e-10) << j << "," << k;
        EXPECT_NEAR(mi.k(j, k) / (f.omega(j) * f.omega(k)), j == k ? 1.0 : 0.0, 1e-10) << j << "," << k;
      }
  }
}

// Three sections with the same properties give the uniform link's mesh and modes to 1e-12.
TEST(FemModes, IdenticalSectionsEqualTheUniformLink) {
  const BeamParameters p = test::deluca_panzer_beam();
  const double r = p.linear_density, ei = p.flexural_rigidity;
  const FemModes uniform = fem(p, 10, 4);
  const FemModes split = fem(p, 10, 4, {{0.0, 0.14, r, ei}, {0.14, 0.35, r, ei}, {0.35, 0.7, r, ei}});
  ASSERT_EQ(split.elements(), 10);
  for (std::size_t i = 0; i < uniform.breakpoints().size(); ++i)
    EXPECT_NEAR(split.breakpoints()[i], uniform.breakpoints()[i], 1e-15);
  const std::vector<double> xs = points(0.7, 9);
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(split.omega(j) / uniform.omega(j), 1.0, 1e-12);
    EXPECT_NEAR(split.hub_slope(j) / uniform.hub_slope(j), 1.0, 1e-12);
    for (double x : xs) EXPECT_NEAR(split.shape(x)(j), uniform.shape(x)(j), 1e-12 * peak(uniform, j, 0, xs));
  }
}

// Stepped clamped link, a light stiff section (ρ 1, EI 2) then a heavy soft one (ρ 2, EI 1): ω_1 decreases
// as the elements double, with error O(h⁴) (observed rate > 3.5 against 256 elements), and lies between
// the uniform links of each section's properties (pointwise bounds on the Rayleigh quotient).
TEST(FemModes, SteppedLinkConvergesAndLiesBetweenItsUniformParts) {
  const std::vector<LinkSection> steps = {{0.0, 0.5, 1.0, 2.0}, {0.5, 1.0, 2.0, 1.0}};
  const double reference = fem(unit_beam(BeamBase::Clamped), 256, 1, steps).omega(0);
  double previous_error = 0.0, previous = 1e300;
  for (int n : {4, 8, 16, 32, 64}) {
    const double w = fem(unit_beam(BeamBase::Clamped), n, 1, steps).omega(0);
    const double error = w / reference - 1.0;
    EXPECT_LT(w, previous);
    if (n > 4) {
      const double rate = std::log2(previous_error / error);
      std::printf("[ fem stepped ] N = %2d: ω1 relative error %.3e, rate %.2f\n", n, error, rate);
      EXPECT_GT(rate, 3.5) << "N = " << n;
    } else {
      std::printf("[ fem stepped ] N = %2d: ω1 relative error %.3e\n", n, error);
    }
    previous_error = error;
    previous = w;
  }
  BeamParameters stiff = unit_beam(BeamBase::Clamped), soft = stiff;
  stiff.flexural_rigidity = 2.0;
  soft.linear_density = 2.0;
  EXPECT_GT(reference, BeamModes(soft, 1).omega(0));
  EXPECT_LT(reference, BeamModes(stiff, 1).omega(0));
}

// Inside elements each derivative is the central difference of the one below (h = 1e-6 ℓ), to 1e-7 of
// its peak, for φ (hub frame) and for the absolute Y.
TEST(FemModes, DerivativesAgreeWithCentralDifferences) {
  const FemModes f = fem(test::deluca_panzer_beam(), 6, 4);
  const std::vector<double> nodes = f.breakpoints();
  std::vector<double> xs;
  for (std::size_t e = 0; e + 1 < nodes.size(); ++e)
    for (double t : {0.21, 0.5, 0.83}) xs.push_back(nodes[e] + t * (nodes[e + 1] - nodes[e]));
  const double h = 1e-6 * f.length();
  for (int j = 0; j < f.size(); ++j)
    for (int d = 0; d < 3; ++d) {
      const double scale = peak(f, j, d + 1, xs);
      for (double x : xs) {
        const double fd = (f.shape(x + h, d)(j) - f.shape(x - h, d)(j)) / (2 * h);
        EXPECT_NEAR(fd, f.shape(x, d + 1)(j), 1e-7 * scale) << "mode " << j + 1 << ", d = " << d << ", x = " << x;
        const double fy = (f.absolute_shape(j, x + h, d) - f.absolute_shape(j, x - h, d)) / (2 * h);
        EXPECT_NEAR(fy, f.absolute_shape(j, x, d + 1), 1e-7 * std::max(scale, std::abs(f.hub_slope(j))));
      }
    }
}

// evaluate() is called in inner loops: no heap allocation at all (counted at malloc), and none by Eigen
// in this file's code (EIGEN_RUNTIME_NO_MALLOC), into a full matrix or a strided block.
TEST(FemModes, EvaluateAllocatesNothing) {
  const FemModes f = fem(test::deluca_panzer_beam(), 24, 5);
  Eigen::MatrixXd out(f.size(), 4), big(f.size() + 3, 6);
  double sum = 0.0;
#if FLEXLINK_COUNT_MALLOC
  const long before = g_heap_allocations;
#endif
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i <= 200; ++i) {
    const double x = f.length() * i / 200.0;
    f.evaluate(x, out);
    f.evaluate(x, big.block(1, 1, f.size(), 4));
    sum += out(0, 0) + big(1, 1) + f.absolute_shape(1, x, 2);
  }
  Eigen::internal::set_is_malloc_allowed(true);
#if FLEXLINK_COUNT_MALLOC
  EXPECT_EQ(g_heap_allocations - before, 0);
  const long control = g_heap_allocations;
  EXPECT_EQ(f.shape(0.3).size(), f.size());  // ModalBasis::shape() allocates, inside the library
  EXPECT_GT(g_heap_allocations, control) << "the counter misses the library's allocations";
#endif
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(out, big.block(1, 1, f.size(), 4));
#if !FLEXLINK_COUNT_MALLOC
  GTEST_SKIP() << "malloc not interposable here (sanitizer build): only Eigen allocations in this file were checked";
#endif
}

TEST(FemModes, BadInputIsRefusedWithAMessage) {
  auto message = [](const std::vector<LinkSection>& s, int elements = 8, int count = 2) {
    try {
      fem(unit_beam(BeamBase::Clamped), elements, count, s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({{0.0, 0.4, 1, 1}, {0.5, 1.0, 1, 1}}).find("gap of 0.1 m between section 0"), std::string::npos);
  EXPECT_NE(message({{0.0, 0.6, 1, 1}, {0.5, 1.0, 1, 1}}).find("section 1 (starts at 0.5) overlaps section 0"),
            std::string::npos);
  EXPECT_NE(message({{0.1, 1.0, 1, 1}}).find("gap of 0.1 m between the joint"), std::string::npos);
  EXPECT_NE(message({{0.0, 0.9, 1, 1}}).find("and the tip"), std::string::npos);
  EXPECT_NE(message({{0.0, 1.0, 0, 1}}).find("linear density"), std::string::npos);
  EXPECT_NE(message({}, 0).find("elements = 0"), std::string::npos);
  // Clamped: 2N free DOFs, no rigid mode; hub base: 2N + 1 free DOFs minus the rigid one.
  EXPECT_EQ(message({}, 3, 6), "");
  EXPECT_NE(message({}, 3, 7).find("3 elements carry only 6 flexible modes"), std::string::npos);
  EXPECT_EQ(fem(unit_beam(BeamBase::Hub), 3, 6).size(), 6);
  EXPECT_THROW(fem(unit_beam(BeamBase::Hub), 3, 7), InputError);
  EXPECT_EQ(fem(unit_beam(BeamBase::Clamped), 1, 2).size(), 2);  // one element still works
}
