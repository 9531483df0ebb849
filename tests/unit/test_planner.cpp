// The trajectory section end to end: plan, simulate on the full model, noise and the clamped-angle PD.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/paths.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/planner.hpp"

using namespace flexlink;

namespace {
Scenario deluca_panzer_plan() {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/deluca_panzer_2008.yaml");
  s.sensors.clear();
  s.simulate.rtol = 1e-11;
  s.simulate.atol = 1e-13;
  s.simulate.duration = 4.0;
  s.simulate.integrator = Integrator::CvodeAdams;
  return s;
}
// max |w(ℓ)| over t in [a, b] from a simulation table
double tip_deflection(const CsvTable& t, double a, double b) {
  const auto &time = t.column("t"), &th = t.column("theta1"), &x = t.column("tip_x"), &y = t.column("tip_y");
  double m = 0.0;
  for (std::size_t k = 0; k < time.size(); ++k)
    if (time[k] >= a && time[k] <= b) m = std::max(m, std::abs(-x[k] * std::sin(th[k]) + y[k] * std::cos(th[k])));
  return m;
}
}  // namespace

// The shipped De Luca-Panzer scenario plans π/2 in 2 s at level 1.2 N m (1e-3); simulated open loop on
// its 3-mode model the tip deflection after T is below 1e-8 of its peak during the motion.
TEST(Planner, DeLucaPanzerScenarioHasNoResidualVibration) {
  const Scenario s = deluca_panzer_plan();
  const FlatOutputPlan plan = plan_trajectory(s);
  EXPECT_NEAR(bang_bang_level(plan), 1.2, 1e-3);
  const SimulationResult r = simulate(s);
  const double peak = tip_deflection(r.table, 0.0, 2.0), after = tip_deflection(r.table, 2.0, 4.0);
  EXPECT_GT(peak, 0.05);  // about 66 mm, 9 % of the length
  EXPECT_LT(after, 1e-8 * peak);
  EXPECT_NEAR(r.table.column("theta1").back(), M_PI / 2, 1e-8);
}

// The same plan on the large-motion model (report_plan: the scenario's 3 modes with geometric stiffening, which is
// within 0.22 % of a geometrically exact beam at this size, README "Large motions") leaves the vibration a real arm
// shows: 1.29 mm after T, 1.9 % of the 66.7 mm peak — issue #15's figure for the exact beam is 1.3 mm, 1.9 % of
// 68.6 mm —, where the linear model it was planned on leaves 1.6e-7.
TEST(Planner, LinearPlanRingsOnTheLargeMotionModel) {
  const Scenario s = load_scenario(test::source_dir() + "/data/scenarios/deluca_panzer_2008.yaml");
  const PlanReport r = report_plan(plan_trajectory(s), s);
  EXPECT_LT(r.residual / r.peak_deflection, 1e-6);
  EXPECT_NEAR(r.large_motion_residual, 1.3e-3, 0.1e-3);
  EXPECT_GT(r.large_motion_residual / r.large_motion_peak, 1e-2);
  EXPECT_NE(r.summary.find("On the large-motion model"), std::string::npos) << r.summary;
  RecordProperty("large_motion_residual_over_peak", std::to_string(r.large_motion_residual / r.large_motion_peak));
}

// Seed 003 sect. 5: with 2 % torque noise (seeded, held over 1 ms) the residual vibration is small but
// non-zero; the clamped-angle PD τ = k_P(θ_f − θ_c) − k_D θ̇_c (tracking the plan) removes it: after 3 s
// more the residual is below 5 % of the open-loop one.
TEST(Planner, NoiseLeavesResidualAndClampedAnglePdRemovesIt) {
  Scenario s = deluca_panzer_plan();
  s.arm.links[0].modes.damping_ratio.assign(3, 0.0);
  s.simulate.duration = 6.0;
  s.simulate.rtol = 1e-9;
  s.simulate.atol = 1e-11;
  auto plan = std::make_shared<const FlatOutputPlan>(plan_trajectory(s));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto noise = std::make_shared<std::vector<double>>(2001);
  for (double& v : *noise) v = 0.02 * 1.2 * unit(rng);
  auto run = [&](bool pd) {
    Scenario c = s;
    c.trajectory = TrajectorySpec{};
    if (pd) {
      c.controller.kind = ControllerKind::JointPd;
      c.controller.kp = {2.0};
      c.controller.kd = {0.5};
    }
    apply_plan(plan, c);
    auto clean = c.input.function;
    c.input.function = [clean, noise](double t, Eigen::Ref<Eigen::VectorXd> u) {
      clean(t, u);
      if (t < 2.0) u(0) += (*noise)[static_cast<std::size_t>(t * 1000.0)];
    };
    for (int k = 1; k < 2000; ++k) c.input.function_breakpoints.push_back(k / 1000.0);
    return simulate(c);
  };
  const SimulationResult open = run(false), closed = run(true);
  const double peak = tip_deflection(open.table, 0.0, 2.0);
  const double residual_open = tip_deflection(open.table, 5.0, 6.0);
  const double residual_pd = tip_deflection(closed.table, 5.0, 6.0);
  EXPECT_GT(residual_open, 1e-5 * peak);   // non-zero
  EXPECT_LT(residual_open, 0.05 * peak);   // but small
  EXPECT_LT(residual_pd, 0.05 * residual_open);
}

// The damped extension through the scenario: ζ = (0.02, 0.03, 0.05) on the unconstrained modes and viscous joint
// friction b = 0.02 N m s/rad are planned for (planning_model takes them from the scenario); simulated open
// loop by CVODE on that model the residual tip deflection is below 1e-7 of the peak, while the plan that ignores
// them leaves more than 1e-3 of the peak — and lands short of π/2 by the friction's work.
TEST(Planner, DampingAndFrictionArePlannedFor) {
  Scenario s = deluca_panzer_plan();
  s.arm.links[0].modes.damping_ratio = {0.02, 0.03, 0.05};
  s.arm.joints[0].friction.viscous = 0.02;
  const FlatOutputModel m = planning_model(s);
  ASSERT_TRUE(m.damped());
  ASSERT_EQ(m.viscous, 0.02);
  FlatOutputModel undamped = m;
  undamped.zeta.clear();
  undamped.viscous = 0.0;
  const SmoothBangBangFractions f{s.trajectory.start_fraction, s.trajectory.mid_fraction};
  auto run = [&](const FlatOutputModel& model) {
    Scenario c = s;
    c.trajectory = TrajectorySpec{};
    apply_plan(std::make_shared<const FlatOutputPlan>(smooth_bang_bang_for_duration(model, M_PI / 2, 2.0, f)), c);
    return simulate(c);
  };
  const SimulationResult planned = run(m), naive = run(undamped);
  const double peak = tip_deflection(planned.table, 0.0, 2.0);
  EXPECT_LT(tip_deflection(planned.table, 2.0, 4.0), 1e-7 * peak);
  EXPECT_NEAR(planned.table.column("theta1").back(), M_PI / 2, 1e-8);
  EXPECT_GT(tip_deflection(naive.table, 2.0, 4.0), 1e-3 * peak);
  EXPECT_LT(naive.table.column("theta1").back(), M_PI / 2 - 0.01);
}

// wiener_feedforward through the scenario (data/scenarios/feliu_wiener_1992.yaml): the plan's hub angle is Feliu's
// motor reference Ĝ_n P_p built independently here (1e-14 rad), its rate the derivative of it (central
// differences, 1e-6 of the peak rate) and it ends at Δθ (1e-9). Tracked by the scenario's stiff joint PD on the
// full model, the tip follows the realisable reference θ_nr within 1 mrad (measured 0.83) but not the profile
// itself (> 5 mrad: the non-minimum-phase price, 10.1 measured); a soft PD (kp 50, kd 1) follows θ_nr only to > 5 mrad.
TEST(Planner, WienerFeedforwardScenarioTracksTheRealisableReference) {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/feliu_wiener_1992.yaml");
  const WienerMotorPlan plan = wiener_feedforward_plan(s);
  const OneLinkPlant plant(s.arm);
  const WienerFeedforward ff(wiener_design(motor_angle_transfer(plant, 0.3048)),
                             quasi_parabolic_profile(0.2, 7.875, 8648.646));
  double peak_rate = 0.0;
  for (int k = 0; k <= 400; ++k) peak_rate = std::max(peak_rate, std::abs(plan.hub_rate(plan.duration() * k / 400.0)));
  const std::vector<double> breaks = plan.breakpoints();
  for (std::size_t j = 0; j + 1 < breaks.size(); ++j) {
    const double t = 0.5 * (breaks[j] + breaks[j + 1]), h = 1e-6;
    EXPECT_NEAR(plan.hub_angle(t), ff.motor_reference(t), 1e-14) << "t = " << t;
    EXPECT_NEAR(plan.hub_rate(t), (plan.hub_angle(t + h) - plan.hub_angle(t - h)) / (2 * h), 1e-6 * peak_rate) << "t = " << t;
  }
  EXPECT_NEAR(plan.hub_angle(plan.duration()), 0.2, 1e-9);
  EXPECT_NEAR(plan.tip_reference(plan.duration()), 0.2, 1e-9);
  const PlanReport stiff = report_plan(plan, s);
  EXPECT_LT(stiff.tip_error, 1e-3);
  s.controller.kp = {50.0};
  s.controller.kd = {1.0};
  EXPECT_GT(report_plan(wiener_feedforward_plan(s), s).tip_error, 5e-3);
  // no joint PD: refused
  s.controller = ControllerSpec{};
  EXPECT_THROW(wiener_feedforward_plan(s), InputError);
}
