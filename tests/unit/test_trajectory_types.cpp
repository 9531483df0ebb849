// The scenario's input_shaped and frequency_inversion trajectory types: loading, planning, simulation.
#include <gtest/gtest.h>

#include <cmath>

#include "flexlink/error.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/planner.hpp"

using namespace flexlink;

namespace {

std::string arm_yaml(const std::string& trajectory) {
  return R"(
name: shaped
links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 3, damping_ratio: 0.0}}
payload: {mass: 0.117}
simulate: {duration: 4.0, integrator: cvode_adams, rtol: 1.0e-11, atol: 1.0e-13, output_rate: 1000}
trajectory: )" + trajectory + "\n";
}

std::string load_error(const std::string& trajectory) {
  try {
    parse_scenario(arm_yaml(trajectory), "t.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// max |w(ℓ)| over [a, b] from a simulation table (deflection normal to the rigid line)
double tip_deflection(const CsvTable& t, double a, double b) {
  const auto &time = t.column("t"), &th = t.column("theta1"), &x = t.column("tip_x"), &y = t.column("tip_y");
  double m = 0.0;
  for (std::size_t k = 0; k < time.size(); ++k)
    if (time[k] >= a && time[k] <= b) m = std::max(m, std::abs(-x[k] * std::sin(th[k]) + y[k] * std::cos(th[k])));
  return m;
}

}  // namespace

// The section's keys reach TrajectorySpec; the defaults are zvd's neighbours: bang_bang, V = 5 %, all modes.
TEST(TrajectoryTypes, InputShapedLoads) {
  const Scenario s = parse_scenario(arm_yaml(
      "{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: ei, command: trapezoid, modes: 2, tolerance: 0.1}"));
  EXPECT_EQ(s.trajectory.kind, TrajectoryKind::InputShaped);
  EXPECT_EQ(s.trajectory.shaper, ShaperKind::EI);
  EXPECT_EQ(s.trajectory.command, RigidCommandKind::Trapezoid);
  EXPECT_EQ(s.trajectory.modes, 2);
  EXPECT_DOUBLE_EQ(s.trajectory.tolerance, 0.1);
  const Scenario d = parse_scenario(arm_yaml("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: zv}"));
  EXPECT_EQ(d.trajectory.command, RigidCommandKind::BangBang);
  EXPECT_EQ(d.trajectory.modes, 0);
  const InputShapedPlan p = input_shaped_plan(d);
  EXPECT_EQ(p.shaper().impulses().size(), 8u);  // ZV on all three modes
}

// Simulated through flexsim's path on the full 3-mode model: π/2 in T = 2 s (bang-bang) shaped by ZVD on all
// three modes leaves a residual tip deflection below 1e-8 of the peak during the motion, and θ ends at π/2
// (1e-8); a ZV on mode 1 only leaves modes 2 and 3 ringing (residual > 1e-4 of the peak).
TEST(TrajectoryTypes, InputShapedScenarioLeavesNoResidualVibration) {
  const Scenario s = parse_scenario(arm_yaml("{type: input_shaped, displacement: 1.5707963267948966, duration: 2.0, shaper: zvd}"));
  const InputShapedPlan plan = input_shaped_plan(s);
  const double T = plan.duration();
  EXPECT_NEAR(T, 2.0 + 2 * M_PI * (1 / 25.461714821197141 + 1 / 77.559892223547507 + 1 / 143.71337771265931), 1e-9);
  const SimulationResult r = simulate(s);
  const double peak = tip_deflection(r.table, 0.0, T), after = tip_deflection(r.table, T + 1e-3, 4.0);
  EXPECT_GT(peak, 0.01);
  EXPECT_LT(after, 1e-8 * peak);
  EXPECT_NEAR(r.table.column("theta1").back(), M_PI / 2, 1e-8);
  const Scenario one = parse_scenario(arm_yaml("{type: input_shaped, displacement: 1.5707963267948966, duration: 2.0, shaper: zv, modes: 1}"));
  const double T1 = input_shaped_plan(one).duration();
  const SimulationResult r1 = simulate(one);
  EXPECT_GT(tip_deflection(r1.table, T1 + 1e-3, 4.0), 1e-4 * tip_deflection(r1.table, 0.0, T1));
}

// plan_torque covers every type; plan_trajectory stays the flat-output planner; a FlatOutputPlan is a
// TorquePlan whose breakpoints are its piece starts and T.
TEST(TrajectoryTypes, PlanTorqueDispatches) {
  const Scenario shaped = parse_scenario(arm_yaml("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: zvd}"));
  EXPECT_NE(dynamic_cast<const InputShapedPlan*>(plan_torque(shaped).get()), nullptr);
  EXPECT_THROW(plan_trajectory(shaped), InputError);
  const Scenario fi = parse_scenario(arm_yaml("{type: frequency_inversion, displacement: 1.0, duration: 1.5}"));
  const auto p = plan_torque(fi);
  EXPECT_NE(dynamic_cast<const FrequencyInversionPlan*>(p.get()), nullptr);
  EXPECT_TRUE(p->has_initial_state());
  const Scenario flat = parse_scenario(arm_yaml("{type: smooth_bang_bang, displacement: 1.0, duration: 2.0}"));
  const auto f = plan_torque(flat);
  const auto* fp = dynamic_cast<const FlatOutputPlan*>(f.get());
  ASSERT_NE(fp, nullptr);
  ASSERT_EQ(f->breakpoints().size(), 6u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(f->breakpoints()[k], fp->pieces()[k].t0);
  EXPECT_EQ(f->breakpoints()[5], 2.0);
  EXPECT_NEAR(f->hub_angle(2.0), 1.0, 1e-12);
  EXPECT_EQ(f->hub_rate(2.5), 0.0);
}

// Strict keys and bad input name the parameter.
TEST(TrajectoryTypes, BadInputNamesTheKey) {
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: zvdd}").find("trajectory.shaper:"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: 1.5}").find("shaper"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 0.0, duration: 1.5, shaper: zv}").find("trajectory.displacement:"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: -1.5, shaper: zv}").find("trajectory.duration:"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: 0, shaper: zv}").find("trajectory.duration:"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: zv, modes: 4}").find("trajectory.modes:"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: ei, tolerance: 1.5}").find("trajectory.tolerance:"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: zv, tolerance: 0.1}").find("trajectory.tolerance:"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: zv, command: ramp}").find("trajectory.command:"), std::string::npos);
  EXPECT_NE(load_error("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: zv, tau_max: 1}").find("trajectory.tau_max:"), std::string::npos);
  EXPECT_NE(load_error("{type: polynomial, displacement: 1.0, duration: 1.5, shaper: zv}").find("trajectory.shaper:"), std::string::npos);
  EXPECT_NE(load_error("{type: frequency_inversion, displacement: 1.0, duration: 1.5, modes: 2}").find("trajectory.modes:"), std::string::npos);
  EXPECT_NE(load_error("{type: frequency_inversion, displacement: 1.0}").find("duration"), std::string::npos);
  EXPECT_NE(load_error("{type: wiener_feedforward, displacement: 1.0, duration: 1.0}").find("trajectory.duration:"), std::string::npos);
  EXPECT_NE(load_error("{type: wiener_feedforward, displacement: 1.0, snap: 100.0}").find("trajectory.acceleration"), std::string::npos);
  EXPECT_NE(load_error("{type: wiener_feedforward, displacement: 1.0, acceleration: 1.0, snap: 100.0}").find("joint_pd"), std::string::npos);
  // more modes than the link has, set in code past the loader
  Scenario s = parse_scenario(arm_yaml("{type: input_shaped, displacement: 1.0, duration: 1.5, shaper: zv}"));
  s.trajectory.modes = 5;
  try {
    input_shaped_plan(s);
    FAIL() << "accepted 5 modes";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory.modes"), std::string::npos);
  }
}
