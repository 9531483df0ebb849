// The optimal rest-to-rest planner (issue #5): minimum time, minimum peak and minimum energy on the De
// Luca-Panzer arm (Δθ = π/2, 3 modes) by multiple shooting with Ipopt and NLopt, checked against the smooth
// bang-bang plan of seed 003 and the rigid-body bounds, and simulated on the full model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "support/paths.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/traj/optimal_planner.hpp"
#include "flexlink/io/planner.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {

constexpr double kDisplacement = M_PI / 2;
constexpr double kTauMax = 1.2;  // seed 003's bang-bang level for π/2 in 2 s
constexpr double kDuration = 2.0;

void figure(const std::string& name, double value) {
  std::printf("  [figure] %s = %.10g\n", name.c_str(), value);
  ::testing::Test::RecordProperty(name, std::to_string(value));
}

const OneLinkPlant& plant() {
  static const OneLinkPlant p(test::deluca_panzer(3));
  return p;
}

OptimalOptions options(OptimalObjective objective, int intervals,
                       OptimalSolver solver = OptimalSolver::Ipopt, HessianKind hessian = HessianKind::Exact) {
  OptimalOptions o;
  o.objective = objective;
  o.displacement = kDisplacement;
  o.intervals = intervals;
  o.solver = solver;
  o.hessian = hessian;
  if (objective == OptimalObjective::MinimumTime) o.tau_max = kTauMax;
  else o.duration = kDuration;
  return o;
}

FlatOutputModel planning_model_3() {
  return flat_output_model(BeamModes(test::deluca_panzer_beam(), 3));
}

// ∫τ² of a plan by the composite trapezoid rule on 20000 panels plus its breakpoints' neighbourhoods.
double energy_of(const TorquePlan& plan) {
  const int n = 20000;
  const double T = plan.duration(), h = T / n;
  double e = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double t = plan.torque(k * h);
    e += (k == 0 || k == n ? 0.5 : 1.0) * t * t;
  }
  return e * h;
}

const double J = 1.95e-3 + 2.975 * std::pow(0.7, 3) / 3.0 + 0.117 * 0.49;  // M_θθ of (6.47)


}  // namespace

// Minimum time under |τ| ≤ 1.2 N m (Ipopt, exact Hessian, 100 intervals): the plan is no longer than the smooth
// bang-bang plans at that torque level — seed 003's T = 2 s (T̃_S = 0.27845, T̃_M = 0.2), case (b) with the
// default fractions (1.808 s) and with T̃_S = T̃_M = 0.1 (1.607 s) — and not shorter than the rigid bound
// T_min = 2√(JΔθ/τ_max) = 1.4462 s of (13) (which bounds the flexible arm too: J θ̈ = τ for the centre-of-mass
// angle); the torque keeps |τ| ≤ τ_max (1e-12); the quasi-Newton Hessian finds the same T (1e-7).
TEST(OptimalPlanner, MinimumTimeBetweenRigidBoundAndSmoothBangBang) {
  const OptimalPlan plan = optimal_plan(plant(), options(OptimalObjective::MinimumTime, 100));
  const double T = plan.duration();
  const double T_min = 2.0 * std::sqrt(J * kDisplacement / kTauMax);
  EXPECT_NEAR(plan.model().J, J, 1e-12);
  const FlatOutputModel m = planning_model_3();
  const double T_sbb_default = smooth_bang_bang_for_torque(m, kDisplacement, kTauMax).duration();
  const double T_sbb_short = smooth_bang_bang_for_torque(m, kDisplacement, kTauMax, {0.1, 0.1}).duration();
  EXPECT_LE(T, kDuration);
  EXPECT_LE(T, T_sbb_default);
  EXPECT_LE(T, T_sbb_short);
  EXPECT_GE(T, T_min);
  EXPECT_LE(plan.peak_torque(), kTauMax * (1.0 + 1e-12));
  EXPECT_EQ(plan.info().status, "Solve_Succeeded");
  EXPECT_NEAR(plan.info().warm_start_objective, T_sbb_default, 1e-12);
  figure("minimum_time_s", T);
  figure("T_over_T_min", T / T_min);
  figure("T_over_smooth_bang_bang_2s", T / kDuration);
  figure("T_over_smooth_bang_bang_case_b_0.1", T / T_sbb_short);
  figure("ipopt_iterations", plan.info().iterations);
  const OptimalPlan qn =
      optimal_plan(plant(), options(OptimalObjective::MinimumTime, 100, OptimalSolver::Ipopt, HessianKind::QuasiNewton));
  EXPECT_NEAR(qn.duration() / T, 1.0, 1e-7);
  figure("quasi_newton_relative_difference", qn.duration() / T - 1.0);
}

// The minimum-time plan through the scenario (trajectory: {type: optimal, objective: minimum_time, tau_max: 1.2,
// intervals: 100}), simulated open loop on the scenario's 3-mode model by report_plan: the shooting is exact for
// the piecewise-linear torque, so the discrete end state is at rest to 1e-8 of the state magnitudes and the
// residual tip deflection after T is the integrator's: < 1e-6 of the peak deflection at rtol 1e-10 (and it falls
// with the tolerance: rtol 1e-12 gives less than a tenth of it). The hub ends at Δθ (1e-7 rad).
TEST(OptimalPlanner, ResidualOnTheFullModelIsTheIntegratorsOnly) {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/deluca_panzer_2008.yaml");
  s.trajectory = TrajectorySpec{};
  s.trajectory.kind = TrajectoryKind::Optimal;
  s.trajectory.objective = OptimalObjective::MinimumTime;
  s.trajectory.displacement = {kDisplacement};
  s.trajectory.tau_max = kTauMax;
  s.trajectory.intervals = 100;
  s.sensors.clear();
  double residual[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k) {
    s.simulate.rtol = k == 0 ? 1e-10 : 1e-12;
    s.simulate.atol = k == 0 ? 1e-12 : 1e-14;
    const auto plan = plan_torque(s);
    const auto* optimal = dynamic_cast<const OptimalPlan*>(plan.get());
    ASSERT_NE(optimal, nullptr);
    EXPECT_LT(optimal->info().end_state_error, 1e-8);
    EXPECT_NEAR(plan->hub_angle(plan->duration()), kDisplacement, 1e-9);
    const PlanReport r = report_plan(*plan, s);
    EXPECT_GT(r.peak_deflection, 0.05);  // about 13 cm: the minimum-time plan bends the arm twice as much
    residual[k] = r.residual / r.peak_deflection;
    figure(k == 0 ? "residual_over_peak_rtol_1e-10" : "residual_over_peak_rtol_1e-12", residual[k]);
    figure("peak_tip_deflection_m", r.peak_deflection);
    if (k == 0) {
      EXPECT_NE(r.summary.find("Solve_Succeeded"), std::string::npos) << r.summary;
    }
  }
  EXPECT_LT(residual[0], 1e-6);
  EXPECT_LT(residual[1], 0.1 * residual[0]);
  // the hub angle at the end of a simulation with the plan as feedforward
  s.simulate.rtol = 1e-10;
  s.simulate.atol = 1e-12;
  s.simulate.duration = 2.0;
  const SimulationResult sim = simulate(s);
  EXPECT_NEAR(sim.table.column("theta1").back(), kDisplacement, 1e-7);
}

// Minimum peak torque for T = 2 s (100 intervals): at most the smooth bang-bang level 1.2 N m of seed 003
// (measured 0.631 N m, 53 % of it) and not below the rigid bang-bang level 4JΔθ/T² = 0.6274 N m (the least
// peak that moves the centre-of-mass angle Δθ in T).
TEST(OptimalPlanner, MinimumPeakBelowSmoothBangBangLevel) {
  const OptimalPlan plan = optimal_plan(plant(), options(OptimalObjective::MinimumPeak, 100));
  const double peak = plan.peak_torque(), rigid = 4.0 * J * kDisplacement / (kDuration * kDuration);
  EXPECT_NEAR(plan.duration(), kDuration, 1e-15);
  EXPECT_LE(peak, kTauMax);
  EXPECT_GE(peak, rigid * (1.0 - 1e-12));
  EXPECT_NEAR(plan.info().objective, peak, 1e-15);
  figure("minimum_peak_N_m", peak);
  figure("minimum_peak_over_smooth_bang_bang_level", peak / kTauMax);
  figure("minimum_peak_over_rigid_bang_bang", peak / rigid);
}

// Minimum energy ∫τ² for T = 2 s (100 intervals): below the smooth bang-bang plan's (seed 003's fractions,
// level 1.2 N m) and the minimum-peak plan's, and not below the rigid optimum 12J²Δθ²/T³ (the linear torque that
// moves J by Δθ in T).
TEST(OptimalPlanner, MinimumEnergyBeatsSmoothBangBang) {
  const OptimalPlan plan = optimal_plan(plant(), options(OptimalObjective::MinimumEnergy, 100));
  const FlatOutputPlan sbb = smooth_bang_bang_for_duration(planning_model_3(), kDisplacement, kDuration, {0.27845, 0.2});
  const double e = plan.energy(), e_sbb = energy_of(sbb);
  const double e_peak = optimal_plan(plant(), options(OptimalObjective::MinimumPeak, 100)).energy();
  const double rigid = 12.0 * J * J * kDisplacement * kDisplacement / std::pow(kDuration, 3);
  EXPECT_NEAR(energy_of(plan), e, 1e-6 * e);  // the closed form (h/3)Σ(τ_k² + τ_kτ_{k+1} + τ_{k+1}²)
  EXPECT_LT(e, e_sbb);
  EXPECT_LT(e, e_peak);
  EXPECT_GE(e, rigid);
  figure("minimum_energy_N2m2s", e);
  figure("smooth_bang_bang_energy_N2m2s", e_sbb);
  figure("minimum_energy_over_smooth_bang_bang", e / e_sbb);
  figure("minimum_energy_over_rigid_optimum", e / rigid);
}

// Ipopt and NLopt agree (60 intervals): minimum energy, Ipopt exact vs SLSQP vs MMA within 1e-8 relative;
// minimum peak, Ipopt vs SLSQP within 1e-8; minimum time, Ipopt vs SLSQP (on the root of P(T) = τ_max, the
// least peak for a duration) within 1e-8.
TEST(OptimalPlanner, IpoptAndNloptAgree) {
  const int N = 60;
  const double e_ipopt = optimal_plan(plant(), options(OptimalObjective::MinimumEnergy, N)).info().objective;
  const double e_slsqp =
      optimal_plan(plant(), options(OptimalObjective::MinimumEnergy, N, OptimalSolver::NloptSlsqp)).info().objective;
  const double e_mma =
      optimal_plan(plant(), options(OptimalObjective::MinimumEnergy, N, OptimalSolver::NloptMma)).info().objective;
  EXPECT_NEAR(e_slsqp / e_ipopt, 1.0, 1e-8);
  EXPECT_NEAR(e_mma / e_ipopt, 1.0, 1e-8);
  const double p_ipopt = optimal_plan(plant(), options(OptimalObjective::MinimumPeak, N)).info().objective;
  const double p_slsqp =
      optimal_plan(plant(), options(OptimalObjective::MinimumPeak, N, OptimalSolver::NloptSlsqp)).info().objective;
  EXPECT_NEAR(p_slsqp / p_ipopt, 1.0, 1e-8);
  const double t_ipopt = optimal_plan(plant(), options(OptimalObjective::MinimumTime, N)).info().objective;
  const double t_slsqp =
      optimal_plan(plant(), options(OptimalObjective::MinimumTime, N, OptimalSolver::NloptSlsqp)).info().objective;
  EXPECT_NEAR(t_slsqp / t_ipopt, 1.0, 1e-8);
  figure("energy_slsqp_minus_ipopt_relative", e_slsqp / e_ipopt - 1.0);
  figure("energy_mma_minus_ipopt_relative", e_mma / e_ipopt - 1.0);
  figure("peak_slsqp_minus_ipopt_relative", p_slsqp / p_ipopt - 1.0);
  figure("time_slsqp_minus_ipopt_relative", t_slsqp / t_ipopt - 1.0);
}

// An infeasible problem reports the solver's status: minimum energy in T = 2 s with |τ| ≤ 0.5 N m (the rigid
// body alone needs 0.627 N m) is an InputError naming Ipopt's Infeasible_Problem_Detected and the rigid bound;
// with SLSQP, an InputError saying the end constraints cannot be met, with NLopt's status.
TEST(OptimalPlanner, InfeasibleProblemReportsTheSolverStatus) {
  OptimalOptions o = options(OptimalObjective::MinimumEnergy, 60);
  o.tau_max = 0.5;
  try {
    optimal_plan(plant(), o);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("Ipopt"), std::string::npos) << m;
    EXPECT_NE(m.find("Infeasible_Problem_Detected"), std::string::npos) << m;
    EXPECT_NE(m.find("T >= 2.2404 s"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  o.solver = OptimalSolver::NloptSlsqp;
  try {
    optimal_plan(plant(), o);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("NLOPT_"), std::string::npos) << m;
    EXPECT_NE(m.find("infeasible"), std::string::npos) << m;
  }
}

// Bad input is an InputError naming it: zero displacement, minimum time without τ_max or with a duration, one
// interval, MMA on minimum time, gravity (the linear model would be wrong), Coulomb friction.
TEST(OptimalPlanner, BadInputIsInputError) {
  auto refused = [](const OneLinkPlant& p, const OptimalOptions& o, const std::string& word) {
    try {
      optimal_plan(p, o);
      ADD_FAILURE() << "accepted: " << word;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  OptimalOptions o = options(OptimalObjective::MinimumTime, 20);
  o.displacement = 0.0;
  refused(plant(), o, "displacement");
  o = options(OptimalObjective::MinimumTime, 20);
  o.tau_max = 0.0;
  refused(plant(), o, "tau_max");
  o = options(OptimalObjective::MinimumTime, 20);
  o.duration = 2.0;
  refused(plant(), o, "duration");
  o = options(OptimalObjective::MinimumPeak, 1);
  refused(plant(), o, "intervals");
  refused(plant(), options(OptimalObjective::MinimumTime, 20, OptimalSolver::NloptMma), "nlopt_mma");
  ArmSpec arm = test::deluca_panzer(3);
  arm.gravity = {0.0, -9.81};
  refused(OneLinkPlant(arm), options(OptimalObjective::MinimumEnergy, 20), "gravity");
  arm = test::deluca_panzer(3);
  arm.joints[0].friction.coulomb = 0.01;
  refused(OneLinkPlant(arm), options(OptimalObjective::MinimumEnergy, 20), "Coulomb");
}

// The plan between the nodes: the torque is linear (0 outside [0, T]); the hub angle and every coordinate pass
// through the nodes' exact states (1e-14) and the rate is the derivative of the angle (central differences,
// 1e-6 of the peak rate); a damped, viscous-friction pinned-free link plans too and its hub angle (θ + φ'(0)ᵀδ)
// ends at Δθ.
TEST(OptimalPlanner, PlanInterpolatesTheNodes) {
  const OptimalPlan plan = optimal_plan(plant(), options(OptimalObjective::MinimumEnergy, 40));
  const int N = 40, nq = plant().dofs();
  const double h = plan.duration() / N;
  double peak_rate = 0.0, worst = 0.0;
  for (int k = 0; k <= N; ++k) {
    EXPECT_NEAR(plan.torque(k * h), plan.node_torques()[k], 1e-14);
    for (int i = 0; i < nq; ++i) EXPECT_NEAR(plan.coordinate(k * h, i), plan.node_states()(i, k), 1e-14);
  }
  EXPECT_NEAR(plan.torque(2.5 * h), 0.5 * (plan.node_torques()[2] + plan.node_torques()[3]), 1e-14);
  EXPECT_EQ(plan.torque(-1e-9), 0.0);
  EXPECT_EQ(plan.torque(plan.duration() + 1e-9), 0.0);
  for (int k = 1; k < 400; ++k) {
    const double t = plan.duration() * k / 400.0, d = 1e-6;
    const double fd = (plan.hub_angle(t + d) - plan.hub_angle(t - d)) / (2.0 * d);
    peak_rate = std::max(peak_rate, std::abs(plan.hub_rate(t)));
    worst = std::max(worst, std::abs(fd - plan.hub_rate(t)));
  }
  EXPECT_LT(worst, 1e-6 * peak_rate);

  ArmSpec arm = test::deluca_panzer(3, BasisKind::PinnedFree, 0.02);
  arm.joints[0].friction.viscous = 0.05;
  const OneLinkPlant pinned(arm);
  const OptimalPlan p2 = optimal_plan(pinned, options(OptimalObjective::MinimumTime, 40));
  EXPECT_NEAR(p2.hub_angle(p2.duration()), kDisplacement, 1e-9);
  for (int i = 1; i < pinned.dofs(); ++i) EXPECT_NEAR(p2.coordinate(p2.duration(), i), 0.0, 1e-9);
  figure("pinned_free_damped_minimum_time_s", p2.duration());
}

// The scenario keys: trajectory: {type: optimal, objective, tau_max, duration, intervals, solver, hessian}.
TEST(OptimalPlanner, ScenarioKeys) {
  const std::string arm =
      "name: t\nlinks:\n  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {mass: 0.0, inertia: "
      "1.95e-3},\n     modes: {basis: unconstrained, count: 3}}\npayload: {mass: 0.117, inertia: 0.0}\n";
  Scenario s = parse_scenario(arm + "trajectory: {type: optimal, objective: minimum_time, displacement: [1.5707963], "
                                    "tau_max: 1.2, intervals: 80, solver: ipopt, hessian: quasi_newton}\n");
  EXPECT_EQ(s.trajectory.kind, TrajectoryKind::Optimal);
  EXPECT_EQ(s.trajectory.objective, OptimalObjective::MinimumTime);
  EXPECT_EQ(s.trajectory.tau_max, 1.2);
  EXPECT_EQ(s.trajectory.duration, 0.0);
  EXPECT_EQ(s.trajectory.intervals, 80);
  EXPECT_EQ(s.trajectory.hessian, HessianKind::QuasiNewton);
  s = parse_scenario(arm + "trajectory: {type: optimal, objective: minimum_energy, displacement: 1.0, duration: 2.0, "
                           "tau_max: 0.8, solver: nlopt_mma}\n");
  EXPECT_EQ(s.trajectory.objective, OptimalObjective::MinimumEnergy);
  EXPECT_EQ(s.trajectory.solver, OptimalSolver::NloptMma);
  EXPECT_EQ(s.trajectory.intervals, 200);
  EXPECT_EQ(s.trajectory.duration, 2.0);
  EXPECT_EQ(s.trajectory.tau_max, 0.8);
  s = parse_scenario(arm + "trajectory: {type: optimal, objective: minimum_peak, displacement: 1.0, duration: 2.0, "
                           "solver: nlopt_slsqp, intervals: 30}\n");
  EXPECT_EQ(s.trajectory.objective, OptimalObjective::MinimumPeak);
  EXPECT_THROW(plan_trajectory(s), InputError);  // not a flat-output plan
  const auto plan = plan_torque(s);
  EXPECT_NEAR(plan->duration(), 2.0, 1e-15);
  EXPECT_NEAR(plan->hub_angle(2.0), 1.0, 1e-9);
}
