// Non-causal tip inversion (6.135)-(6.142) on the De Luca-Panzer arm.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>

#include "flexlink/dynamics/transfer.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/modes/quadrature.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/traj/frequency_inversion.hpp"
#include "flexlink/io/planner.hpp"
#include "support/arms.hpp"
#include "support/errors.hpp"

using namespace flexlink;
using cd = std::complex<double>;

namespace {

// Simulates the plan open loop from its initial state (or from rest) on the arm's plant; returns max |y − y_d| over the
// window, y = θ + φ(ℓ)ᵀδ/ℓ from the simulated q (the linear tip angle (6.136)).
double tracking_error(const ArmSpec& arm, const std::shared_ptr<const FrequencyInversionPlan>& plan, double* peak = nullptr,
                      bool from_rest = false) {
  Scenario s;
  s.name = "inversion";
  s.arm = arm;
  apply_plan(plan, s);
  if (from_rest) s.initial = InitialSpec{};
  s.simulate.duration = plan->duration();
  s.simulate.output_rate = 500.0;
  s.simulate.rtol = 1e-11;
  s.simulate.atol = 1e-13;
  s.simulate.integrator = Integrator::CvodeAdams;
  const OneLinkPlant plant(arm);
  const SimulationResult r = simulate(plant, s);
  const Eigen::VectorXd c = plant.basis(0).shape(plant.basis(0).length(), 0) / plant.basis(0).length();
  const auto& t = r.table.column("t");
  double err = 0.0, big = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    double y = r.table.column("theta1")[k];
    for (int j = 0; j < c.size(); ++j) y += c(j) * r.table.column("delta1_" + std::to_string(j + 1))[k];
    err = std::max(err, std::abs(y - plan->desired(t[k])));
    big = std::max(big, std::abs(y));
  }
  if (peak) *peak = big;
  return err;
}

}  // namespace

// The eigenvalues of the zero dynamics are the zeros of torque → tip of transfer.hpp (Rosenbrock pencil),
// 1e-8 relative: ±20.2007 and ±75.288 ± 53.219j for three modes; half are unstable (the anti-causal part).
TEST(FrequencyInversion, ZeroDynamicsAreTheTipZeros) {
  const OneLinkPlant plant(test::deluca_panzer(3));
  const FrequencyInversionPlan plan(tip_inversion_model(plant), smooth_rest_to_rest(0.5, 1.0));
  const TransferFunction tf = transfer_function(torque_system(plant, TransferOutput{TransferOutput::Kind::Tip, 0.7}));
  ASSERT_EQ(plan.zeros().size(), tf.zeros.size());
  int unstable = 0;
  for (const cd& z : plan.zeros()) {
    double best = 1e300;
    for (const cd& w : tf.zeros) best = std::min(best, std::abs(z - w));
    EXPECT_LT(best, 1e-8 * std::abs(z)) << z;
    unstable += z.real() > 0.0;
  }
  EXPECT_EQ(unstable, 3);
  // the window: e^{−σ lead} = 1e-12 with σ = 20.2007 (the slowest unstable zero)
  EXPECT_NEAR(plan.lead(), std::log(1e12) / 20.200741794090721, 1e-6);
}

// (6.139) as printed (B = e_1, D and K on δ only): r(ω) = 1/g_11 agrees with inverse_response's
// 1/(s² c (M s² + D s + K)⁻¹ B) (1e-10). The Fourier transform of the planned torque over the window equals
// r(ω) Ÿ_d(ω) (6.141) at ω = 5, 25, 60, 150 rad/s (1e-7 of |U|), by Gauss-Legendre quadrature.
TEST(FrequencyInversion, TorqueIsTheFourierInverse) {
  const OneLinkPlant plant(test::deluca_panzer(3, BasisKind::Unconstrained, 0.02));
  const InversionModel m = tip_inversion_model(plant);
  const FrequencyInversionPlan plan(m, smooth_rest_to_rest(0.5, 1.0));
  const int n = static_cast<int>(m.M.rows()) - 1;
  const Eigen::RowVectorXd ce = m.c.tail(n);
  for (double w : {5.0, 25.0, 60.0, 150.0}) {
    const cd jw(0.0, w);
    Eigen::MatrixXcd Q(n + 1, n + 1);
    Q(0, 0) = m.M(0, 0);
    Q.block(0, 1, 1, n) = (m.M.block(0, 1, 1, n) - m.M(0, 0) * ce).cast<cd>();
    Q.block(1, 0, n, 1) = m.M.block(1, 0, n, 1).cast<cd>();
    Q.block(1, 1, n, n) = (m.M.block(1, 1, n, n) - m.M.block(1, 0, n, 1) * ce).cast<cd>() +
                          m.D.block(1, 1, n, n).cast<cd>() / jw - m.K.block(1, 1, n, n).cast<cd>() / (w * w);
    const cd g11 = Q.inverse()(0, 0);
    const cd r = inverse_response(m, w);
    EXPECT_LT(std::abs(1.0 / g11 - r), 1e-10 * std::abs(r)) << w;
    // Fourier transforms on the window (the motion is [lead, lead + 1])
    cd U = 0.0, Yacc = 0.0;
    const std::vector<double> b = plan.breakpoints();
    for (std::size_t k = 0; k + 1 < b.size(); ++k) {
      const Quadrature q = gauss_legendre_composite(20, 200, b[k], b[k + 1]);
      for (std::size_t j = 0; j < q.x.size(); ++j) {
        const cd e = std::exp(-jw * q.x[j]);
        U += q.w[j] * e * plan.torque(q.x[j]);
        Yacc += q.w[j] * e * plan.desired(q.x[j], 2);
      }
    }
    EXPECT_LT(std::abs(U - r * Yacc), 1e-7 * std::abs(U)) << w;
  }
}

// On the linear model started from the computed initial state at the window start, the simulated tip follows
// y_d to < 1e-6 rad over the whole window (0.5 rad in 1 s, undamped, 3 modes; measured 6e-11); the torque is
// non-zero before the motion starts (pre-actuation over lead = 1.37 s).
TEST(FrequencyInversion, SimulatedTipFollowsDesired) {
  const ArmSpec arm = test::deluca_panzer(3);
  auto plan = std::make_shared<const FrequencyInversionPlan>(tip_inversion_model(OneLinkPlant(arm)), smooth_rest_to_rest(0.5, 1.0));
  double peak = 0.0;
  const double err = tracking_error(arm, plan, &peak);
  EXPECT_LT(err, 1e-6);
  EXPECT_NEAR(peak, 0.5, 1e-6);
  double tau_peak = 0.0;
  for (int k = 0; k <= 1000; ++k) tau_peak = std::max(tau_peak, std::abs(plan->torque(plan->duration() * k / 1000.0)));
  EXPECT_GT(std::abs(plan->torque(plan->lead() - 0.05)), 1e-3 * tau_peak);  // pre-actuation
  EXPECT_LT(std::abs(plan->torque(0.0)), 1e-10 * tau_peak);                 // cut where the tail is 1e-12
  EXPECT_NEAR(plan->hub_angle(plan->duration()), 0.5, 1e-9);                 // ends at rest at Δ
  // at the motion start the arm already moves and is deformed (θ = 0.0113 rad, θ̇ = 0.207 rad/s)
  EXPECT_NEAR(plan->q(plan->lead())(0), 0.011276, 1e-5);
  EXPECT_NEAR(plan->qd(plan->lead())(0), 0.20661, 1e-4);
  // A short window (tails cut at 1e-4: lead 0.456 s) needs its initial state: from it the tip follows to
  // < 1e-6 rad, from rest it does not (5e-6 rad)
  auto short_plan = std::make_shared<const FrequencyInversionPlan>(tip_inversion_model(OneLinkPlant(arm)),
                                                                   smooth_rest_to_rest(0.5, 1.0), 1e-4);
  EXPECT_NEAR(short_plan->lead(), std::log(1e4) / 20.200741794090721, 1e-9);
  EXPECT_GT(short_plan->initial_q().tail(3).norm(), 1e-8);
  EXPECT_LT(tracking_error(arm, short_plan), 1e-6);
  EXPECT_GT(tracking_error(arm, short_plan, nullptr, true), 2e-6);
}

// With modal damping (2 %) and joint viscous friction on a constrained (clamped) basis, and with the
// pinned-free basis whose torque also acts on δ (B = (1, φ'(0))): the same < 1e-6 rad tracking.
TEST(FrequencyInversion, DampedAndOtherBases) {
  ArmSpec a = test::deluca_panzer(3, BasisKind::Constrained, 0.02);
  a.joints[0].friction.viscous = 0.01;
  auto p = std::make_shared<const FrequencyInversionPlan>(tip_inversion_model(OneLinkPlant(a)), smooth_rest_to_rest(-0.4, 0.8));
  EXPECT_LT(tracking_error(a, p), 1e-6);
  const ArmSpec b = test::deluca_panzer(3, BasisKind::PinnedFree, 0.01);
  auto q = std::make_shared<const FrequencyInversionPlan>(tip_inversion_model(OneLinkPlant(b)), smooth_rest_to_rest(0.3, 1.0));
  EXPECT_LT(tracking_error(b, q), 1e-6);
}

// The `frequency_inversion` scenario type end to end: flexsim's path (simulate with the section) tracks y_d.
TEST(FrequencyInversion, ScenarioSection) {
  const std::string yaml = R"(
name: fi
links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 3, damping_ratio: 0.0}}
payload: {mass: 0.117}
trajectory: {type: frequency_inversion, displacement: 0.5, duration: 1.0}
simulate: {duration: 4.0, integrator: cvode_adams, rtol: 1.0e-11, atol: 1.0e-13, output_rate: 200}
)";
  const Scenario s = parse_scenario(yaml);
  EXPECT_EQ(s.trajectory.kind, TrajectoryKind::FrequencyInversion);
  const FrequencyInversionPlan plan = frequency_inversion_plan(s);
  const SimulationResult r = simulate(s);
  const OneLinkPlant plant(s.arm);
  const Eigen::VectorXd c = plant.basis(0).shape(0.7, 0) / 0.7;
  double err = 0.0;
  for (std::size_t k = 0; k < r.table.rows(); ++k) {
    double y = r.table.column("theta1")[k];
    for (int j = 0; j < 3; ++j) y += c(j) * r.table.column("delta1_" + std::to_string(j + 1))[k];
    err = std::max(err, std::abs(y - plan.desired(r.table.column("t")[k])));
  }
  EXPECT_LT(err, 1e-6);
}

// Bad input names the parameter; the collocated hub output has imaginary zeros: no bounded inverse.
TEST(FrequencyInversion, BadInput) {
  EXPECT_NE(test::input_error_of([] { smooth_rest_to_rest(0.0, 1.0); }).find("displacement"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { smooth_rest_to_rest(1.0, 0.0); }).find("duration"), std::string::npos);
  EXPECT_NE(test::input_error_of([] { smooth_rest_to_rest(1.0, -1.0); }).find("duration"), std::string::npos);
  const OneLinkPlant plant(test::deluca_panzer(3));
  InversionModel hub = tip_inversion_model(plant);
  hub.c.tail(3) = plant.basis(0).shape(0.0, 1).transpose();  // θ + φ'(0)ᵀδ: the joint angle
  EXPECT_NE(test::input_error_of([&] { FrequencyInversionPlan(hub, smooth_rest_to_rest(1.0, 1.0)); }).find("imaginary axis"), std::string::npos);
  // a desired output that does not end at rest
  EXPECT_NE(test::input_error_of([] { OutputTrajectory({{0.0, 1.0, Bernstein({1.0})}}); }).find("at rest"), std::string::npos);
}
