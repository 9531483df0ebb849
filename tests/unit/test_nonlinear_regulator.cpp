// Nonlinear output regulation, seed 000 sect. 6.5.2 (6.143)-(6.149): the exosystem, π of (6.147) by harmonic balance
// checked against the stable inversion of sect. 6.5.1 and the frequency response, and the regulator closing the loop.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "flexlink/control/nonlinear_regulator.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/sim/simulate.hpp"
#include "flexlink/traj/frequency_inversion.hpp"
#include "support/arms.hpp"
#include "support/paths.hpp"
#include "support/errors.hpp"

namespace flexlink {
namespace {

using cd = std::complex<double>;
using test::sci;

// The periodic go-and-return version of a rest-to-rest tip move: the move at `start`, the way back half a period later.
Exosystem go_and_return(const OutputTrajectory& move, double displacement, double start, double period, int harmonics,
                        double* truncation = nullptr) {
  const auto y = [&](double t, Eigen::Ref<Eigen::VectorXd> v) {
    const double tau = t - start + move.start();
    const double back = move.value(tau - 0.5 * period) - move.value(move.start());
    v(0) = move.value(tau) - move.value(move.start()) - back;  // go at `start`, return at start + P/2
  };
  (void)displacement;
  return fourier_fit(y, 1, period, harmonics, 0, truncation);
}

}  // namespace

TEST(Exosystem, DerivativesAndStateMatrixAgree) {
  Eigen::MatrixXd a(3, 2), b(3, 2);
  a << 0.3, -0.1, 0.05, 0.2, -0.01, 0.0;
  b << 0.1, 0.0, -0.2, 0.04, 0.03, -0.02;
  const Exosystem e(2.5, Eigen::Vector2d(0.4, -0.2), a, b);
  // each derivative against a central difference of the one below (h = 1e-5: error ~ h²·|y'''| ~ 1e-8)
  Eigen::Vector2d lo, hi, d;
  for (int k = 1; k <= 3; ++k) {
    e.value(0.37 + 1e-5, k - 1, hi);
    e.value(0.37 - 1e-5, k - 1, lo);
    e.value(0.37, k, d);
    EXPECT_LT(((hi - lo) / 2e-5 - d).norm(), 1e-6 * (1.0 + d.norm())) << k;
  }
  // ẇ = S w on w = (1, cos ω₀t, sin ω₀t, …): S w(t) equals the derivative of w, and S has eigenvalues ±jkω₀ and 0
  const Eigen::MatrixXd S = e.state_matrix();
  const double w0 = e.base_frequency(), t = 0.81;
  Eigen::VectorXd w(7), wd(7);
  w(0) = 1.0;
  wd(0) = 0.0;
  for (int k = 1; k <= 3; ++k) {
    w(2 * k - 1) = std::cos(k * w0 * t);
    w(2 * k) = std::sin(k * w0 * t);
    wd(2 * k - 1) = -k * w0 * std::sin(k * w0 * t);
    wd(2 * k) = k * w0 * std::cos(k * w0 * t);
  }
  EXPECT_LT((S * w - wd).norm(), 1e-12 * wd.norm());
  // a fit of an exact trigonometric polynomial recovers it (the DFT is exact below the Nyquist index)
  double truncation = 1.0;
  const Exosystem f = fourier_fit([&](double s, Eigen::Ref<Eigen::VectorXd> v) { e.value(s, 0, v); }, 2, 2.5, 3, 64, &truncation);
  EXPECT_LT((f.cos_terms() - a).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((f.sin_terms() - b).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT(truncation, 1e-14);
}

// The check of the issue: on the De Luca-Panzer tip output (non-minimum phase: zeros ±20.20 and ±75.3 ± 53.2j) π(Y_d)
// at the start of the motion, t = 0, is the frequency-inversion plan's bounded initial state δ_d(−T/2) of sect. 6.5.1
// (its state when the output starts to move, after the pre-actuation), to 1e-6. The same move, 0.5 rad in 1 s
// (smoothstep of order 6, C⁶), is made periodic by returning half a period later; P = 8 s leaves 3 s of rest on either
// side of each move, where the tails decay like e^{−20.2 t} (< 1e-26). 160 harmonics leave < 1e-7 rad of the profile out.
TEST(NonlinearRegulator, BoundedInitialStateIsTheFrequencyInversionPlans) {
  const OneLinkPlant plant(test::deluca_panzer(3));
  const FrequencyInversionPlan plan(tip_inversion_model(plant), smooth_rest_to_rest(0.5, 1.0, 6));
  double truncation = 1.0;
  const Exosystem exo = go_and_return(plan.trajectory(), 0.5, 0.0, 8.0, 160, &truncation);
  RecordProperty("fourier_truncation_rad", sci(truncation));
  EXPECT_LT(truncation, 1e-7);
  const RegulatorReference ref(plant, exo, RegulatorOutput::Tip, 1);
  RecordProperty("newton_steps", std::to_string(ref.newton_steps()));
  EXPECT_LE(ref.newton_steps(), 3) << "linear model: one step, then round-off";
  EXPECT_LT(ref.residual(), 1e-9 * ref.residual_scale());
  Eigen::VectorXd q(4), qd(4), qdd(4);
  ref.state(0.0, q, qd, qdd);
  const Eigen::VectorXd q0 = plan.q(plan.lead()), qd0 = plan.qd(plan.lead());
  const double dq = (q - q0).cwiseAbs().maxCoeff(), dqd = (qd - qd0).cwiseAbs().maxCoeff();
  RecordProperty("initial_state_difference", sci(dq));
  RecordProperty("initial_rate_difference", sci(dqd));
  EXPECT_GT(q0.tail(3).cwiseAbs().maxCoeff(), 1e-4) << "the plan's initial deflection is not trivially zero";
  EXPECT_LT(dq, 1e-6);
  EXPECT_LT(dqd, 1e-6);
  // and over the plan's whole window, pre- and post-actuation included (regulator time = plan time − lead)
  double worst = 0.0;
  for (double t = 0.0; t <= plan.duration(); t += 0.01) {
    ref.state(t - plan.lead(), q, qd, qdd);
    worst = std::max(worst, (q - plan.q(t)).cwiseAbs().maxCoeff());
  }
  RecordProperty("state_difference_along_the_window", sci(worst));
  EXPECT_LT(worst, 1e-6);
}

// Independent of the Newton solve: for a linear model each harmonic of δ_d is the frequency response
// δ(jω)/y(jω) = G_δ(jω)/G_y(jω) (6.140) times that harmonic of y_d, G = (M s² + D s + K)⁻¹B. 1e-9 relative.
TEST(NonlinearRegulator, HarmonicsAreTheFrequencyResponse) {
  const OneLinkPlant plant(test::deluca_panzer(3, BasisKind::Unconstrained, 0.02));
  Eigen::MatrixXd a(4, 1), b(4, 1);
  a << 0.2, 0.0, 0.05, 0.01;
  b << -0.1, 0.07, 0.0, 0.02;
  const Exosystem exo(1.3, Eigen::VectorXd::Constant(1, 0.3), a, b);
  const RegulatorReference ref(plant, exo, RegulatorOutput::Tip, 1);
  const InversionModel m = tip_inversion_model(plant);
  const Eigen::MatrixXd& X = ref.coefficients();
  double scale = 0.0, err = 0.0;
  for (int k = 1; k <= 4; ++k) {
    const cd s(0.0, k * exo.base_frequency());
    const Eigen::VectorXcd G = (m.M.cast<cd>() * s * s + m.D.cast<cd>() * s + m.K.cast<cd>()).partialPivLu().solve(m.B.cast<cd>());
    const cd Gy = (m.c.cast<cd>() * G)(0);
    const cd Y(a(k - 1, 0), -b(k - 1, 0));  // a cos + b sin = Re(Y e^{jωt})
    const Eigen::VectorXcd D = G.tail(3) / Gy * Y;
    for (int i = 0; i < 3; ++i) {
      const cd got(X(i, 2 * k - 1), -X(i, 2 * k));
      err = std::max(err, std::abs(got - D(i)));
      scale = std::max(scale, std::abs(D(i)));
    }
  }
  EXPECT_LT(X.col(0).cwiseAbs().maxCoeff(), 1e-14) << "no static deflection without gravity";
  EXPECT_LT(err, 1e-9 * scale);
}

// u = u_d + F(·) (6.149) with the PD-only F: started at rest 0.1 rad off, not on the bounded reference state, the tip
// converges to y_d. The arm has 2 % modal damping, the law is sampled at 1 kHz; the tip error falls from its
// first-period peak (≥ 0.1 rad) by more than 1000× in the fourth period.
TEST(NonlinearRegulator, TipConvergesFromAnotherInitialState) {
  auto arm = test::deluca_panzer(3, BasisKind::Unconstrained, 0.02);
  const OneLinkPlant plant(arm);
  const double P = 4.0;
  const FrequencyInversionPlan plan(tip_inversion_model(plant), smooth_rest_to_rest(0.5, 1.0, 6));
  const Exosystem exo = go_and_return(plan.trajectory(), 0.5, 0.0, P, 80);
  NonlinearRegulatorGains g;
  g.reference = std::make_shared<const RegulatorReference>(plant, exo, RegulatorOutput::Tip, 1);
  g.kp = {10.0};
  g.kd = {2.0};
  g.rate = 1000.0;
  NonlinearRegulator law(g);
  SimulationSetup s;
  s.initial.theta = {-0.1};
  s.options.duration = 4 * P;
  s.options.output_rate = 200.0;
  s.options.rtol = 1e-9;
  s.options.atol = 1e-11;
  const SimulationResult r = simulate(plant, s, &law);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd q = r.q();
  const Eigen::RowVectorXd c = g.reference->output_matrix();
  Eigen::VectorXd y(1);
  double first = 0.0, last = 0.0;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    exo.value(t(k), 0, y);
    const double e = std::abs(c.dot(q.row(k)) - y(0));
    if (t(k) < P) first = std::max(first, e);
    if (t(k) >= 3 * P) last = std::max(last, e);
  }
  RecordProperty("first_period_tip_error_rad", sci(first));
  RecordProperty("fourth_period_tip_error_rad", sci(last));
  EXPECT_GT(first, 0.1);
  EXPECT_LT(last, 1e-3 * first);
}

// The nonlinear two-link arm (two_link_flexible_forearm.yaml, tip outputs, the forearm non-minimum phase): a large
// periodic motion (the shoulder ±0.4 rad, the elbow ±0.6 rad with a second harmonic, period 3 s). The residual of (6.147)
// between the collocation times falls with the degree of π (its size is what π of a finite degree leaves out), and the
// regulator with the PD-only F, started 0.1 rad off on both joints, brings both tips onto y_d.
TEST(NonlinearRegulator, TwoLinkArmResidualFallsWithTheDegreeAndTheTipsConverge) {
  const Scenario sc = load_scenario(test::source_dir() + "/data/scenarios/two_link_flexible_forearm.yaml");
  const auto plant = make_plant(sc.arm);
  Eigen::MatrixXd a(2, 2), b(2, 2);
  a << 0.0, 0.6, 0.0, 0.0;
  b << 0.4, 0.0, 0.0, 0.2;
  const Exosystem exo(3.0, Eigen::Vector2d(0.3, -0.5), a, b);
  double previous = 1e300;
  std::shared_ptr<const RegulatorReference> best;
  for (int p = 1; p <= 3; ++p) {
    auto ref = std::make_shared<const RegulatorReference>(*plant, exo, RegulatorOutput::Tip, p);
    const double rel = ref->residual() / ref->residual_scale();
    RecordProperty("relative_residual_degree_" + std::to_string(p), sci(rel));
    EXPECT_LT(rel, 0.5 * previous) << "degree " << p;
    previous = rel;
    best = ref;
  }
  EXPECT_LT(previous, 1e-4);
  NonlinearRegulatorGains g;
  g.reference = best;
  g.kp = {8.0, 1.0};
  g.kd = {2.0, 0.3};
  NonlinearRegulator law(g);
  SimulationSetup s;
  s.initial.theta = {0.2, -0.6};
  s.options.duration = 4 * exo.period();
  s.options.output_rate = 200.0;
  s.options.rtol = 1e-9;
  s.options.atol = 1e-11;
  const SimulationResult r = simulate(*plant, s, &law);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd q = r.q();
  Eigen::VectorXd y(2);
  double first = 0.0, last = 0.0;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    exo.value(t(k), 0, y);
    const double e = (best->output_matrix() * q.row(k).transpose() - y).cwiseAbs().maxCoeff();
    if (t(k) < exo.period()) first = std::max(first, e);
    if (t(k) >= 3 * exo.period()) last = std::max(last, e);
  }
  RecordProperty("first_period_tip_error_rad", sci(first));
  RecordProperty("fourth_period_tip_error_rad", sci(last));
  EXPECT_GT(first, 0.1);
  EXPECT_LT(last, 1e-3 * first);
}

// The shipped scenario: flexsim's path (parser, make_controller, exact discretisation of the sampled law). The tip angle
// of (6.143) is on y_d within 2e-4 rad in the second period and the summary gives the bounded initial state.
TEST(NonlinearRegulator, ShippedScenarioTracksTheTip) {
  const Scenario s = load_scenario(test::source_dir() + "/data/scenarios/deluca_panzer_regulator.yaml");
  const SimulationResult r = simulate(s);
  EXPECT_NE(r.controller.find("bounded initial state"), std::string::npos) << r.controller;
  const OneLinkPlant plant(s.arm);
  const auto law = make_controller(s.controller, s.sensors, &plant);
  const auto& reg = dynamic_cast<const NonlinearRegulator&>(*law);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd q = r.q();
  Eigen::VectorXd y(1);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    if (t(k) < 4.0) continue;
    reg.reference().exosystem().value(t(k), 0, y);
    worst = std::max(worst, std::abs(reg.reference().output_matrix().row(0).dot(q.row(k)) - y(0)));
  }
  RecordProperty("second_period_tip_error_rad", sci(worst));
  EXPECT_LT(worst, 2e-4);
}

// F of (6.149) as an LQR on the full state (linearised about the mean configuration) instead of the PD: the same start
// 0.1 rad off converges as well (fourth period below 1e-3 of the first).
TEST(NonlinearRegulator, LqrFeedbackConvergesToo) {
  const OneLinkPlant plant(test::deluca_panzer(3, BasisKind::Unconstrained, 0.02));
  const FrequencyInversionPlan plan(tip_inversion_model(plant), smooth_rest_to_rest(0.5, 1.0, 6));
  const Exosystem exo = go_and_return(plan.trajectory(), 0.5, 0.0, 4.0, 80);
  NonlinearRegulatorGains g;
  g.reference = std::make_shared<const RegulatorReference>(plant, exo, RegulatorOutput::Tip, 1);
  g.feedback = RegulatorFeedback::Lqr;
  g.q_weight = Eigen::VectorXd::Ones(8) * 10.0;
  g.r_weight = Eigen::VectorXd::Ones(1);
  g.rate = 1000.0;
  NonlinearRegulator law(g);
  EXPECT_TRUE(law.reads().full_state);
  SimulationSetup s;
  s.initial.theta = {-0.1};
  s.options.duration = 16.0;
  s.options.output_rate = 200.0;
  const SimulationResult r = simulate(plant, s, &law);
  ASSERT_EQ(law.feedback_gain().cols(), 8);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd q = r.q();
  Eigen::VectorXd y(1);
  double first = 0.0, last = 0.0;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    exo.value(t(k), 0, y);
    const double e = std::abs(g.reference->output_matrix().row(0).dot(q.row(k)) - y(0));
    if (t(k) < 4.0) first = std::max(first, e);
    if (t(k) >= 12.0) last = std::max(last, e);
  }
  RecordProperty("lqr_first_period_tip_error_rad", sci(first));
  RecordProperty("lqr_fourth_period_tip_error_rad", sci(last));
  EXPECT_GT(first, 0.05);
  EXPECT_LT(last, 1e-3 * first);
}

TEST(NonlinearRegulator, ScenarioErrorsSayWhatAndWhere) {
  const std::string arm = R"(links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 2, damping_ratio: 0.02}}
)";
  const auto error = [&](const std::string& controller) {
    return test::input_error_of([&] { parse_scenario(arm + "controller: " + controller + "\n", "t.yaml"); });
  };
  const std::string ref = "reference: {type: fourier, period: 2, sin: [[0.1]]}";
  EXPECT_NE(error("{type: nonlinear_regulator, kp: [1], kd: [0.1]}").find("t.yaml:4:13: controller.reference: missing required key"), std::string::npos);
  EXPECT_NE(error("{type: nonlinear_regulator, degree: 0, kp: [1], kd: [0.1], " + ref + "}").find("controller.degree: the degree of π must be in [1, 8]"),
            std::string::npos);
  EXPECT_NE(error("{type: nonlinear_regulator, feedback: lqr, kp: [1], q: [1, 1, 1, 1, 1, 1], " + ref + "}").find("controller.kp: PD gains belong to feedback: joint_pd"),
            std::string::npos);
  EXPECT_NE(error("{type: nonlinear_regulator, kp: [1], kd: [0.1], reference: {type: fourier, period: 2, sin: [[0.1, 0.2]]}}").find("controller.reference.sin[0]"),
            std::string::npos);
  EXPECT_NE(error("{type: nonlinear_regulator, kp: [1], kd: [0.1], reference: {type: go_and_return, period: 2, displacement: [0.1], duration: 1.5, harmonics: 10}}")
                .find("controller.reference.duration: each move must end before the way back"),
            std::string::npos);
  EXPECT_NE(error("{type: nonlinear_regulator, kp: [1], kd: [0.1], reference: {type: fourier, period: 2}}").find("needs cos or sin terms"),
            std::string::npos);
}

TEST(NonlinearRegulator, BadInputNamesTheLaw) {
  const OneLinkPlant plant(test::deluca_panzer(3));
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(1, 2, 0.1), b = a;
  const Exosystem two(1.0, Eigen::Vector2d::Zero(), a, b);
  EXPECT_NE(test::input_error_of([&] { RegulatorReference(plant, two, RegulatorOutput::Tip); }).find("2 outputs for 1 joint"), std::string::npos);
  const Exosystem one(1.0, Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Constant(1, 1, 0.1), Eigen::MatrixXd::Zero(1, 1));
  EXPECT_NE(test::input_error_of([&] { RegulatorReference(plant, one, RegulatorOutput::Tip, 0); }).find("degree"), std::string::npos);
  // the joint output of the undamped link: its zeros are the clamped link's ±jω_c; a harmonic placed on ω_c is refused
  const OneLinkPlant pinned(test::deluca_panzer(3, BasisKind::Constrained));
  const Linearization lin = linearize(pinned, Eigen::VectorXd::Zero(4));
  const Eigen::VectorXd w2 = natural_frequencies_squared(pinned, Eigen::VectorXd::Zero(4), true);
  const double wc = std::sqrt(w2(0));
  const Exosystem resonant(2.0 * 3.14159265358979323846 / wc, Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Constant(1, 1, 0.1),
                           Eigen::MatrixXd::Zero(1, 1));
  EXPECT_NE(test::input_error_of([&] { RegulatorReference(pinned, resonant, RegulatorOutput::Joints); }).find("singular"), std::string::npos);
  (void)lin;
  EXPECT_NE(test::input_error_of([&] { NonlinearRegulator(NonlinearRegulatorGains{}); }).find("controller 'nonlinear_regulator'"), std::string::npos);
  NonlinearRegulatorGains g;
  g.reference = std::make_shared<const RegulatorReference>(plant, one, RegulatorOutput::Tip);
  g.kp = {1.0, 2.0};
  g.kd = {0.1};
  NonlinearRegulator law(g);
  EXPECT_NE(test::input_error_of([&] { law.reset(plant); }).find("kp has 2 values for 1 joint"), std::string::npos);
}

}  // namespace flexlink
