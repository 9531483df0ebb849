// Input shaping (Singer-Seering 1990) of rigid torque commands on the De Luca-Panzer arm.
#include <gtest/gtest.h>

#include <cmath>

#include "flexlink/error.hpp"
#include "flexlink/modes/quadrature.hpp"
#include "flexlink/traj/input_shaping.hpp"
#include "support/arms.hpp"
#include "support/errors.hpp"

using namespace flexlink;

namespace {

ModalModel dp_modes(double zeta = 0.0) { return modal_model(OneLinkPlant(test::deluca_panzer(3, BasisKind::Unconstrained, zeta))); }

// (η, η̇) at t of η̈ + 2ζωη̇ + ω²η = g τ from rest, by Duhamel's integral of the plan's own τ(t) (the
// convolution sum, not its segments) with 24-point Gauss-Legendre on 8 panels between breakpoints.
std::pair<double, double> duhamel(const TorquePlan& plan, const DampedMode& m, double g, double t) {
  const double wd = m.omega * std::sqrt(1.0 - m.zeta * m.zeta), s = m.zeta * m.omega;
  const std::vector<double> b = plan.breakpoints();
  double d = 0.0, dd = 0.0;
  for (std::size_t k = 0; k + 1 < b.size(); ++k) {
    const double lo = b[k], hi = std::min(b[k + 1], t);
    if (hi <= lo) continue;
    const Quadrature q = gauss_legendre_composite(24, 8, lo, hi);
    for (std::size_t j = 0; j < q.x.size(); ++j) {
      const double u = t - q.x[j], e = std::exp(-s * u), tau = plan.torque(q.x[j]);
      d += q.w[j] * g * e * std::sin(wd * u) / wd * tau;
      dd += q.w[j] * g * e * (std::cos(wd * u) - s * std::sin(wd * u) / wd) * tau;
    }
  }
  return {d, dd};
}

double amplitude(const std::pair<double, double>& x, const DampedMode& m) {
  const double wd = m.omega * std::sqrt(1.0 - m.zeta * m.zeta);
  return std::hypot(x.first, (x.second + m.zeta * m.omega * x.first) / wd);
}

// Golden-section minimum of f on [a, b].
template <class F>
double minimum(F f, double a, double b) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  for (int i = 0; i < 200; ++i) {
    if (f(c) < f(d)) b = d; else a = c;
    c = b - g * (b - a), d = a + g * (b - a);
  }
  return f(0.5 * (a + b));
}

}  // namespace

// The modes of K φ = ω² M φ for the unconstrained basis are the basis's own (6.33) frequencies (1e-9) and
// carry the modal damping set on the basis (1e-12); J = M_θθ = J_0 + ρℓ³/3 + M_p ℓ² (1e-12).
TEST(InputShaping, ModalModelOfTheArm) {
  const ModalModel mm = dp_modes(0.02);
  ASSERT_EQ(mm.modes.size(), 3u);
  const double w[] = {25.461714821197141, 77.559892223547507, 143.71337771265931};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mm.modes[i].omega, w[i], 1e-9 * w[i]);
    EXPECT_NEAR(mm.modes[i].zeta, 0.02, 1e-12);
  }
  EXPECT_NEAR(mm.inertia, 1.95e-3 + 2.975 * 0.343 / 3.0 + 0.117 * 0.49, 1e-12);
}

// Closed forms of the percentage vibration for an undamped design at ω_m, r = ω/ω_m (1e-12):
// ZV |cos(πr/2)|, ZVD cos²(πr/2), EI |(1 − V)/2 + (1 + V)/2 cos(πr)|; ZV and ZVD vanish at r = 1 for a
// damped mode too (ζ = 0.1, 1e-14), and ZVD's derivative there (central difference, 1e-7).
TEST(InputShaping, ShapersMatchClosedForms) {
  const DampedMode m{25.0, 0.0};
  const InputShaper zv = zv_shaper(m), zvd = zvd_shaper(m), ei = ei_shaper(m, 0.05);
  ASSERT_EQ(zv.impulses().size(), 2u);
  EXPECT_NEAR(zv.impulses()[1].time, M_PI / 25.0, 1e-15);
  EXPECT_NEAR(ei.impulses()[0].amplitude, 1.05 / 4.0, 1e-12);
  EXPECT_NEAR(ei.impulses()[1].amplitude, 0.95 / 2.0, 1e-12);
  EXPECT_NEAR(ei.impulses()[2].amplitude, 1.05 / 4.0, 1e-12);
  EXPECT_NEAR(ei.impulses()[1].time, M_PI / 25.0, 1e-14);
  EXPECT_NEAR(ei.impulses()[2].time, 2.0 * M_PI / 25.0, 1e-14);
  for (double r = 0.7; r <= 1.3001; r += 0.05) {
    const DampedMode a{25.0 * r, 0.0};
    EXPECT_NEAR(zv.residual(a), std::abs(std::cos(M_PI * r / 2.0)), 1e-12) << r;
    EXPECT_NEAR(zvd.residual(a), std::pow(std::cos(M_PI * r / 2.0), 2), 1e-12) << r;
    EXPECT_NEAR(ei.residual(a), std::abs(0.475 + 0.525 * std::cos(M_PI * r)), 1e-12) << r;
  }
  const DampedMode d{25.0, 0.1};
  EXPECT_LT(zv_shaper(d).residual(d), 1e-14);
  EXPECT_LT(zvd_shaper(d).residual(d), 1e-14);
  const double h = 1e-4;
  const InputShaper zvdd = zvd_shaper(d);
  const double slope = (zvdd.residual({25.0 + h, 0.1}) - zvdd.residual({25.0 - h, 0.1})) / (2 * h);
  EXPECT_LT(std::abs(slope), 1e-7);
}

// Damped EI (Singhose-Seering-Singer): the defining conditions hold — V(ω_m) = V_tol (1e-12) and two exact
// zeros, one below and one above ω_m (minimum of V below 1e-9) — and the solution agrees with the published
// curve fits of A_1, A_3, t_2/T_d (Singhose et al. 1997; fits to ζ ≤ 0.3, V ≤ 0.15) within 1e-3.
TEST(InputShaping, DampedEiMatchesPublishedFits) {
  const double V = 0.05;
  for (double z : {0.02, 0.05, 0.1}) {
    const DampedMode m{10.0, z};
    const InputShaper ei = ei_shaper(m, V);
    ASSERT_EQ(ei.impulses().size(), 3u);
    const double Td = 2.0 * M_PI / (10.0 * std::sqrt(1.0 - z * z));
    const double A1 = 0.24968 + 0.24961 * V + 0.80008 * z + 1.23328 * V * z + 0.49599 * z * z + 3.17320 * V * z * z;
    const double A3 = 0.25149 + 0.21474 * V - 0.83249 * z + 1.41498 * V * z + 0.85181 * z * z - 4.90094 * V * z * z;
    const double t2 = 0.49990 + 0.46159 * V * z + 4.26169 * V * z * z + 1.75601 * V * z * z * z + 8.57843 * V * V * z -
                      108.644 * V * V * z * z + 336.989 * V * V * z * z * z;
    EXPECT_NEAR(ei.impulses()[0].amplitude, A1, 1e-3) << z;
    EXPECT_NEAR(ei.impulses()[2].amplitude, A3, 1e-3) << z;
    EXPECT_NEAR(ei.impulses()[1].time / Td, t2, 1e-3) << z;
    EXPECT_NEAR(ei.impulses()[2].time, Td, 1e-14);
    EXPECT_NEAR(ei.residual(m), V, 1e-12) << z;
    auto Vw = [&](double w) { return ei.residual({w, z}); };
    EXPECT_LT(minimum(Vw, 7.0, 10.0), 1e-9) << z;
    EXPECT_LT(minimum(Vw, 10.0, 13.0), 1e-9) << z;
  }
}

// ZV on one undamped mode: the shaped bang-bang leaves no residual vibration of that mode. Exact closed form
// and Duhamel's integral of τ(t) both give residual/unshaped residual < 1e-9.
TEST(InputShaping, ZvLeavesSingleUndampedModeAtRest) {
  const ModalModel mm = dp_modes();
  const DampedMode m = mm.modes[0];
  const RigidCommand rigid(RigidCommandKind::BangBang, mm.inertia, M_PI / 2, 2.0);
  const InputShapedPlan unshaped(rigid, InputShaper()), plan(rigid, zv_shaper(m));
  const double T = plan.duration();
  const double r0 = residual_amplitude(unshaped.segments(), m, mm.gain[0]);
  EXPECT_GT(r0, 1e-4);  // the rigid command alone does leave vibration (5.3e-4 in modal units)
  EXPECT_LT(residual_amplitude(plan.segments(), m, mm.gain[0]), 1e-9 * r0);
  EXPECT_LT(amplitude(duhamel(plan, m, mm.gain[0], T), m), 1e-9 * r0);
  // the closed form and the quadrature agree on the unshaped command (1e-10 relative)
  EXPECT_NEAR(amplitude(duhamel(unshaped, m, mm.gain[0], 2.0), m), r0, 1e-10 * r0);
  // a trapezoid too
  const RigidCommand trap(RigidCommandKind::Trapezoid, mm.inertia, M_PI / 2, 2.0);
  const InputShapedPlan tplan(trap, zv_shaper(m));
  EXPECT_LT(amplitude(duhamel(tplan, m, mm.gain[0], tplan.duration()), m),
            1e-9 * residual_amplitude(InputShapedPlan(trap, InputShaper()).segments(), m, mm.gain[0]));
}

// Shaping multiplies the residual of the rigid command by V(ω, ζ) exactly (1e-10), for any actual mode.
// Robustness to a frequency error of ±10 %: the largest residual over the band is smaller for ZVD and EI
// (5 %) than for ZV. Insensitivity (the band where V ≤ 5 %) is widest for EI.
TEST(InputShaping, ZvdAndEiAreRobustToFrequencyError) {
  const ModalModel mm = dp_modes();
  const DampedMode m = mm.modes[0];
  const RigidCommand rigid(RigidCommandKind::BangBang, mm.inertia, M_PI / 2, 2.0);
  const InputShapedPlan unshaped(rigid, InputShaper());
  const InputShaper shapers[] = {zv_shaper(m), zvd_shaper(m), ei_shaper(m, 0.05)};
  double worst[3] = {0, 0, 0}, worst_v[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const InputShapedPlan plan(rigid, shapers[k]);
    for (int i = -20; i <= 20; ++i) {
      const DampedMode actual{m.omega * (1.0 + 0.1 * i / 20.0), i % 2 ? 0.01 : 0.0};
      const double r0 = residual_amplitude(unshaped.segments(), actual, mm.gain[0]);
      const double r = residual_amplitude(plan.segments(), actual, mm.gain[0]);
      EXPECT_NEAR(r, shapers[k].residual(actual) * r0, 1e-10 * r0);
      worst[k] = std::max(worst[k], r);
      worst_v[k] = std::max(worst_v[k], shapers[k].residual(actual));
    }
  }
  EXPECT_LT(worst[1], worst[0]);
  EXPECT_LT(worst[2], worst[0]);
  // percentage vibration at ±10 %: ZV 15.6 %, ZVD 2.4 %, EI 5 % (at ω_m; 2.4 % at the band ends)
  EXPECT_NEAR(worst_v[0], std::sin(0.05 * M_PI), 1e-3);
  EXPECT_NEAR(worst_v[1], std::pow(std::sin(0.05 * M_PI), 2), 1e-3);
  EXPECT_NEAR(worst_v[2], 0.05, 1e-3);
  // insensitivity width at 5 % (undamped): scan r = ω/ω_m outward from 1
  auto width = [&](const InputShaper& s) {
    double lo = 1.0, hi = 1.0;
    while (s.residual({m.omega * (lo - 1e-4), 0.0}) <= 0.05 && lo > 0.2) lo -= 1e-4;
    while (s.residual({m.omega * (hi + 1e-4), 0.0}) <= 0.05 && hi < 1.8) hi += 1e-4;
    return hi - lo;
  };
  const double wzv = width(shapers[0]), wzvd = width(shapers[1]), wei = width(shapers[2]);
  EXPECT_NEAR(wzv, 4.0 / M_PI * std::asin(0.05), 2e-4);            // 2·(2/π) arcsin 0.05 = 0.0637
  EXPECT_NEAR(wzvd, 4.0 / M_PI * std::asin(std::sqrt(0.05)), 2e-4);  // 0.287
  EXPECT_GT(wei, wzvd);
  EXPECT_GT(wzvd, wzv);
}

// Three modes (ζ = 2 %, trapezoid): the convolved ZV and ZVD shapers leave every mode at rest — residual of
// each mode (Duhamel quadrature) below 1e-9 of its unshaped residual; the EI shaper is not zero at ω_m by
// design, it leaves at most V_tol = 5 % of it. Quadrature and closed form agree to 1e-10.
TEST(InputShaping, ConvolvedShapersLeaveThreeModesAtRest) {
  const ModalModel mm = dp_modes(0.02);
  const RigidCommand rigid(RigidCommandKind::Trapezoid, mm.inertia, M_PI / 2, 2.0);
  const InputShapedPlan unshaped(rigid, InputShaper());
  for (ShaperKind kind : {ShaperKind::ZV, ShaperKind::ZVD, ShaperKind::EI}) {
    const InputShaper s = multi_mode_shaper(kind, mm.modes, 0.05);
    EXPECT_EQ(s.impulses().size(), kind == ShaperKind::ZV ? 8u : 27u) << to_string(kind);
    const InputShapedPlan plan(rigid, s);
    for (int i = 0; i < 3; ++i) {
      const DampedMode& m = mm.modes[i];
      const double r0 = residual_amplitude(unshaped.segments(), m, mm.gain[i]);
      const double r = amplitude(duhamel(plan, m, mm.gain[i], plan.duration()), m);
      EXPECT_NEAR(r, residual_amplitude(plan.segments(), m, mm.gain[i]), 1e-10 * r0);
      if (kind == ShaperKind::EI)
        EXPECT_LT(r, 0.05 * r0 * 1.0000001) << "mode " << i + 1;
      else
        EXPECT_LT(r, 1e-9 * r0) << to_string(kind) << " mode " << i + 1;
    }
  }
}

// Σ A_i = 1 keeps the rigid displacement: θ_r(end) = Δθ (1e-12 relative), by the plan's exact rigid response
// and by Gauss-Legendre of Δθ = ∫ (t_end − t) τ(t)/J dt; the rate at the end is 0 (1e-12).
TEST(InputShaping, RigidDisplacementIsKept) {
  const ModalModel mm = dp_modes(0.02);
  for (RigidCommandKind c : {RigidCommandKind::BangBang, RigidCommandKind::Trapezoid}) {
    for (ShaperKind k : {ShaperKind::ZV, ShaperKind::ZVD, ShaperKind::EI}) {
      const InputShapedPlan plan(RigidCommand(c, mm.inertia, -0.8, 1.5), multi_mode_shaper(k, mm.modes));
      const double T = plan.duration();
      EXPECT_NEAR(plan.hub_angle(T), -0.8, 1e-12 * 0.8) << to_string(c) << " " << to_string(k);
      EXPECT_NEAR(plan.hub_rate(T - 1e-12), 0.0, 1e-12);
      double d = 0.0;
      const std::vector<double> b = plan.breakpoints();
      for (std::size_t i = 0; i + 1 < b.size(); ++i) {
        const Quadrature q = gauss_legendre(4, b[i], b[i + 1]);
        for (std::size_t j = 0; j < q.x.size(); ++j) d += q.w[j] * (T - q.x[j]) * plan.torque(q.x[j]) / mm.inertia;
      }
      EXPECT_NEAR(d, -0.8, 1e-12 * 0.8);
    }
  }
  // the rigid level: 4 J Δθ/T² for bang-bang (exact), 4 J Δθ/(T²(1 − ramp)) for the trapezoid
  EXPECT_NEAR(RigidCommand(RigidCommandKind::BangBang, 2.0, 1.0, 2.0).level(), 2.0, 1e-15);
  EXPECT_NEAR(RigidCommand(RigidCommandKind::Trapezoid, 2.0, 1.0, 2.0, 0.25).level(), 2.0 / 0.75, 1e-15);
}

// Bad input is an InputError naming the parameter.
TEST(InputShaping, BadInput) {
  EXPECT_NE(test::input_error_of([] { RigidCommand(RigidCommandKind::BangBang, 1.0, 0.0, 1.0); }).find("displacement"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { RigidCommand(RigidCommandKind::BangBang, 1.0, 1.0, 0.0); }).find("duration"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { RigidCommand(RigidCommandKind::Trapezoid, 1.0, 1.0, -2.0); }).find("duration"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { ei_shaper({10.0, 0.0}, 1.5); }).find("tolerance"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { ei_shaper({10.0, 0.0}, 0.0); }).find("tolerance"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { zv_shaper({10.0, 1.0}); }).find("damping ratio"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { zvd_shaper({0.0, 0.0}); }).find("frequency"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { multi_mode_shaper(ShaperKind::ZV, {}); }).find("trajectory.modes"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { ei_shaper({10.0, 0.3}, 0.3); }).find("trajectory.tolerance"), std::string::npos);  // no EI there
  EXPECT_NE(test::input_error_of([] { RigidCommand(RigidCommandKind::Trapezoid, 1.0, 1.0, 1.0, 0.6); }).find("ramp"), std::string::npos);
}
