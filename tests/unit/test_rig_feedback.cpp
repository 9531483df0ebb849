// The rigs' joint-level state feedback (control/rig_feedback.hpp) through the scenario: the SRV02 P loop's command,
// a full-state loop on a current-driven motor with a strain-gauge deflection, a reference from a recording's column.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "flexlink/error.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"
#include "support/errors.hpp"

namespace flexlink {
namespace {

const std::string kArm = R"(links:
  - {length: 0.45, linear_density: 0.133, flexural_rigidity: 1.0, hub: {inertia: 0.002},
     modes: {basis: unconstrained, count: 2, damping_ratio: 0.01}}
payload: {mass: 0.05}
sensors:
  - {name: hub, type: joint_angle}
  - {name: tip_defl, type: deflection, half_thickness: 0.0008, unit: m}
simulate: {duration: 3.0, rtol: 1.0e-9, atol: 1.0e-11, output_rate: 500}
)";

}  // namespace

// The SRV02 P loop, v = K1 (θ_ref − θ) on a voltage-driven motor (the lab's K_m = 0.0107, R_m = 3.29 Ω, K_g = 48.4):
// every command row is exactly −K1(θ − θ_ref) of that row's encoder (1e-12 V), and the arm settles on the set point.
TEST(RigFeedback, SrvProportionalLoopOnAVoltageDrive) {
  const Scenario s = parse_scenario(kArm + R"(joints:
  - motor: {torque_constant: 0.0107, back_emf: 0.0107, resistance: 3.29, gear_ratio: 48.4, command: voltage}
controller: {type: rig_feedback, gains_per_joint: [[6.0, 0.0, 0.0, 0.0]], rate: 500, setpoint: [0.1]}
)");
  const SimulationResult r = simulate(s);
  const Eigen::MatrixXd q = r.q(), u = r.u(), y = r.sensors();
  double worst = 0.0;
  for (Eigen::Index k = 0; k < q.rows(); ++k) worst = std::max(worst, std::abs(u(k, 0) + 6.0 * (y(k, 0) - 0.1)));
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(q(q.rows() - 1, 0), 0.1, 2e-3);
  EXPECT_NE(r.controller.find("rig state feedback"), std::string::npos);
}

// A full-state loop on a current-driven motor with the deflection from the strain gauge and the rates filtered at 40 Hz:
// the reference comes from a recording's column (a step at 0.5 s, the file's own time starting at 10 s), the arm
// follows it within the 3 A limit. The deflection feedback matters: with K_α = 0 the sampled loop limit-cycles (the
// current pinned at its limit on 64 of 151 rows, 0.228 rad at 3 s), with K_α = 20 A/m it settles to 1e-3.
TEST(RigFeedback, FullStateLoopFollowsARecordedReference) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "flexlink_rig_feedback";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "ref.csv");
    f << "t,theta_ref\n";
    for (int k = 0; k <= 1500; ++k) f << 10.0 + k * 0.002 << "," << (k * 0.002 >= 0.5 ? 0.2 : 0.0) << "\n";
  }
  const Scenario s = parse_scenario(kArm + R"(joints:
  - motor: {torque_constant: 0.5, gear_ratio: 1, command: current, current_limit: 3}
controller: {type: rig_feedback, gains_per_joint: [[10.0, 20.0, 1.0, 0.0]], deflection: [tip_defl], rate: 500,
             reference: {file: ref.csv, column: theta_ref}}
)", "inline", dir.string());
  const SimulationResult r = simulate(s);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd q = r.q();
  double before = 0.0;
  for (Eigen::Index k = 0; k < t.size(); ++k)
    if (t(k) < 0.5) before = std::max(before, std::abs(q(k, 0)));
  EXPECT_LT(before, 1e-12) << "the step of the recording comes at its 0.5 s";
  EXPECT_NEAR(q(q.rows() - 1, 0), 0.2, 1e-3);
  EXPECT_EQ(r.stats.saturated_rows, 0);
  std::filesystem::remove_all(dir);
}

TEST(RigFeedback, ScenarioErrorsSayWhatAndWhere) {
  const auto error = [&](const std::string& c) {
    return test::input_error_of([&] { parse_scenario(kArm + "controller: " + c + "\n", "t.yaml"); });
  };
  EXPECT_NE(error("{type: rig_feedback, gains_per_joint: [[1, 0, 0, 0]]}").find("controller.rate: missing required key"), std::string::npos);
  EXPECT_NE(error("{type: rig_feedback, rate: 500, gains_per_joint: [[1, 0, 0]]}").find("controller.gains_per_joint[0]: expected 4 values"),
            std::string::npos);
  EXPECT_NE(error("{type: rig_feedback, rate: 500, gains_per_joint: [[1, 0, 0, 0]], deflection: [gauge]}").find("'gauge' is not a sensor channel"),
            std::string::npos);
  EXPECT_NE(error("{type: rig_feedback, rate: 500, gains_per_joint: [[1, 0, 0, 0]], reference: {file: nope.csv, column: r}}").find("no such file"),
            std::string::npos);
}

}  // namespace flexlink
