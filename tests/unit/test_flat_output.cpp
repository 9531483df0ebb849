// Flat output and rest-to-rest plans of seed 003 on the De Luca-Panzer arm.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "flexlink/error.hpp"
#include "flexlink/modes/quadrature.hpp"
#include "flexlink/modes/root_finding.hpp"
#include "flexlink/traj/flat_output.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {
using Real = __float128;  // 113-bit mantissa: the reference must be far more precise than double
FlatOutputModel deluca_panzer(int modes) {
  return flat_output_model(BeamModes(test::deluca_panzer_beam(), modes));
}

// δ_i(T) and δ̇_i(T) of (6) under the plan's torque from rest, by Duhamel's integral with 24-point
// Gauss-Legendre on 40 panels per piece: independent of the plan's own δ formula.
std::pair<double, double> duhamel(const FlatOutputPlan& plan, int i, double T) {
  const double w = plan.model().omega[i], k = plan.model().hub_slope[i];
  double d = 0.0, dd = 0.0;
  for (const auto& piece : plan.pieces()) {
    const double a = piece.t0, b = std::min(T, piece.t0 + piece.h);
    if (b <= a) continue;
    const Quadrature q = gauss_legendre_composite(24, 40, a, b);
    for (std::size_t j = 0; j < q.x.size(); ++j) {
      const double tau = plan.torque(q.x[j]);
      d += q.w[j] * k * std::sin(w * (T - q.x[j])) / w * tau;
      dd += q.w[j] * k * std::cos(w * (T - q.x[j])) * tau;
    }
  }
  return {d, dd};
}

double peak_deformation(const FlatOutputPlan& plan, int i) {
  double peak = 0.0;
  for (int k = 0; k <= 2000; ++k) peak = std::max(peak, std::abs(plan.delta(plan.duration() * k / 2000.0, i)));
  return peak;
}

// Torque (12) evaluated independently: quad-precision monomials of the smoothstep's derivative
// S'(s) = s^m (1−s)^m / B(m+1, m+1) in each smoothing phase, and the α_i of (12) from the product Π(s² + ω_j²).
Real independent_torque(const FlatOutputPlan& plan, double t) {
  const FlatOutputModel& m = plan.model();
  const int ne = static_cast<int>(m.omega.size()), mm = 2 * ne + 1;
  // α of s² Π (s² + ω²) = Σ α_i s^{2i+2}, normalised by Π ω²
  std::vector<Real> alpha{Real(1)};
  for (double w : m.omega) {
    std::vector<Real> next(alpha.size() + 1, Real(0));
    for (std::size_t i = 0; i < alpha.size(); ++i) {
      next[i] += alpha[i] * (Real)w * w;
      next[i + 1] += alpha[i];
    }
    alpha = next;
  }
  Real prod = Real(1);
  for (double w : m.omega) prod *= (Real)w * w;
  // locate the piece and its acceleration levels (A: 0 → a, C: a → −a, E: −a → 0)
  int p = 0;
  while (p + 1 < static_cast<int>(plan.pieces().size()) && t > plan.pieces()[p].t0 + plan.pieces()[p].h) ++p;
  const auto& piece = plan.pieces()[p];
  const Real s = (t - piece.t0) / piece.h;
  const Real start = piece.acc.coefficients().front(), end = piece.acc.coefficients().back();
  if (piece.acc.degree() == 0) return (Real)m.J * start;  // constant phases B and D: τ = J ÿ
  // coefficients of s^m (1−s)^m, then its derivatives by exact monomial differentiation
  std::vector<Real> c(2 * mm + 1, Real(0));
  Real binom = Real(1);
  for (int k = 0; k <= mm; ++k) {
    c[mm + k] = ((k % 2) ? -binom : binom);
    binom = binom * (mm - k) / (k + 1);
  }
  Real beta = Real(1);  // B(m+1, m+1) = (m!)² / (2m+1)!
  for (int k = 1; k <= mm; ++k) beta *= (Real)k / (mm + k);
  beta /= (2 * mm + 1);
  auto eval = [&](const std::vector<Real>& poly) {
    Real v = Real(0);
    for (int k = static_cast<int>(poly.size()) - 1; k >= 0; --k) v = v * s + poly[k];
    return v;
  };
  Real tau = 0;
  // ÿ = start + (end − start) S(s): the S itself for i = 0 from the plan (S has no cancellation problem)
  const Real S = (piece.acc(static_cast<double>(s)) - start) / (end - start);
  tau += alpha[0] * (start + (end - start) * S);
  std::vector<Real> d = c;  // derivative order 1 of S is c / beta
  int order = 1;
  for (int i = 1; i <= ne; ++i) {
    while (order < 2 * i) {  // differentiate c to get S^(order+1)
      std::vector<Real> nd(d.size() > 1 ? d.size() - 1 : 1, Real(0));
      for (std::size_t k = 1; k < d.size(); ++k) nd[k - 1] = d[k] * (Real)k;
      d = nd;
      ++order;
    }
    // here d/beta = S^(2i); in time: h^{-2i}
    tau += alpha[i] * (end - start) * eval(d) / beta / [&] { Real hp = 1; for (int r = 0; r < 2 * i; ++r) hp *= piece.h; return hp; }();
  }
  return (Real)m.J * tau / prod;
}
}  // namespace

// (8)-(9): with the c_i of (8), y/τ = Π(ω²)/J / (s² Π(s² + ω²)) — no zeros — at complex test points (1e-12).
TEST(FlatOutput, CoefficientsGiveMaximumRelativeDegree) {
  const FlatOutputModel m = deluca_panzer(4);
  const std::vector<double> c = flat_output_coefficients(m);
  for (std::complex<double> s : {std::complex<double>(0.5, 3.0), std::complex<double>(-2.0, 40.0)}) {
    std::complex<double> g = 1.0 / (m.J * s * s), ref = 1.0 / (m.J * s * s);
    for (std::size_t i = 0; i < c.size(); ++i) {
      const double w2 = m.omega[i] * m.omega[i];
      g += c[i] * m.hub_slope[i] / (s * s + w2);
      ref *= w2 / (s * s + w2);
    }
    EXPECT_NEAR(std::abs(g / ref - 1.0), 0.0, 1e-12) << s;
  }
  // Q of (10) maps (θ, δ) to (y, ÿ, …): its first row is (1, c).
  const Eigen::MatrixXd Q = flat_output_map(m);
  EXPECT_EQ(Q(0, 0), 1.0);
  EXPECT_EQ(Q(0, 1), c[0]);
  EXPECT_NEAR(Q(2, 1), c[0] * std::pow(m.omega[0], 4), 1e-9 * std::abs(Q(2, 1)));
}

// Seed 003 sect. 5: Δθ = π/2, T = 2 s, n_e = 3. With T̃_M = 0.2 the bang-bang level is 1.2 N m for
// T̃_S = 0.27845 (found by Brent, asserted to 1e-3 on the level). The polynomial plan's peak is 2.521 N m, so
// the level is 47.6 % of it — "roughly half" (the paper's "about 60 % less" would put the polynomial peak at
// 3 N m; we report our figure). Residual deformation and rate at T below 1e-9 of the peak deformation.
TEST(SmoothBangBang, DeLucaPanzerLevelAndNoResidual) {
  const FlatOutputModel m = deluca_panzer(3);
  auto level = [&](double ts) { return bang_bang_level(smooth_bang_bang_for_duration(m, M_PI / 2, 2.0, {ts, 0.2})) - 1.2; };
  const double ts = brent_root(level, 0.2, 0.35, level(0.2), level(0.35), 1e-10);
  EXPECT_NEAR(ts, 0.27845, 5e-5);
  const FlatOutputPlan plan = smooth_bang_bang_for_duration(m, M_PI / 2, 2.0, {ts, 0.2});
  EXPECT_NEAR(bang_bang_level(plan), 1.2, 1e-3);
  EXPECT_NEAR(plan.peak_torque(), 1.2, 1e-3);  // no overshoot in the smoothing phases
  EXPECT_NEAR(plan.y(2.0), M_PI / 2, 1e-12);
  const double poly_peak = polynomial_plan(m, M_PI / 2, 2.0).peak_torque();
  EXPECT_NEAR(poly_peak, 2.521, 1e-3);
  EXPECT_NEAR(1.2 / poly_peak, 0.476, 1e-3);
  for (int i = 0; i < 3; ++i) {
    const double peak = peak_deformation(plan, i);
    const auto [d, dd] = duhamel(plan, i, 2.0);
    EXPECT_LT(std::abs(d), 1e-9 * peak) << "mode " << i + 1;
    EXPECT_LT(std::abs(dd) / m.omega[i], 1e-9 * peak) << "mode " << i + 1;
    // and the plan's own δ(t) is the true response (mid-motion, 1e-9 of the peak)
    EXPECT_NEAR(duhamel(plan, i, 0.77).first, plan.delta(0.77, i), 1e-9 * peak) << "mode " << i + 1;
  }
}

// Case (b) inverts case (a): for the level found in (a) the minimum duration is 2 s to 1e-6.
TEST(SmoothBangBang, TorqueCaseInvertsDurationCase) {
  const FlatOutputModel m = deluca_panzer(3);
  const SmoothBangBangFractions f{0.27845, 0.2};
  const double tau = bang_bang_level(smooth_bang_bang_for_duration(m, M_PI / 2, 2.0, f));
  const FlatOutputPlan b = smooth_bang_bang_for_torque(m, M_PI / 2, tau, f);
  EXPECT_NEAR(b.duration(), 2.0, 1e-6);
  EXPECT_NEAR(bang_bang_level(b), tau, 1e-9);
}

// Eight modes: the torque agrees with an independent quad-precision evaluation of (12) to 1e-10 of its peak,
// and the residual of the 8-mode model is below 1e-9 of the peak deformation.
TEST(SmoothBangBang, EightModesStayAccurate) {
  const FlatOutputModel m = deluca_panzer(8);
  const FlatOutputPlan plan = smooth_bang_bang_for_duration(m, M_PI / 2, 2.0, {0.28, 0.2});
  const double peak = plan.peak_torque();
  for (int k = 1; k < 200; ++k) {
    const double t = 2.0 * k / 200.0 + 1e-4;
    EXPECT_NEAR(plan.torque(t), static_cast<double>(independent_torque(plan, t)), 1e-10 * peak) << "t = " << t;
  }
  for (int i = 0; i < 8; ++i) {
    const double pk = peak_deformation(plan, i);
    const auto [d, dd] = duhamel(plan, i, 2.0);
    EXPECT_LT(std::abs(d), 1e-9 * pk) << "mode " << i + 1;
    EXPECT_LT(std::abs(dd) / m.omega[i], 1e-9 * pk) << "mode " << i + 1;
  }
}

// Bad input names the parameter: Δθ = 0, T ≤ 0, τ_max ≤ 0, fractions with T̃_S + T̃_M/2 ≥ 0.5.
TEST(SmoothBangBang, BadInput) {
  const FlatOutputModel m = deluca_panzer(3);
  auto message = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { smooth_bang_bang_for_duration(m, 0.0, 2.0); }).find("displacement"), std::string::npos);
  EXPECT_NE(message([&] { smooth_bang_bang_for_duration(m, 1.0, -1.0); }).find("duration"), std::string::npos);
  EXPECT_NE(message([&] { smooth_bang_bang_for_torque(m, 1.0, 0.0); }).find("tau_max"), std::string::npos);
  EXPECT_NE(message([&] { smooth_bang_bang_for_duration(m, 1.0, 2.0, {0.3, 0.4}); }).find("fractions"), std::string::npos);
  EXPECT_NE(message([&] { polynomial_plan(m, 1.0, 0.0); }).find("duration"), std::string::npos);
}

// ---- the damped extension: modal damping ζ_i and viscous joint friction b ---------------------------------

namespace {
FlatOutputModel damped_deluca_panzer(int modes, double b) {
  FlatOutputModel m = deluca_panzer(modes);
  m.zeta = {0.02, 0.03, 0.05, 0.01, 0.02, 0.02, 0.03, 0.04};
  m.zeta.resize(static_cast<std::size_t>(modes));
  m.viscous = b;
  return m;
}

// The damped model J θ̈ = u, δ̈ + 2ζωδ̇ + ω²δ = φ'(0) u, u = τ − b θ̇_h, integrated from rest under the plan's
// torque by classical RK4 (a test reference), n steps per piece so that no step straddles a breakpoint.
// Returns the state (θ, δ_1…, θ̇, δ̇_1…) at the plan's end.
Eigen::VectorXd rk4_damped(const FlatOutputModel& m, const FlatOutputPlan& plan, int steps_per_piece) {
  const int n = static_cast<int>(m.omega.size());
  auto f = [&](double t, const Eigen::VectorXd& x) {
    Eigen::VectorXd dx(2 * (n + 1));
    dx.head(n + 1) = x.tail(n + 1);
    double hub_rate = x(n + 1);
    for (int i = 0; i < n; ++i) hub_rate += m.hub_slope[i] * x(n + 2 + i);
    const double u = plan.torque(t) - m.viscous * hub_rate;
    dx(n + 1) = u / m.J;
    for (int i = 0; i < n; ++i)
      dx(n + 2 + i) = m.hub_slope[i] * u - 2.0 * m.zeta[i] * m.omega[i] * x(n + 2 + i) - m.omega[i] * m.omega[i] * x(1 + i);
    return dx;
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * (n + 1));
  for (const auto& piece : plan.pieces()) {
    const double h = piece.h / steps_per_piece;
    for (int k = 0; k < steps_per_piece; ++k) {
      const double t = piece.t0 + k * h;
      const Eigen::VectorXd k1 = f(t, x), k2 = f(t + h / 2, x + h / 2 * k1), k3 = f(t + h / 2, x + h / 2 * k2),
                            k4 = f(t + h, x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  return x;
}
}  // namespace

// Undamped, the damped definition y = θ + aθ̇ + Σ(c_i δ_i + d_i δ̇_i) is (8): a = 0, d = 0, c = (8) to 1e-12.
TEST(DampedFlatOutput, UndampedLimitIsEquation8) {
  const FlatOutputModel m = deluca_panzer(4);
  const FlatOutputDefinition def = flat_output_definition(m);
  const std::vector<double> c = flat_output_coefficients(m);
  EXPECT_EQ(def.a, 0.0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(def.c[i], c[i], 1e-12 * std::abs(c[i])) << "mode " << i + 1;
    EXPECT_NEAR(def.d[i], 0.0, 1e-12 * std::abs(c[i])) << "mode " << i + 1;
  }
  // friction alone changes neither the flat output nor (8)
  FlatOutputModel mb = m;
  mb.viscous = 0.05;
  EXPECT_FALSE(mb.damped());
  EXPECT_EQ(flat_output_coefficients(mb), c);
  // damped, the undamped forms refuse
  EXPECT_THROW(flat_output_coefficients(damped_deluca_panzer(3, 0.0)), Error);
}

// The definition (partial fractions at the damped roots) and the plan's parametrisation θ = P(D) y,
// δ_i = (φ_i' J/ω_i²) D² Π_{j≠i} p_j(D)/ω_j² y are two independent derivations: the definition applied to the
// plan's θ, θ̇, δ, δ̇ gives back y to 1e-10 rad at 50 times, for 3 and 8 modes.
TEST(DampedFlatOutput, DefinitionRecoversTheFlatOutput) {
  for (int modes : {3, 8}) {
    const FlatOutputModel m = damped_deluca_panzer(modes, 0.02);
    const FlatOutputDefinition def = flat_output_definition(m);
    double a = 0.0;  // −P'(0) = −Σ 2ζ_j/ω_j
    for (int j = 0; j < modes; ++j) a -= 2.0 * m.zeta[j] / m.omega[j];
    EXPECT_NEAR(def.a, a, 1e-14);
    const FlatOutputPlan plan = smooth_bang_bang_for_duration(m, M_PI / 2, 2.0, {0.28, 0.2});
    for (int k = 0; k <= 50; ++k) {
      const double t = 2.0 * k / 50.0 + (k == 50 ? 0.0 : 1e-3);
      double y = plan.theta(t) + def.a * plan.theta(t, true);
      for (int i = 0; i < modes; ++i) y += def.c[i] * plan.delta(t, i) + def.d[i] * plan.delta(t, i, true);
      EXPECT_NEAR(y, plan.y(t), 1e-10) << modes << " modes, t = " << t;
    }
  }
}

// Rest to rest on the damped model with friction b = 0.02 N m s/rad: integrated independently (RK4, 2e4 steps per
// piece) from rest under the plan's torque, the arm ends at rest at Δθ — δ and δ̇/ω below 1e-9 of the peak
// deformation, hub angle within 1e-9 rad — while the undamped plan leaves a residual above 1e-3 of the peak.
TEST(DampedFlatOutput, RestToRestOnTheDampedModel) {
  const FlatOutputModel m = damped_deluca_panzer(3, 0.02);
  const FlatOutputPlan plan = smooth_bang_bang_for_duration(m, M_PI / 2, 2.0, {0.28, 0.2});
  FlatOutputModel undamped = m;
  undamped.zeta.clear();
  undamped.viscous = 0.0;
  const FlatOutputPlan naive = smooth_bang_bang_for_duration(undamped, M_PI / 2, 2.0, {0.28, 0.2});
  const Eigen::VectorXd x = rk4_damped(m, plan, 20000), xn = rk4_damped(m, naive, 20000);
  double hub = x(0), hub_rate = x(4);
  for (int i = 0; i < 3; ++i) {
    hub += m.hub_slope[i] * x(1 + i);
    hub_rate += m.hub_slope[i] * x(5 + i);
  }
  EXPECT_NEAR(hub, M_PI / 2, 1e-9);
  EXPECT_NEAR(hub_rate, 0.0, 1e-8);
  double worst_naive = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double pk = peak_deformation(plan, i);
    EXPECT_LT(std::abs(x(1 + i)), 1e-9 * pk) << "mode " << i + 1;
    EXPECT_LT(std::abs(x(5 + i)) / m.omega[i], 1e-9 * pk) << "mode " << i + 1;
    worst_naive = std::max(worst_naive, std::abs(xn(1 + i)) / pk);
  }
  EXPECT_GT(worst_naive, 1e-3);
  // and the plan's hub angle is the simulated one at the end
  EXPECT_NEAR(plan.hub_angle(2.0), M_PI / 2, 1e-12);
}

// Case (b) with friction (bisection on the peak) inverts case (a): 2 s to 1e-6.
TEST(DampedFlatOutput, TorqueCaseInvertsDurationCaseWithFriction) {
  const FlatOutputModel m = damped_deluca_panzer(3, 0.02);
  const SmoothBangBangFractions f{0.27845, 0.2};
  const double peak = smooth_bang_bang_for_duration(m, M_PI / 2, 2.0, f).peak_torque();
  const FlatOutputPlan b = smooth_bang_bang_for_torque(m, M_PI / 2, peak, f);
  EXPECT_NEAR(b.duration(), 2.0, 1e-6);
  EXPECT_NEAR(b.peak_torque(), peak, 1e-9);
  // friction raises the torque of the constant-acceleration phase above J a (that of the frictionless plan)
  EXPECT_GT(peak, smooth_bang_bang_for_duration(deluca_panzer(3), M_PI / 2, 2.0, f).peak_torque());
}

// Bad damping input names it.
TEST(DampedFlatOutput, BadInput) {
  FlatOutputModel m = deluca_panzer(3);
  m.zeta = {0.01, 0.02};
  EXPECT_THROW(flat_output_definition(m), InputError);
  m.zeta = {0.01, 0.02, 1.0};
  EXPECT_THROW(flat_output_definition(m), InputError);
  m.zeta.clear();
  m.viscous = -1.0;
  EXPECT_THROW(flat_output_definition(m), InputError);
}
