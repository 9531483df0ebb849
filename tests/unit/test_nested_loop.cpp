// Feliu, Rattan & Brown's nested loop on the two-mass arm (seed 002 sect. 4, 6.2-6.4): the model's (15)/(33), the LQ
// gains (40), the payload-tunable feedforward (37), the inner loop's motor step and the outer loop's tip move.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "flexlink/control/nested_loop.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/modes/lumped_modes.hpp"
#include "flexlink/sim/simulate.hpp"
#include "flexlink/traj/wiener_feedforward.hpp"
#include "support/feliu.hpp"
#include "support/paths.hpp"
#include "support/errors.hpp"

namespace flexlink {
namespace {

using test::sci;

constexpr double kLbIn = 0.112984829;  // N m per lb in
constexpr double kTorqueConstant = 2.184 * kLbIn;  // K [N m/A], seed 002 sect. 6.2
constexpr double kCurrentLimit = 4.12;             // [A]
constexpr double kCoulomb = 0.132 * kTorqueConstant;  // C_F [N m] (C_F/K = 0.132 A)

ArmSpec arm_with_friction(double m2 = 0.121 * test::kPound) {
  ArmSpec a = test::feliu_arm(m2);
  a.joints[0].friction.viscous = 0.01216 * kLbIn;  // V
  a.joints[0].friction.coulomb = kCoulomb;
  a.joints[0].friction.coulomb_velocity = 0.01;
  return a;
}

std::vector<SensorSpec> camera() {
  SensorSpec motor, mid, tip;
  motor.name = "motor";
  mid.name = "mid";
  mid.kind = tip.kind = SensorKind::PointAngle;
  mid.position = 6 * test::kInch;
  tip.name = "tip";
  tip.position = 12 * test::kInch;
  return {motor, mid, tip};
}

NestedLoopGains gains(std::shared_ptr<const NestedLoopReference> ref) {
  NestedLoopGains g;
  g.reference = std::move(ref);
  g.coulomb = kCoulomb;
  g.masses = {"mid", "tip"};
  return g;
}

SimulationSetup setup(double duration, double theta0 = 0.0) {
  SimulationSetup s;
  s.initial.theta = {theta0};
  s.sensors = camera();
  s.options.duration = duration;
  s.options.output_rate = 1000.0;
  s.options.rtol = 1e-8;
  s.options.atol = 1e-10;
  s.options.torque_limit = {kTorqueConstant * kCurrentLimit};
  return s;
}

// The first time after which |x − target| ≤ band for the rest of the record (−1: never).
double settling_time(const Eigen::VectorXd& t, const Eigen::VectorXd& x, double target, double band) {
  for (Eigen::Index k = t.size() - 1; k >= 0; --k)
    if (std::abs(x(k) - target) > band) return k + 1 < t.size() ? t(k + 1) : -1.0;
  return t(0);
}

}  // namespace

// (15)/(33) and (32) in the seed's lb-in units from the SI model: H = (−6.159, 2.053), h₃ = 4.106, h₄ = −0.1429 (the
// model matches the seed's rounding to 0.1 %), and the design model's frequencies 6.014 and 40.0116 rad/s (sect. 6.2).
TEST(NestedLoop, CouplingTorqueOfTheSeed) {
  const OneLinkPlant plant(arm_with_friction());
  const auto& lumped = dynamic_cast<const LumpedModes&>(plant.basis(0));
  const FeliuMatrices f = lumped.feliu_matrices();
  EXPECT_NEAR(f.H(0) / kLbIn, -6.159, 1e-3 * 6.159);
  EXPECT_NEAR(f.H(1) / kLbIn, 2.053, 1e-3 * 2.053);
  EXPECT_NEAR(f.h_motor / kLbIn, 4.106, 1e-3 * 4.106);
  EXPECT_NEAR(f.h_torque, -0.1429, 1e-3 * 0.1429);
  const Eigen::MatrixXd A = lumped.flexural_rigidity() * f.M.inverse() * f.A;
  Eigen::VectorXd w = (-A.eigenvalues().real()).cwiseSqrt();
  std::sort(w.data(), w.data() + w.size());
  EXPECT_NEAR(w(0), 6.014, 2e-3 * 6.014);
  EXPECT_NEAR(w(1), 40.0116, 2e-3 * 40.0116);
}

// (40): Q = diag(1, 2, 0, 0), r = 1 on the mass angles with the inner loop as transfer 1 gives the seed's
// Λ = (0.4428, 0.5572, 0.0534, 0.1828) to 2e-4 (the SI model differs from the seed's rounded (32) by 0.04 %: Λ₃ comes
// out 0.0533) and its poles −3.79 ± 7.375j, −6.61 ± 40.506j to 0.02.
TEST(NestedLoop, LqGainsAndPolesOfTheSeed) {
  const OneLinkPlant plant(arm_with_friction());
  auto ref = std::make_shared<NestedLoopReference>();
  ref->rate = 1.0 / 0.003;
  ref->motor = ref->motor_rate = Eigen::VectorXd::Zero(1);
  ref->angle = ref->angle_rate = Eigen::MatrixXd::Zero(1, 2);
  NestedLoop law(gains(ref));
  law.reset(plant);
  const Eigen::RowVectorXd L = law.outer_gain();
  const double seed[4] = {0.4428, 0.5572, 0.0534, 0.1828};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(L(i), seed[i], 2e-4) << i;
  for (int i = 0; i < 4; ++i) RecordProperty("lambda_" + std::to_string(i + 1), sci(L(i)));
  const std::complex<double> want[4] = {{-3.79, 7.375}, {-3.79, -7.375}, {-6.61, 40.506}, {-6.61, -40.506}};
  for (const auto& p : want) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < law.outer_poles().size(); ++i) best = std::min(best, std::abs(law.outer_poles()(i) - p));
    EXPECT_LT(best, 0.02) << p;
  }
}

// (37): Ĝ_n (s + b)²/Q(s) = (0.12136 m₂ s⁴ + (176.6032 m₂ + 2.6791) s² + 852.81575)/0.67 in the seed's units, with
// m₂ the tip mass in the seed's units (0.12136 nominal) — linear in m₂, the tip zero b and the 0.67 independent of
// it (Fig. 13: the payload only scales the gains on P_p, P̈_p, P⁗_p). Checked at the nominal and a doubled tip mass,
// 0.2 % (the seed's rounding).
TEST(NestedLoop, PayloadTunableFeedforward37) {
  for (double factor : {1.0, 2.0}) {
    const OneLinkPlant plant(arm_with_friction(factor * 0.121 * test::kPound));
    const WienerDesign d = wiener_design(motor_angle_transfer(plant, 12 * test::kInch));
    ASSERT_EQ(d.unstable_zeros.size(), 1u);
    EXPECT_NEAR(d.unstable_zeros[0].real(), 35.683, 0.05) << "the tip zero does not move with the payload";
    // Ĝ_n = Q D/(κ (s + b)²) with D monic: the seed's numerator is D·(0.12136 m₂)/0.67 scaled
    const double m2 = 0.12136 * factor;
    const double c4 = 0.12136 * m2, c2 = 176.6032 * m2 + 2.6791, c0 = 852.81575;
    // compare D/κ = (s⁴ + d₂ s² + d₀)/κ with (c4 s⁴ + c2 s² + c0)/0.67
    const double kappa = d.feedforward_gain;
    EXPECT_NEAR(1.0 / kappa, c4 / 0.67, 2e-3 * c4 / 0.67) << factor;
    EXPECT_NEAR(d.poles[2] / kappa, c2 / 0.67, 2e-3 * c2 / 0.67) << factor;
    EXPECT_NEAR(d.poles[0] / kappa, c0 / 0.67, 2e-3 * c0 / 0.67) << factor;
  }
}

// Sect. 6.3: motor steps of ±0.4 rad with the tip held (here a tip mass 10⁴ times the seed's: the tip moves < 1e-4 rad)
// settle in about 50 ms with a beam deflection near 0.2 rad, the current limited at 4.12 A; the motor's Coulomb friction
// is in the plant and compensated.
TEST(NestedLoop, MotorStepWithTheTipHeld) {
  const OneLinkPlant plant(arm_with_friction(1e4 * 0.121 * test::kPound));
  const OneLinkPlant model(arm_with_friction());
  for (double step : {0.4, -0.4}) {
    auto ref = std::make_shared<NestedLoopReference>();
    ref->rate = 1.0 / 0.003;
    ref->motor = Eigen::VectorXd::Constant(1, step);
    ref->motor_rate = Eigen::VectorXd::Zero(1);
    ref->angle = ref->angle_rate = Eigen::MatrixXd::Zero(1, 2);
    NestedLoopGains g = gains(ref);
    g.outer_loop = false;
    g.model = std::make_shared<OneLinkPlant>(arm_with_friction());
    NestedLoop law(g);
    const SimulationResult r = simulate(plant, setup(0.3), &law);
    const Eigen::VectorXd t = r.t();
    const Eigen::MatrixXd y = r.sensors();
    const double ts = settling_time(t, y.col(0), step, 0.02 * std::abs(step));
    const double tip_peak = y.col(2).cwiseAbs().maxCoeff();
    // motor − middle mass, the beam's deflection over l₁: its mean after the motor has settled (the middle mass keeps
    // ringing, undamped, about it) and its peak
    double mean = 0.0, peak = 0.0;
    int count = 0;
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      peak = std::max(peak, std::abs(y(k, 0) - y(k, 1)));
      if (t(k) >= 0.1) {
        mean += y(k, 0) - y(k, 1);
        ++count;
      }
    }
    const double deflection = mean / count;
    const std::string tag = step > 0 ? "plus" : "minus";
    RecordProperty(tag + "_settling_s", sci(ts));
    RecordProperty(tag + "_mid_mass_deflection_rad", sci(deflection));
    RecordProperty(tag + "_mid_mass_deflection_peak_rad", sci(peak));
    RecordProperty(tag + "_tip_peak_rad", sci(tip_peak));
    RecordProperty(tag + "_saturated_rows", std::to_string(r.stats.saturated_rows));
    RecordProperty(tag + "_peak_demand_A", sci(r.stats.peak_demand / kTorqueConstant));
    EXPECT_LT(tip_peak, 1e-3);
    EXPECT_GT(ts, 0.0);
    EXPECT_LT(ts, 0.06) << "about 50 ms";
    EXPECT_NEAR(std::abs(deflection), 0.2, 0.06) << "near 0.2 rad (the seed gives one digit)";
    EXPECT_GT(r.stats.saturated_rows, 0) << "the step drives the current into its limit";
  }
}

// What a tip move gives: the first time from which the tip stays within 2 % of the move (4 mrad), the error at 0.4 s,
// the final tip angle, and the simulation's saturation figures.
struct TipMove {
  double settling = -1.0, error_at_04 = 0.0, final_angle = 0.0, peak_demand_A = 0.0;
  long saturated_rows = 0;
};

TipMove tip_move(const NestedLoopGains& g, double rate, bool current_limit, double duration = 1.5,
                 const ArmSpec& arm = arm_with_friction()) {
  const OneLinkPlant plant(arm);
  NestedLoop law(g);
  SimulationSetup s = setup(duration, -0.1);
  if (!current_limit) s.options.torque_limit.clear();
  (void)rate;
  const SimulationResult r = simulate(plant, s, &law);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd y = r.sensors();
  TipMove m;
  m.settling = settling_time(t, y.col(2), 0.1, 0.02 * 0.2);
  for (Eigen::Index k = 0; k < t.size(); ++k)
    if (std::abs(t(k) - 0.4) < 1e-9) m.error_at_04 = y(k, 2) - 0.1;
  m.final_angle = y(y.rows() - 1, 2);
  m.saturated_rows = r.stats.saturated_rows;
  m.peak_demand_A = r.stats.peak_demand / kTorqueConstant;
  return m;
}

std::shared_ptr<const NestedLoopReference> references(double rate, double ei_factor = 1.0, double duration = 3.0) {
  ArmSpec a = arm_with_friction();
  a.links[0].flexural_rigidity *= ei_factor;
  const OneLinkPlant model(a);
  return std::make_shared<const NestedLoopReference>(
      nested_loop_reference(model, quasi_parabolic_profile(0.2, 7.875, 8648.646, -0.1), rate, duration));
}

// Sect. 6.4 with the design's own assumption, an inner loop of transfer 1 (here ω_n = 1000 rad/s sampled at 10 kHz,
// no current limit): the tip from −0.1 to 0.1 rad along the quasi-parabolic profile (A = 7.875 rad/s², C = 8648.646
// rad/s⁴, at the target at 0.38 s) is within 2 % of the move from 0.39 s on — the seed's "within 2 % in 0.4 s"; the
// realisable reference θ_nr (16) itself enters the band at 0.384 s.
TEST(NestedLoop, TipWithinTwoPercentIn04sWithTheInnerLoopAsTransferOne) {
  auto ref = references(1e4, 1.0, 1.0);
  double ref_settling = 0.0;
  for (Eigen::Index k = ref->angle.rows() - 1; k >= 0; --k)
    if (std::abs(ref->angle(k, 1) - 0.1) > 0.004) {
      ref_settling = (k + 1) / ref->rate;
      break;
    }
  NestedLoopGains g = gains(ref);
  g.bandwidth = 1000.0;
  g.damping = 1.0;
  g.outer_every = 1;
  const TipMove m = tip_move(g, 1e4, false, 1.0);
  RecordProperty("reference_settling_s", sci(ref_settling));
  RecordProperty("tip_settling_s", sci(m.settling));
  EXPECT_NEAR(ref_settling, 0.384, 2e-3);
  EXPECT_GT(m.settling, ref_settling - 0.01);
  EXPECT_LE(m.settling, 0.4);
}

// Sect. 6.4 on the seed's rig: the inner loop as sect. 6.3 measured it (ω_n 100 rad/s, ζ 0.8: the 50 ms step above),
// 3 ms inner and 6 ms outer sampling, the current limited at 4.12 A. The motor reference Ĝ_n P_p jumps by 0.30 rad at
// every switch of the profile's fourth derivative ((38) is improper by 4), the loop saturates there (9 A demanded,
// 66 ms of saturation) and leaves the second mode ringing: the tip is within 2 % from 0.76 s on, 4.7 % off at 0.4 s.
// The seed's 0.4 s is not reproduced on this inner loop (it is with transfer 1, above); asserted as measured, ±0.05 s.
TEST(NestedLoop, TipMoveOnTheSeedsInnerLoop) {
  const TipMove m = tip_move(gains(references(1.0 / 0.003)), 1.0 / 0.003, true);
  RecordProperty("tip_settling_s", sci(m.settling));
  RecordProperty("error_at_0.4s_rad", sci(m.error_at_04));
  RecordProperty("saturated_rows", std::to_string(m.saturated_rows));
  RecordProperty("peak_demand_A", sci(m.peak_demand_A));
  EXPECT_NEAR(m.settling, 0.757, 0.05);
  EXPECT_GT(m.saturated_rows, 0);
  EXPECT_NEAR(m.final_angle, 0.1, 1e-3);
}

// Fig. 18: without the feedforward (θ_mr = Λ(x_r − x) alone) a steady-state error remains: Λ₁ + Λ₂ = 1 and a rigid
// rotation is an equilibrium, so the arm stops at θ = r/2 = 0.05 rad for r = 0.1 — never within 2 %; with the
// feedforward the final error is below 1 mrad.
TEST(NestedLoop, WithoutTheFeedforwardASteadyStateErrorRemains) {
  NestedLoopGains g = gains(references(1.0 / 0.003));
  g.feedforward = false;
  const TipMove without = tip_move(g, 1.0 / 0.003, true, 3.0);
  RecordProperty("final_tip_without_feedforward_rad", sci(without.final_angle));
  EXPECT_NEAR(without.final_angle, 0.05, 1e-3);
  EXPECT_LT(without.settling, 0.0) << "never within 2 %";
}

// Sect. 7: "robust to about 5 % error in the natural frequencies". The law's model (Λ, Ĝ_n, the references, H, h₃) has
// EI × 1.05² and × 0.95² (frequencies +5 %, −5 %). Stable and within 2 % in the end either way, but not by 0.4 s: with
// the inner loop as transfer 1 the feedforward built on the wrong frequencies leaves a vibration the feedback's slow
// pair (−3.79 ± 7.4j, 0.26 s) has to damp, and the tip settles at 0.62 s (+5 %) and 0.61 s (−5 %) instead of 0.39 s;
// on the seed's inner loop at 0.83 s and 0.77 s against the nominal model's 0.76 s. Asserted as measured, ±0.05 s.
TEST(NestedLoop, RobustToFivePercentFrequencyErrors) {
  for (double f : {1.05 * 1.05, 0.95 * 0.95}) {
    ArmSpec a = arm_with_friction();
    a.links[0].flexural_rigidity *= f;
    auto model = std::make_shared<const OneLinkPlant>(a);
    NestedLoopGains ideal = gains(references(1e4, f, 1.0));
    ideal.model = model;
    ideal.bandwidth = 1000.0;
    ideal.damping = 1.0;
    ideal.outer_every = 1;
    const TipMove m = tip_move(ideal, 1e4, false, 1.0);
    NestedLoopGains rig = gains(references(1.0 / 0.003, f));
    rig.model = model;
    const TipMove n = tip_move(rig, 1.0 / 0.003, true);
    const std::string tag = f > 1.0 ? "plus5" : "minus5";
    RecordProperty(tag + "_transfer_one_settling_s", sci(m.settling));
    RecordProperty(tag + "_seed_rig_settling_s", sci(n.settling));
    EXPECT_NEAR(m.settling, f > 1.0 ? 0.622 : 0.607, 0.05) << tag;
    EXPECT_NEAR(n.settling, f > 1.0 ? 0.829 : 0.766, 0.05) << tag;
  }
}

// The shipped scenario (flexsim's path: parser, make_controller, point_angle sensors, the drive's torque limit) runs the
// same loop as TipMoveOnTheSeedsInnerLoop: the same settling time to 1 ms and the same saturated rows.
TEST(NestedLoop, ShippedScenarioIsTheSeedsRig) {
  const Scenario sc = load_scenario(test::source_dir() + "/data/scenarios/feliu_nested_loop_1992.yaml");
  const SimulationResult r = simulate(sc);
  const Eigen::MatrixXd y = r.sensors();
  const double ts = settling_time(r.t(), y.col(2), 0.1, 0.004);
  RecordProperty("tip_settling_s", sci(ts));
  EXPECT_NEAR(ts, 0.757, 1e-3);
  EXPECT_EQ(r.stats.saturated_rows, 66);
  EXPECT_NE(r.controller.find("Λ = (0.4428, 0.5572"), std::string::npos) << r.controller;
  // the inner loop alone: motor_step instead of the profile
  const std::string text = R"(links:
  - {length: 0.3048, linear_density: 0.0, flexural_rigidity: 0.020622268, hub: {inertia: 6.2469e-4},
     point_masses: [{position: 0.1524, mass: 0.054884677}, {position: 0.3048, mass: 0.054884677}],
     modes: {basis: lumped, count: 2}}
sensors:
  - {name: motor, type: joint_angle}
  - {name: mid, type: point_angle, position: 0.1524}
  - {name: tip, type: point_angle, position: 0.3048}
)";
  const Scenario step = parse_scenario(text + "controller: {type: nested_loop, masses: [mid, tip], motor_step: 0.1}\n"
                                              "simulate: {duration: 0.2}\n");
  const SimulationResult rs = simulate(step);
  EXPECT_NEAR(rs.q()(rs.q().rows() - 1, 0), 0.1, 2e-3);
  const auto error = [&](const std::string& c) {
    return test::input_error_of([&] { parse_scenario(text + "controller: " + c + "\n", "t.yaml"); });
  };
  EXPECT_NE(error("{type: nested_loop, masses: [mid, tip]}").find("needs a profile"), std::string::npos);
  EXPECT_NE(error("{type: nested_loop, masses: [mid, camera], motor_step: 0.1}").find("controller.masses[1]: 'camera' is not a sensor channel"),
            std::string::npos);
  EXPECT_NE(error("{type: nested_loop, masses: [mid, tip], motor_step: 0.1, q: [1, 2, 0]}").find("controller.q: expected 4 values"),
            std::string::npos);
  EXPECT_NE(error("{type: nested_loop, masses: [mid, tip], motor_step: 0.1, profile: {displacement: 0.2, acceleration: 7.875, snap: 8648.646}}")
                .find("either a profile"),
            std::string::npos);
}

TEST(NestedLoop, BadInputNamesTheLaw) {
  EXPECT_NE(test::input_error_of([] { NestedLoop(NestedLoopGains{}); }).find("controller 'nested_loop': needs its references"), std::string::npos);
  auto ref = references(1.0 / 0.003, 1.0, 0.1);
  NestedLoopGains g = gains(ref);
  g.masses = {"tip"};
  NestedLoop one(g);
  const OneLinkPlant plant(arm_with_friction());
  EXPECT_NE(test::input_error_of([&] { one.reset(plant); }).find("reads 1 mass channels for 2 masses"), std::string::npos);
  g = gains(ref);
  g.q_weight = Eigen::VectorXd::Ones(3);
  NestedLoop q(g);
  EXPECT_NE(test::input_error_of([&] { q.reset(plant); }).find("the LQ weights q need 4 values"), std::string::npos);
  ArmSpec uniform = arm_with_friction();
  uniform.links[0].modes.basis = BasisKind::Unconstrained;
  uniform.links[0].linear_density = 0.1;
  uniform.links[0].point_masses.clear();
  const OneLinkPlant continuous(uniform);
  NestedLoop law(gains(ref));
  EXPECT_NE(test::input_error_of([&] { law.reset(continuous); }).find("needs a lumped-mass model"), std::string::npos);
  EXPECT_NE(test::input_error_of([&] { nested_loop_reference(continuous, quasi_parabolic_profile(0.2, 7.875, 8648.646), 100.0, 1.0); })
                .find("nested loop: the references need a lumped-mass model"),
            std::string::npos);
  // a host refuses the law on a setup without the camera channels
  SimulationSetup s = setup(0.1);
  s.sensors.resize(1);
  EXPECT_NE(test::input_error_of([&] { simulate(plant, s, &law); }).find("controller 'nested_loop'"), std::string::npos);
}

}  // namespace flexlink
