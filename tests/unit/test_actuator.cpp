// The drive between command and joint (ActuatorSpec: delay, lag, dead zone, gearbox compliance with
// backlash), the stiction law and sensor calibration, each against an exact equivalent simulation.
#include <gtest/gtest.h>

#include <cmath>

#include "flexlink/error.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/run.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {
Scenario base(double duration = 1.0) {
  Scenario s;
  s.name = "actuator";
  s.arm = test::deluca_panzer(2, BasisKind::Unconstrained, 0.02);
  s.input.kind = InputKind::Pulse;
  s.input.amplitude = {0.1};
  s.input.start = 0.05;
  s.input.duration = 0.1;
  s.sensors = {{"hub", SensorKind::JointAngle, 1, 1, 0.0, 0.0},
               {"strain", SensorKind::Strain, 1, 1, 0.02, 5e-4},
               {"acc", SensorKind::TipAcceleration, 1, 1, 0.0, 0.0}};
  s.simulate.duration = duration;
  s.simulate.rtol = 1e-10;
  s.simulate.atol = 1e-12;
  s.simulate.output_rate = 1000.0;
  // CVODE for all: the comparisons below are between drives, at the same integrator error (without a drive the
  // plant would take the exact discretisation, and its difference to CVODE's rtol 1e-10 is ~1e-7 of the peak)
  s.simulate.method = SimulationMethod::Cvode;
  return s;
}
double peak(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}
}  // namespace

// A pure delay d = 0.013 s (13 output samples) shifts every channel by exactly d: to 1e-8 of its peak.
TEST(Actuator, DelayShiftsTheResponse) {
  const Scenario s0 = base();
  Scenario s1 = s0;
  s1.arm.joints[0].actuator.delay = 0.013;
  const SimulationResult r0 = simulate(s0), r1 = simulate(s1);
  for (const char* ch : {"hub", "strain", "acc"}) {
    const auto &a = r0.table.column(ch), &b = r1.table.column(ch);
    double worst = 0.0;
    for (std::size_t k = 13; k < b.size(); ++k) worst = std::max(worst, std::abs(b[k] - a[k - 13]));
    EXPECT_LT(worst, 1e-8 * peak(a)) << ch;
  }
}

// A first-order lag T_a on a step equals the unlagged arm driven by u (1 − e^{−(t−t0)/T_a}): to 1e-7 of the peak.
TEST(Actuator, LagEqualsFilteredCommand) {
  Scenario s1 = base();
  s1.input.kind = InputKind::Step;
  const double Ta = 0.02, u0 = 0.1, t0 = 0.05;
  s1.arm.joints[0].actuator.lag = Ta;
  Scenario s0 = s1;
  s0.arm.joints[0].actuator.lag = 0.0;
  s0.input.kind = InputKind::Function;
  s0.input.function = [=](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = t < t0 ? 0.0 : u0 * (1.0 - std::exp(-(t - t0) / Ta)); };
  s0.input.function_breakpoints = {t0};
  const SimulationResult r0 = simulate(s0), r1 = simulate(s1);
  for (const char* ch : {"hub", "strain", "acc"}) {
    const auto &a = r0.table.column(ch), &b = r1.table.column(ch);
    double worst = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) worst = std::max(worst, std::abs(b[k] - a[k]));
    EXPECT_LT(worst, 1e-7 * peak(a)) << ch;
  }
}

// A dead zone w on a pulse of amplitude a acts as a pulse of amplitude a − w (exact: 1e-9 of the peak).
TEST(Actuator, DeadZoneRemovesItsWidth) {
  Scenario s1 = base();
  s1.arm.joints[0].actuator.dead_zone = 0.03;
  Scenario s0 = base();
  s0.input.amplitude = {0.07};
  const SimulationResult r0 = simulate(s0), r1 = simulate(s1);
  const auto &a = r0.table.column("hub"), &b = r1.table.column("hub");
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_NEAR(a[k], b[k], 1e-9 * peak(a));
}

// A very stiff gearbox (k = 1e5 N m/rad) with motor inertia J_m behaves like a rigid joint whose hub
// carries J_m as well: hub angle within 1e-3 of the peak. The encoder reads the motor angle. (Clamped
// modes, whose shapes do not depend on the hub inertia, so both models use the same basis.)
TEST(Actuator, StiffGearboxAddsTheMotorInertia) {
  const double Jm = 5e-4;
  Scenario s1 = base();
  s1.arm = test::deluca_panzer(2, BasisKind::Constrained, 0.02);
  s1.arm.joints[0].actuator.joint_stiffness = 1e5;
  s1.arm.joints[0].actuator.motor_inertia = Jm;
  s1.simulate.rtol = 1e-9;
  Scenario s0 = base();
  s0.arm = s1.arm;
  s0.arm.joints[0].actuator = ActuatorSpec{};
  s0.arm.links[0].hub.inertia += Jm;
  const SimulationResult r0 = simulate(s0), r1 = simulate(s1);
  const auto &a = r0.table.column("hub"), &b = r1.table.column("hub");
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  EXPECT_LT(worst, 1e-3 * peak(a));
  EXPECT_GT(worst, 0.0);
}

// A compliant gearbox with a rigid-ish load: the motor-load pair oscillates at √(k (1/J_m + 1/J_L)); with
// backlash the motor turns freely inside the gap: a small command smaller than needed to close the gap never
// moves the hub (angle exactly 0 while |θ_m − θ| < gap/2).
TEST(Actuator, BacklashHoldsTheHubInsideTheGap) {
  Scenario s = base(0.3);
  ActuatorSpec& a = s.arm.joints[0].actuator;
  a.joint_stiffness = 50.0;
  a.motor_inertia = 1e-4;
  a.backlash = 0.02;
  s.input.kind = InputKind::Step;
  s.input.amplitude = {1e-3};  // motor reaches θ_m = ½ u t²/J_m = 0.01 rad at t − t0 = √(0.02 J_m/u) = 0.0447 s
  s.input.start = 0.05;
  const SimulationResult r = simulate(s);
  const auto& t = r.table.column("t");
  const auto& hub = r.table.column("theta1");
  const auto& enc = r.table.column("hub");
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < 0.05 + 0.0447 - 2e-3) {
      EXPECT_NEAR(hub[k], 0.0, 1e-15) << t[k];  // rounding of the Newton iterations only
      EXPECT_NEAR(enc[k], t[k] > 0.05 ? 0.5 * 1e-3 * (t[k] - 0.05) * (t[k] - 0.05) / 1e-4 : 0.0, 1e-8) << t[k];
    }
  }
  EXPECT_GT(hub.back(), 1e-4);  // once the gap closes the hub follows
}

// Stribeck stiction: −(F_c + F_s e^{−(v/v_s)²}) tanh(v/v_c); at v = v_s the excess has fallen to 1/e.
TEST(Actuator, StictionLaw) {
  JointFrictionSpec f;
  f.coulomb = 0.1;
  f.coulomb_velocity = 1e-3;
  f.stiction = 0.05;
  f.stribeck_velocity = 0.05;
  EXPECT_NEAR(nonlinear_friction_torque(f, 0.05), -(0.1 + 0.05 / std::exp(1.0)) * std::tanh(50.0), 1e-15);
  EXPECT_NEAR(nonlinear_friction_torque(f, -1.0), 0.1 + 0.05 * std::exp(-400.0), 1e-12);
  EXPECT_EQ(nonlinear_friction_torque(f, 0.0), 0.0);
  EXPECT_EQ(nonlinear_friction_torque(JointFrictionSpec{}, 1.0), 0.0);
}

// Sensor gain and bias: the reading is gain · value + bias, exactly.
TEST(Actuator, SensorGainAndBias) {
  Scenario s1 = base();
  s1.sensors[0].gain = 1.05;
  s1.sensors[1].bias = 1e-5;
  const SimulationResult r0 = simulate(base()), r1 = simulate(s1);
  const auto &h0 = r0.table.column("hub"), &h1 = r1.table.column("hub");
  const auto &e0 = r0.table.column("strain"), &e1 = r1.table.column("strain");
  for (std::size_t k = 0; k < h0.size(); ++k) {
    ASSERT_DOUBLE_EQ(h1[k], 1.05 * h0[k]);
    ASSERT_DOUBLE_EQ(e1[k], e0[k] + 1e-5);
  }
}

// The scenario keys: joints[].actuator, friction stiction, sensor gain/bias; a compliant joint without a motor
// inertia and backlash without a spring are errors naming the key.
TEST(Actuator, ScenarioKeys) {
  const std::string arm = R"(
links: [{length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3}, modes: {basis: unconstrained, count: 2}}]
sensors: [{name: hub, type: joint_angle, gain: 1.02, bias: 0.001}]
)";
  const Scenario s = parse_scenario(arm + R"(joints: [{friction: {coulomb: 0.01, stiction: 0.005, stribeck_velocity: 0.1},
          actuator: {delay: 0.002, lag: 0.01, dead_zone: 0.001, joint_stiffness: 40, motor_inertia: 1e-4, backlash: 0.001}}]
)");
  const ActuatorSpec& a = s.arm.joints[0].actuator;
  EXPECT_EQ(a.delay, 0.002);
  EXPECT_EQ(a.lag, 0.01);
  EXPECT_EQ(a.dead_zone, 0.001);
  EXPECT_EQ(a.joint_stiffness, 40.0);
  EXPECT_EQ(a.motor_inertia, 1e-4);
  EXPECT_EQ(a.backlash, 0.001);
  EXPECT_EQ(s.arm.joints[0].friction.stiction, 0.005);
  EXPECT_EQ(s.arm.joints[0].friction.stribeck_velocity, 0.1);
  EXPECT_EQ(s.sensors[0].gain, 1.02);
  EXPECT_EQ(s.sensors[0].bias, 0.001);
  auto message = [&](const std::string& joints) {
    try {
      parse_scenario(arm + joints);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("joints: [{actuator: {joint_stiffness: 40}}]\n").find("motor_inertia"), std::string::npos);
  EXPECT_NE(message("joints: [{actuator: {backlash: 0.01}}]\n").find("joints[0].actuator.backlash"), std::string::npos);
  EXPECT_NE(message("joints: [{actuator: {lagg: 0.01}}]\n").find("did you mean 'lag'"), std::string::npos);
}

// A digital PD (controller.derivative: backward_difference) reads the encoder as the joint_angle sensor
// reports it (gain, bias) and differences it: τ_k = K_P(θ_d − y_k) − K_D (y_k − y_{k−1})·rate, y the
// sensor reading, exactly (1e-12), with the first sample's rate 0.
TEST(Actuator, DigitalPdReadsTheCalibratedEncoder) {
  Scenario s = base(0.5);
  s.input.kind = InputKind::None;
  s.sensors[0].gain = 1.1;
  s.sensors[0].bias = 0.002;
  s.controller.kind = ControllerKind::JointPd;
  s.controller.kp = {2.0};
  s.controller.kd = {0.1};
  s.controller.setpoint = {0.3};
  s.controller.rate = 1000.0;
  s.controller.rate_from_encoder = true;
  const SimulationResult r = simulate(s);
  const auto& y = r.table.column("hub");
  const auto& tau = r.table.column("tau1");
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double rate = k == 0 ? 0.0 : (y[k] - y[k - 1]) * 1000.0;
    ASSERT_NEAR(tau[k], 2.0 * (0.3 - y[k]) - 0.1 * rate, 1e-12) << k;
  }
  EXPECT_GT(y.back(), 0.1);  // moving towards the set point
}
