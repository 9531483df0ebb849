// flexsim's exact discretisation (sim/simulate.hpp, issue #16 item 1): where the plant between events is linear
// time-invariant under a held torque, x ← Φ(h)x + Γ(h)u replaces CVODE. Checked against CVODE run tight on every
// shipped scenario it applies to, and the reasons it does not apply elsewhere.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "flexlink/sim/drive_chain.hpp"
#include "flexlink/io/run.hpp"
#include "support/paths.hpp"
#include "support/tables.hpp"

namespace flexlink {
namespace {

std::string scenario_path(const std::string& name) { return test::source_dir() + "/data/scenarios/" + name; }

// `s` advanced exactly, against CVODE BDF at rtol 1e-13, atol 1e-18: within 1e-8 of each channel's range (recorded as
// LABEL_worst_relative_difference). Returns the exact run.
SimulationResult expect_exact_as_tight_cvode(const std::string& label, const Scenario& s) {
  const SimulationResult exact = simulate(s);
  EXPECT_TRUE(exact.stats.exact) << label << ": " << exact.stats.exact_blocker;
  Scenario tight = s;
  tight.simulate.method = SimulationMethod::Cvode;
  tight.simulate.rtol = 1e-13;
  tight.simulate.atol = 1e-18;
  const SimulationResult cvode = simulate(tight);
  EXPECT_FALSE(cvode.stats.exact);
  if (exact.table.rows() != cvode.table.rows()) {
    ADD_FAILURE() << label << ": " << exact.table.rows() << " rows against " << cvode.table.rows();
    return exact;
  }
  std::string which;
  const double d = test::worst_channel_difference(exact.table, cvode.table, &which);
  char shown[64];
  std::snprintf(shown, sizeof shown, "%.3g (%s)", d, which.c_str());
  ::testing::Test::RecordProperty(label + "_worst_relative_difference", shown);
  EXPECT_LT(d, 1e-8) << label << ": " << which;
  return exact;
}

TEST(ExactDiscretisation, EqualsCvodeOnEveryShippedLinearScenario) {
  // The first second of each (1000 or 500 rows): exact against CVODE BDF at rtol 1e-13, atol 1e-18 — within 1e-8 of
  // each channel's range. The difference is CVODE's: 1.2e-8, 1.7e-9, 2.1e-10 of the fastest rate's range at rtol 1e-12,
  // 1e-13 (atol 1e-16) and 1e-13 (atol 1e-18) on aluminium_clamped.yaml; at the scenarios' rtol 1e-8 it is
  // ~1e-4 on the fastest mode's rate).
  for (const char* file : {"aluminium_clamped.yaml", "deluca_panzer_state_feedback.yaml", "deluca_panzer_observer.yaml"}) {
    Scenario s = load_scenario(scenario_path(file));
    s.simulate.duration = 1.0;
    const SimulationResult exact = expect_exact_as_tight_cvode(file, s);
    const auto plant = make_plant(s.arm);
    EXPECT_NE(simulation_summary(*plant, s, exact, "").find("Advanced exactly"), std::string::npos);
  }
}

TEST(ExactDiscretisation, SaysWhyItDoesNotApply) {
  // default.yaml has Coulomb friction; vertical_two_link.yaml gravity and two links; method: exact is then an error.
  Scenario d = load_scenario(scenario_path("default.yaml"));
  d.simulate.duration = 0.05;
  const SimulationResult r = simulate(d);
  EXPECT_FALSE(r.stats.exact);
  EXPECT_EQ(r.stats.exact_blocker, "Coulomb friction or stiction is nonlinear");
  const auto plant = make_plant(d.arm);
  EXPECT_NE(simulation_summary(*plant, d, r, "").find("(not exactly: Coulomb friction or stiction is nonlinear)"), std::string::npos);
  d.simulate.method = SimulationMethod::Exact;
  try {
    simulate(d);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "simulate.method: exact does not apply here: Coulomb friction or stiction is nonlinear");
  }
  Scenario v = load_scenario(scenario_path("vertical_two_link.yaml"));
  v.simulate.duration = 0.05;
  EXPECT_EQ(simulate(v).stats.exact_blocker, "the plant is not the one-link linear model");
  Scenario c = load_scenario(scenario_path("aluminium_clamped.yaml"));
  c.simulate.duration = 0.05;
  c.controller.rate = 0.0;
  EXPECT_EQ(simulate(c).stats.exact_blocker, "a continuous controller acts inside the right-hand side");
}

// default.yaml without its Coulomb friction (so the plant is linear), with a drive on its joint.
Scenario with_drive(const ActuatorSpec& actuator, const MotorSpec& motor) {
  Scenario s = load_scenario(scenario_path("default.yaml"));
  s.arm.joints[0].friction.coulomb = 0.0;
  s.arm.joints[0].actuator = actuator;
  s.arm.joints[0].motor = motor;
  s.simulate.duration = 1.0;
  return s;
}
ActuatorSpec lag_and_spring() {
  ActuatorSpec a;
  a.lag = 0.002;             // T_a [s]
  a.joint_stiffness = 20.0;  // k [N m/rad], with J_m: a 100 rad/s motor-against-link mode
  a.motor_inertia = 2e-3;    // (at 2e-4 with a 10 ms lag the PD on the motor's encoder is unstable)
  return a;
}
MotorSpec voltage_motor() {
  MotorSpec m;
  m.torque_constant = 0.05, m.back_emf = 0.05, m.resistance = 2.0, m.inductance = 2e-3, m.gear_ratio = 10.0;
  m.command = MotorCommand::Voltage;  // L/R = 1 ms; the PD's kp 1 V/rad
  return m;
}

TEST(ExactDiscretisation, LinearDrivesAdvanceExactly) {
  // The drive chain (sim/drive_chain.hpp) on the exact path: an actuator lag into a gearbox spring to a motor inertia
  // (encoder on the motor), and a DC motor's voltage drive with its armature inductance and back-EMF, each under
  // default.yaml's 1 kHz PD — against CVODE BDF at rtol 1e-13, atol 1e-18: within 1e-8 of each channel's range over
  // the first second.
  for (const auto& [label, s] : {std::pair<const char*, Scenario>{"lag_and_spring", with_drive(lag_and_spring(), MotorSpec{})},
                                 std::pair<const char*, Scenario>{"voltage_motor", with_drive(ActuatorSpec{}, voltage_motor())}}) {
    const SimulationResult exact = expect_exact_as_tight_cvode(label, s);
    EXPECT_LT(exact.q().col(0).cwiseAbs().maxCoeff(), 1.0) << label << ": the loop must be stable (set point 0.5 rad), else the comparison means nothing";
  }
}

TEST(ExactDiscretisation, TheDrivesLinearModelIsItsRightHandSide) {
  // DriveChain::linear_model reads the drive off its own nonlinear functions; A x + B u must be the simulator's
  // right-hand side (plant forward dynamics under the drive's joint torque, the drive's rates) at a random state and
  // command, to 1e-12 of its size.
  for (const Scenario& s : {with_drive(lag_and_spring(), MotorSpec{}), with_drive(ActuatorSpec{}, voltage_motor())}) {
    const auto plant = make_plant(s.arm);
    const DriveChain drive(*plant);
    ASSERT_EQ(drive.nonlinearity(), "");
    const int nq = plant->dofs(), nx = drive.states();
    const Linearization lin = linearize(*plant, Eigen::VectorXd::Zero(nq));
    Eigen::MatrixXd A, B;
    drive.linear_model(lin.A, lin.B, A, B);
    ASSERT_EQ(A.rows(), nx);
    std::srand(5);
    const Eigen::VectorXd x = Eigen::VectorXd::Random(nx), u = Eigen::VectorXd::Random(1);
    Eigen::VectorXd xd = Eigen::VectorXd::Zero(nx), tau(1), qdd(nq);
    drive.joint_torques(x.data(), u, tau);
    plant->forward_dynamics(x.head(nq), x.segment(nq, nq), tau, qdd);
    xd.head(nq) = x.segment(nq, nq);
    xd.segment(nq, nq) = qdd;
    drive.drive_rates(x.data(), u, xd.data());
    EXPECT_LT((A * x + B * u - xd).norm(), 1e-12 * xd.norm()) << xd.transpose();
  }
}

TEST(ExactDiscretisation, NamesTheDriveThatIsNotLinear) {
  ActuatorSpec backlash = lag_and_spring();
  backlash.backlash = 1e-3;
  EXPECT_EQ(simulate(with_drive(backlash, MotorSpec{})).stats.exact_blocker, "the gearbox backlash is nonlinear");
  ActuatorSpec dead_zone;
  dead_zone.dead_zone = 1e-3;
  EXPECT_EQ(simulate(with_drive(dead_zone, MotorSpec{})).stats.exact_blocker, "the dead zone is nonlinear");
  MotorSpec limited = voltage_motor();
  limited.current_limit = 1.0;
  EXPECT_EQ(simulate(with_drive(ActuatorSpec{}, limited)).stats.exact_blocker, "the motor's current limit is nonlinear");
  MotorSpec volts = voltage_motor();
  volts.voltage_limit = 5.0;  // a limit on the held command keeps the chain linear between samples
  EXPECT_TRUE(simulate(with_drive(ActuatorSpec{}, volts)).stats.exact);
}

}  // namespace
}  // namespace flexlink
