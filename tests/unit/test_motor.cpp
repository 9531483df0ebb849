// DC motors on the joints (model/motor.hpp): voltage and current drives against their torque-driven equivalents, the
// back-EMF damping on a free hub, the drive's limits and the scenario's errors.
#include <gtest/gtest.h>

#include <cmath>

#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/ident/effects.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/sim/simulate.hpp"
#include "support/arms.hpp"
#include "support/errors.hpp"

namespace flexlink {
namespace {

MotorSpec test_motor(MotorCommand command) {
  MotorSpec m;
  m.torque_constant = 0.05;  // N m/A
  m.back_emf = 0.05;         // V s/rad
  m.resistance = 2.0;        // ohm
  m.gear_ratio = 10.0;
  m.efficiency = 0.9;
  m.rotor_inertia = 2e-6;    // kg m²
  m.command = command;
  return m;
}

SimulationSetup step(double amplitude, double duration = 1.0) {
  SimulationSetup s;
  s.input.kind = InputKind::Step;
  s.input.amplitude = {amplitude};
  s.options.duration = duration;
  s.options.output_rate = 200.0;
  s.options.rtol = 1e-12;
  s.options.atol = 1e-14;
  s.options.method = SimulationMethod::Cvode;
  return s;
}

// max over the rows and coordinates of |a − b| relative to each column's range
// A hub of inertia `hub` carrying a nearly massless link (a 1e-7 kg point mass on a massless beam, its mode at
// 3e4 rad/s), driven by the voltage test motor: a free hub for the closed forms.
ArmSpec free_hub_arm(double hub) {
  ArmSpec arm;
  LinkSpec l;
  l.length = 0.3;
  l.linear_density = 0.0;
  l.flexural_rigidity = 1.0;
  l.hub.inertia = hub;
  l.modes.basis = BasisKind::Lumped;
  l.modes.count = 1;
  l.point_masses = {{0.3, 1e-7}};
  arm.links.push_back(l);
  arm.joints.resize(1);
  arm.joints[0].motor = test_motor(MotorCommand::Voltage);
  return arm;
}

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double worst = 0.0;
  for (Eigen::Index c = 0; c < a.cols(); ++c) {
    const double range = std::max(1e-300, a.col(c).maxCoeff() - a.col(c).minCoeff());
    worst = std::max(worst, (a.col(c) - b.col(c)).cwiseAbs().maxCoeff() / range);
  }
  return worst;
}

}  // namespace

// A voltage drive without inductance is the torque η N K_t v/R with the viscous damping η N² K_t K_e/R on the joint and
// the rotor's N² J_r on the hub: the De Luca-Panzer arm (2 % modal damping) under a 3 V step equals the torque-driven arm
// so built to 1e-9 of each coordinate's range (both by CVODE at rtol 1e-12).
TEST(Motor, VoltageDriveEqualsItsTorqueDrivenEquivalent) {
  ArmSpec volt = test::deluca_panzer(3, BasisKind::Unconstrained, 0.02);
  volt.joints[0].motor = test_motor(MotorCommand::Voltage);
  const MotorSpec& m = volt.joints[0].motor;
  ArmSpec torque = test::deluca_panzer(3, BasisKind::Unconstrained, 0.02);
  torque.links[0].hub.inertia += m.gear_ratio * m.gear_ratio * m.rotor_inertia;
  torque.joints[0].friction.viscous += m.efficiency * m.gear_ratio * m.gear_ratio * m.torque_constant * m.back_emf / m.resistance;
  EXPECT_NEAR(m.back_emf_damping(), 0.1125, 1e-15);
  const SimulationResult a = simulate(OneLinkPlant(volt), step(3.0));
  const SimulationResult b = simulate(OneLinkPlant(torque), step(m.joint_torque_per_ampere() * 3.0 / m.resistance));
  EXPECT_LT(relative_difference(a.q(), b.q()), 1e-9);
  EXPECT_LT(relative_difference(a.qd(), b.qd()), 1e-9);
  EXPECT_GT(a.q()(a.q().rows() - 1, 0), 0.1) << "the arm moved";
}

// A current drive with a loop lag T_i is the torque η N K_t i_c through an actuator lag T_i: equal to 1e-9.
TEST(Motor, CurrentDriveWithLagEqualsTheTorqueLag) {
  ArmSpec cur = test::deluca_panzer(3, BasisKind::Unconstrained, 0.02);
  cur.joints[0].motor = test_motor(MotorCommand::Current);
  cur.joints[0].motor.current_lag = 0.004;
  const MotorSpec& m = cur.joints[0].motor;
  ArmSpec torque = test::deluca_panzer(3, BasisKind::Unconstrained, 0.02);
  torque.links[0].hub.inertia += m.gear_ratio * m.gear_ratio * m.rotor_inertia;
  torque.joints[0].actuator.lag = 0.004;
  const SimulationResult a = simulate(OneLinkPlant(cur), step(0.5));
  const SimulationResult b = simulate(OneLinkPlant(torque), step(m.joint_torque_per_ampere() * 0.5));
  EXPECT_LT(relative_difference(a.q(), b.q()), 1e-9);
}

// The back-EMF damping b = η N² K_t K_e/R on a free hub: a hub with a nearly massless link (a 1e-7 kg point mass on
// a massless beam: its mode is at 3e4 rad/s, the coupling (b/J)²/ω² ≈ 1e-9) spun at 1 rad/s with 0 V decays as e^{−b t/J},
// J = J_hub + N² J_r + m ℓ². The decay rate from the hub rate at 0.1 s and 0.6 s equals b/J to 1e-9.
TEST(Motor, BackEmfDampsAFreeHubAtItsClosedFormRate) {
  ArmSpec arm = free_hub_arm(0.1);
  const MotorSpec& m = arm.joints[0].motor;
  const double J = 0.1 + m.gear_ratio * m.gear_ratio * m.rotor_inertia + 1e-7 * 0.3 * 0.3;
  SimulationSetup s = step(0.0, 0.6);
  s.initial.theta_dot = {1.0};
  s.options.output_rate = 10.0;
  const SimulationResult r = simulate(OneLinkPlant(arm), s);
  const Eigen::MatrixXd qd = r.qd();
  const double rate = std::log(qd(1, 0) / qd(6, 0)) / 0.5;
  RecordProperty("decay_rate_1_per_s", std::to_string(rate));
  EXPECT_NEAR(rate, m.back_emf_damping() / J, 1e-9 * m.back_emf_damping() / J);
}

// The amplifier's dead band on a voltage drive (actuator.dead_zone w = 0.3 V): a free hub under a 1 V step runs up
// to the speed where the back-EMF balances what passes the band, θ̇ = (1 − w)/(K_e N) (closed form, to 1e-6 after
// 60 time constants), and a 0.25 V step, inside the band, never moves it (exactly 0).
TEST(Motor, AVoltageDeadBandPassesOnlyWhatExceedsIt) {
  ArmSpec arm = free_hub_arm(0.01);
  arm.joints[0].actuator.dead_zone = 0.3;
  const MotorSpec& m = arm.joints[0].motor;
  const double J = 0.01 + m.gear_ratio * m.gear_ratio * m.rotor_inertia + 1e-7 * 0.3 * 0.3;
  const double duration = 60.0 * J / m.back_emf_damping();
  const SimulationResult run = simulate(OneLinkPlant(arm), step(1.0, duration));
  EXPECT_NEAR(run.qd()(run.qd().rows() - 1, 0), 0.7 / (m.back_emf * m.gear_ratio), 1e-6 * 0.7 / (m.back_emf * m.gear_ratio));
  const SimulationResult still = simulate(OneLinkPlant(arm), step(0.25, 1.0));
  EXPECT_EQ(still.qd().col(0).cwiseAbs().maxCoeff(), 0.0);
  // asymmetric (dead_zone: [0.3, 0.1]): a −1 V step runs the hub to −(1 − 0.1)/(K_e N); −0.05 V, inside, never moves it
  arm.joints[0].actuator.dead_zone_negative = 0.1;
  const SimulationResult down = simulate(OneLinkPlant(arm), step(-1.0, duration));
  EXPECT_NEAR(down.qd()(down.qd().rows() - 1, 0), -0.9 / (m.back_emf * m.gear_ratio), 1e-6 * 0.9 / (m.back_emf * m.gear_ratio));
  EXPECT_EQ(simulate(OneLinkPlant(arm), step(-0.05, 1.0)).qd().col(0).cwiseAbs().maxCoeff(), 0.0);
  const SimulationResult up = simulate(OneLinkPlant(arm), step(1.0, duration));
  EXPECT_NEAR(up.qd()(up.qd().rows() - 1, 0), 0.7 / (m.back_emf * m.gear_ratio), 1e-6 * 0.7 / (m.back_emf * m.gear_ratio));
  // the scenario's form, and a wrong one
  const std::string link = "links:\n  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, modes: {basis: unconstrained, count: 2}}\n";
  const Scenario s = parse_scenario(link + "joints:\n  - actuator: {dead_zone: [0.4, 0.35]}\n");
  EXPECT_DOUBLE_EQ(s.arm.joints[0].actuator.dead_zone, 0.4);
  EXPECT_DOUBLE_EQ(s.arm.joints[0].actuator.dead_zone_below(), 0.35);
  const std::string err = test::input_error_of([&] { parse_scenario(link + "joints:\n  - actuator: {dead_zone: [0.4]}\n", "t.yaml"); });
  EXPECT_NE(err.find("expected 2 values (the widths above and below zero)"), std::string::npos) << err;
}

// The diagnosis' actuator_lag on a motor joint is the drive's own lag (an actuator lag is refused there): a current
// drive's loop lag T_i, a voltage drive's L/R; the amplifier's dead band is in the command's unit.
TEST(Motor, TheDiagnosisDriveEffectsOnAMotorJoint) {
  Scenario s;
  s.arm = test::deluca_panzer(2);
  s.arm.joints.resize(1);
  s.arm.joints[0].motor = test_motor(MotorCommand::Voltage);
  const std::vector<Effect> candidates = candidate_effects(s);
  for (const Effect& e : candidates) {
    Scenario v = s;
    if (e.kind == EffectKind::ActuatorLag) {
      e.apply(v, {0.01});
      EXPECT_DOUBLE_EQ(v.arm.joints[0].motor.inductance, 0.01 * 2.0);
      EXPECT_EQ(v.arm.joints[0].actuator.lag, 0.0);
      Scenario c = s;
      c.arm.joints[0].motor.command = MotorCommand::Current;
      e.apply(c, {0.01});
      EXPECT_DOUBLE_EQ(c.arm.joints[0].motor.current_lag, 0.01);
    }
    if (e.kind == EffectKind::DeadZone) {  // in volts
      ASSERT_EQ(e.params.size(), 1u);
      EXPECT_EQ(e.params[0].unit, "V");
      e.apply(v, {0.2});
      EXPECT_DOUBLE_EQ(v.arm.joints[0].actuator.dead_zone, 0.2);
    }
  }
}

// The amplifier's current limit: a 5 A command against a 2 A limit is clipped (the run equals a 2 A command) and
// the summary says so.
TEST(Motor, CurrentLimitClipsAndIsReported) {
  const std::string arm = R"(links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 2, damping_ratio: 0.02}}
joints:
  - motor: {torque_constant: 0.05, gear_ratio: 10, current_limit: 2.0}
simulate: {duration: 0.5, rtol: 1.0e-10, atol: 1.0e-12}
)";
  const Scenario hit = parse_scenario(arm + "input: {type: step, amplitude: [5.0], quantity: current}\n");
  const Scenario at = parse_scenario(arm + "input: {type: step, amplitude: [2.0]}\n");
  const SimulationResult a = simulate(hit), b = simulate(at);
  EXPECT_LT(relative_difference(a.q(), b.q()), 1e-12);
  EXPECT_GT(a.stats.saturated_rows, 0);
  EXPECT_DOUBLE_EQ(a.stats.peak_demand, 5.0);
  const std::string summary = simulation_summary(*make_plant(hit.arm), hit, a, "out.csv");
  EXPECT_NE(summary.find("current limit 2 A HIT"), std::string::npos) << summary;
}

TEST(Motor, ScenarioErrorsSayWhatAndWhere) {
  const std::string links = R"(links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 2}}
)";
  const auto error = [&](const std::string& rest) {
    return test::input_error_of([&] { parse_scenario(links + rest, "t.yaml"); });
  };
  EXPECT_NE(error("input: {type: step, amplitude: [1], quantity: voltage}\n").find("input.quantity: voltage needs a motor with command: voltage on joint 1"),
            std::string::npos);
  EXPECT_NE(error("joints:\n  - motor: {torque_constant: 0.05, command: voltage}\n").find("joints[0].motor: a voltage drive needs the armature resistance"),
            std::string::npos);
  EXPECT_NE(error("joints:\n  - motor: {torque_constant: 0.05, inductance: 1e-3}\n").find("joints[0].motor.inductance: the armature inductance matters for a voltage drive only"),
            std::string::npos);
  EXPECT_NE(error("joints:\n  - motor: {torque_constant: 0.05}\n    actuator: {lag: 0.01}\n").find("a motor and an actuator"),
            std::string::npos);
  EXPECT_NE(error("joints:\n  - motor: {torque_constant: 0.05, efficiency: 1.2}\n").find("joints[0].motor.efficiency: the gearbox efficiency must be in (0, 1]"),
            std::string::npos);
  EXPECT_NE(error("joints:\n  - motor: {gear_ratio: 10}\n").find("joints[0].motor.torque_constant: missing required key"),
            std::string::npos);
  EXPECT_NE(error("joints:\n  - motor: {torque_constant: 0.05}\ninput: {type: step, amplitude: [1], quantity: torque}\n")
                .find("input.quantity: torque needs no motor on joint 1"),
            std::string::npos);
}

}  // namespace flexlink
