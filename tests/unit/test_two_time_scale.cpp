// Composite two-time-scale control (seed 000 sect. 6.4.2): the rigid identity (6.131), the fast design (6.133), the
// O(ε) joint error, the fast poles over the workspace.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "flexlink/control/two_time_scale.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/run.hpp"
#include "support/paths.hpp"

namespace flexlink {
namespace {

Scenario two_time_scale_scenario() {
  return load_scenario(test::source_dir() + "/data/scenarios/two_link_two_time_scale.yaml");
}

// max over rows and joints of |θ − θ_d| for the scenario's quintic.
double joint_error(const Scenario& s, const SimulationResult& r) {
  const auto& c = s.controller;
  const auto vec = [](const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())); };
  const JointReference ref = quintic_reference(vec(c.reference_from), vec(c.reference_to), c.reference_start, c.reference_duration);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd q = r.q();
  Eigen::VectorXd th(2), thd(2), thdd(2);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    ref(t(k), th, thd, thdd);
    worst = std::max(worst, (q.row(k).head(2).transpose() - th).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(TwoTimeScale, RigidIdentity6131) {
  // M_θθ − M_θδ M_δδ⁻¹ M_θδᵀ = H_θθ⁻¹ at δ = 0 (M = H⁻¹), at 10 random configurations of the two-link arm, to 1e-10.
  const auto plant = make_plant(two_time_scale_scenario().arm);
  const int n = 2, nq = plant->dofs(), ne = nq - n;
  std::mt19937_64 rng(131);
  std::uniform_real_distribution<double> turn(-M_PI, M_PI);
  for (int k = 0; k < 10; ++k) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
    q(0) = turn(rng), q(1) = turn(rng);
    Eigen::MatrixXd H(nq, nq);
    plant->inertia_matrix(q, H);
    const Eigen::MatrixXd M = H.inverse();
    const Eigen::MatrixXd lhs = M.topLeftCorner(n, n) -
                                M.topRightCorner(n, ne) * M.bottomRightCorner(ne, ne).inverse() * M.topRightCorner(n, ne).transpose();
    const Eigen::MatrixXd rhs = H.topLeftCorner(n, n).inverse();
    EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff() / rhs.cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(TwoTimeScale, FastPolesArePlacedWhereAsked) {
  // The default fast poles (each open-loop boundary-layer pair ±jω at ω(−0.7 ± j√(1 − 0.49))) and an explicit set:
  // eig(A_f + B_f F_f) to 1e-8 relative; ε = 1/√K_m.
  const Scenario s = two_time_scale_scenario();
  const auto plant = make_plant(s.arm);
  auto c = make_controller(s.controller, s.sensors, plant.get());
  c->reset(*plant);
  const auto& tts = dynamic_cast<const TwoTimeScale&>(*c);
  const Eigen::VectorXcd open = tts.fast_A().eigenvalues();
  for (Eigen::Index i = 0; i < open.size(); ++i) {
    const double w = std::abs(open(i));
    const std::complex<double> want(-0.7 * w, (open(i).imag() >= 0 ? 1.0 : -1.0) * w * std::sqrt(1.0 - 0.49));
    double best = 1e300;
    for (Eigen::Index k = 0; k < tts.fast_poles().size(); ++k) best = std::min(best, std::abs(tts.fast_poles()(k) - want));
    EXPECT_LT(best, 1e-8 * w) << want;
  }
  const double k_m = plant->stiffness_matrix().bottomRightCorner(4, 4).diagonal().minCoeff();
  EXPECT_NEAR(tts.epsilon(), 1.0 / std::sqrt(k_m), 1e-15);
  TwoTimeScaleGains g;
  g.kp = {25.0};
  g.kd = {10.0};
  g.setpoint = {0.6, -0.8};
  g.fast_poles.resize(8);
  g.fast_poles << std::complex<double>(-50, 60), std::complex<double>(-50, -60), std::complex<double>(-80, 150),
      std::complex<double>(-80, -150), std::complex<double>(-120, 200), std::complex<double>(-120, -200),
      std::complex<double>(-600, 700), std::complex<double>(-600, -700);
  TwoTimeScale asked(g);
  asked.reset(*plant);
  for (Eigen::Index i = 0; i < 8; ++i) {
    double best = 1e300;
    for (Eigen::Index k = 0; k < 8; ++k) best = std::min(best, std::abs(asked.fast_poles()(k) - g.fast_poles(i)));
    EXPECT_LT(best, 1e-8 * std::abs(g.fast_poles(i)));
  }
}

TEST(TwoTimeScale, JointErrorIsOrderEpsilon) {
  // two_link_two_time_scale.yaml with both links' EI scaled by 4, 16 and 64 (ε halves each time): the largest joint
  // error of the quintic move falls as ε — each ratio √4 = 2 within 20 %. At the shipped EI (ε = 0.028, the forearm's
  // first mode at 36 rad/s against the slow loop's 5 rad/s) the separation is weak: the ratio to ×4 is 2.7
  // (0.063 → 0.023 rad), outside the asymptotic regime; it is recorded, not asserted.
  Scenario s = two_time_scale_scenario();
  s.simulate.output_rate = 200.0;
  double e[4];
  const double scale[4] = {1.0, 4.0, 16.0, 64.0};
  for (int i = 0; i < 4; ++i) {
    Scenario x = s;
    for (LinkSpec& l : x.arm.links) l.flexural_rigidity *= scale[i];
    e[i] = joint_error(x, simulate(x));
    RecordProperty("joint_error_EIx" + std::to_string(static_cast<int>(scale[i])), std::to_string(e[i]));
  }
  EXPECT_NEAR(e[1] / e[2], 2.0, 0.4) << e[1] << " " << e[2];
  EXPECT_NEAR(e[2] / e[3], 2.0, 0.4) << e[2] << " " << e[3];
  EXPECT_GT(e[0] / e[1], 2.0);  // and faster than ε outside it
}

TEST(TwoTimeScale, FastPolesOverTheWorkspace) {
  // fast_pole_scan: 12 × 12 configurations, a row each, every row the eigenvalues of A_f(q) + B_f(q)F_f with the gains
  // placed at (0.6, −0.8). The fast system is time-varying: away from the design elbow angle the same gains leave some
  // fast poles in the right half-plane (recorded: the largest real part and the share of unstable rows) — fixed fast
  // gains hold near their design configuration only.
  const Scenario s = two_time_scale_scenario();
  const auto plant = make_plant(s.arm);
  auto c = make_controller(s.controller, s.sensors, plant.get());
  c->reset(*plant);
  const auto& tts = dynamic_cast<const TwoTimeScale&>(*c);
  const CsvTable scan = fast_pole_scan(*plant, tts.fast_gain(), 12);
  ASSERT_EQ(scan.rows(), 144u);
  ASSERT_EQ(scan.names.size(), 2u + 16u);
  double worst_real = -1e300;
  int unstable_rows = 0;
  for (std::size_t r = 0; r < scan.rows(); ++r) {
    double row_worst = -1e300;
    for (std::size_t c2 = 2; c2 < scan.names.size(); c2 += 2) row_worst = std::max(row_worst, scan.columns[c2][r]);
    worst_real = std::max(worst_real, row_worst);
    unstable_rows += row_worst >= 0.0;
  }
  RecordProperty("fast_scan_largest_real_part", std::to_string(worst_real));
  RecordProperty("fast_scan_unstable_rows_of_144", std::to_string(unstable_rows));
  // one row against a direct evaluation
  Eigen::MatrixXd A, B;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant->dofs());
  q(0) = scan.columns[0][17], q(1) = scan.columns[1][17];
  fast_subsystem(*plant, q, A, B);
  const Eigen::VectorXcd e = (A + B * tts.fast_gain()).eigenvalues();
  for (std::size_t k = 0; k < 8; ++k) {
    const std::complex<double> z(scan.columns[2 + 2 * k][17], scan.columns[3 + 2 * k][17]);
    double best = 1e300;
    for (Eigen::Index i = 0; i < e.size(); ++i) best = std::min(best, std::abs(e(i) - z));
    EXPECT_LT(best, 1e-9 * std::abs(z));
  }
  // at the design configuration: the placed poles
  q(0) = 0.6, q(1) = -0.8;
  fast_subsystem(*plant, q, A, B);
  EXPECT_LT((A - tts.fast_A()).cwiseAbs().maxCoeff(), 1e-12 * A.cwiseAbs().maxCoeff());
  EXPECT_LT((A + B * tts.fast_gain()).eigenvalues().real().maxCoeff(), 0.0);
}

TEST(TwoTimeScale, OutputFeedbackOnTheDeflectionsTracksAsTheFullStateLaw) {
  // The output-feedback variant (fast_rate: backward_difference): δ̇ of the fast control from two samples of δ, at
  // 5 kHz. Its joint error stays within 10 % of the full-state law's sampled at the same rate. (At 1 kHz the sampled
  // law is unstable either way: the upper arm's boundary-layer mode is at 148 Hz, and the fast gains are designed in
  // continuous time.)
  Scenario s = two_time_scale_scenario();
  s.simulate.output_rate = 200.0;
  s.controller.rate = 5000.0;
  s.simulate.duration = 2.0;  // the move lasts 1.5 s; its largest error is inside it
  Scenario of = s;
  of.controller.fast_rate_from_deflection = true;
  const SimulationResult full = simulate(s), output = simulate(of);
  const double e_full = joint_error(s, full), e_of = joint_error(of, output);
  RecordProperty("joint_error_full_state_5kHz", std::to_string(e_full));
  RecordProperty("joint_error_output_feedback_5kHz", std::to_string(e_of));
  EXPECT_NEAR(e_of, e_full, 0.1 * e_full);
  EXPECT_NE(output.controller.find("deflection rates by backward difference"), std::string::npos);
}

TEST(TwoTimeScale, BadInputNamesTheLaw) {
  Scenario s = two_time_scale_scenario();
  s.arm.links[1].modes.basis = BasisKind::PinnedFree;
  const auto plant = make_plant(s.arm);
  TwoTimeScaleGains g;
  g.kp = {25.0};
  g.kd = {10.0};
  TwoTimeScale c(g);
  try {
    c.reset(*plant);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("controller 'two_time_scale': (6.124) assumes hub-frame bases", 0), 0u) << e.what();
  }
  g.fast_damping = 1.5;
  EXPECT_THROW(TwoTimeScale{g}, InputError);
  g.fast_damping = 0.7;
  g.fast_rate_from_deflection = true;  // needs a rate
  EXPECT_THROW(TwoTimeScale{g}, InputError);
}

}  // namespace
}  // namespace flexlink
