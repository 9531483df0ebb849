// State feedback about the final configuration (seed 000 sect. 6.3.2, (6.99)-(6.103)): the Riccati solver and
// the pole placement it is designed with (control/lqr.hpp, control/pole_placement.hpp), and the StateFeedback
// law (control/state_feedback.hpp) from a shipped scenario, with full state and with an observer.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "flexlink/control/joint_pd.hpp"
#include "flexlink/control/lqr.hpp"
#include "flexlink/control/pole_placement.hpp"
#include "flexlink/control/state_feedback.hpp"
#include "flexlink/dynamics/discretize.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/run.hpp"
#include "support/arms.hpp"
#include "support/paths.hpp"

namespace flexlink {
namespace {

std::string scenario_path(const std::string& name) { return test::source_dir() + "/data/scenarios/" + name; }

// Largest miss between two pole sets (greedy matching), relative to max(1, |λ|).
double pole_miss(const Eigen::VectorXcd& want, const Eigen::VectorXcd& got) {
  double worst = 0.0;
  std::vector<bool> used(static_cast<std::size_t>(got.size()), false);
  for (Eigen::Index i = 0; i < want.size(); ++i) {
    Eigen::Index best = -1;
    for (Eigen::Index k = 0; k < got.size(); ++k)
      if (!used[static_cast<std::size_t>(k)] && (best < 0 || std::abs(got(k) - want(i)) < std::abs(got(best) - want(i)))) best = k;
    used[static_cast<std::size_t>(best)] = true;
    worst = std::max(worst, std::abs(got(best) - want(i)) / std::max(1.0, std::abs(want(i))));
  }
  return worst;
}

// The open-loop poles moved to damping ζ at their own natural frequency; the rigid (zero) pair to −a ± ja.
Eigen::VectorXcd damped_poles(const Eigen::MatrixXd& A, double zeta, double a) {
  const Eigen::VectorXcd open = A.eigenvalues();
  Eigen::VectorXcd p(open.size());
  int rigid = 0;
  for (Eigen::Index i = 0; i < open.size(); ++i) {
    const double w = std::abs(open(i));
    if (w >= 1e-6 && open(i).imag() == 0.0) {  // a real pole (e.g. the arm falling under gravity): stable, real
      p(i) = -w * (1.0 + 0.01 * static_cast<double>(i));
    } else if (w < 1e-6) {
      p(i) = std::complex<double>(-a * (1.0 + 0.1 * (rigid / 2)), (rigid % 2 ? -a : a));
      ++rigid;
    } else {
      const double im = open(i).imag() >= 0.0 ? 1.0 : -1.0;
      p(i) = std::complex<double>(-zeta * w, im * w * std::sqrt(1.0 - zeta * zeta));
    }
  }
  return p;
}

// |w(ℓ)| of a one-link arm relative to the rigid line of joint 1, and the time after which it stays below `band`.
double settling_time(const CsvTable& t, double band) {
  const auto &th = t.column("theta1"), &x = t.column("tip_x"), &y = t.column("tip_y"), &time = t.column("t");
  for (std::size_t k = t.rows(); k-- > 0;)
    if (std::abs(-x[k] * std::sin(th[k]) + y[k] * std::cos(th[k])) > band) return time[std::min(k + 1, t.rows() - 1)];
  return 0.0;
}
double peak_deflection(const CsvTable& t) {
  const auto &th = t.column("theta1"), &x = t.column("tip_x"), &y = t.column("tip_y");
  double peak = 0.0;
  for (std::size_t k = 0; k < t.rows(); ++k) peak = std::max(peak, std::abs(-x[k] * std::sin(th[k]) + y[k] * std::cos(th[k])));
  return peak;
}

// ---- the Riccati solver ------------------------------------------------------------------------------------

TEST(Lqr, CareMatchesClosedForms) {
  // Scalar: a p + p a − p² b²/r + q = 0 → p = r (a + √(a² + b²q/r)) / b².
  Eigen::MatrixXd a(1, 1), b(1, 1), q(1, 1), r(1, 1);
  a << 0.7;
  b << 2.0;
  q << 3.0;
  r << 0.5;
  EXPECT_NEAR(care(a, b, q, r)(0, 0), 0.5 * (0.7 + std::sqrt(0.49 + 4.0 * 3.0 / 0.5)) / 4.0, 1e-14);
  // Laub (1979) example 1, the double integrator: A = [0 1; 0 0], B = [0; 1], Q = diag(1, 2), R = 1 → P = [2 1; 1 2].
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << 1, 0, 0, 2;
  R << 1;
  Eigen::MatrixXd P_exact(2, 2);
  P_exact << 2, 1, 1, 2;
  EXPECT_LT((care(A, B, Q, R) - P_exact).cwiseAbs().maxCoeff(), 1e-13);
  const Eigen::MatrixXd F = lqr(A, B, Q, R);  // F = −BᵀP = −[1 2]
  EXPECT_NEAR(F(0, 0), -1.0, 1e-13);
  EXPECT_NEAR(F(0, 1), -2.0, 1e-13);
}

TEST(Lqr, CareOnTheDeLucaPanzerArmAgreesWithTheHamiltoniansEigenvectors) {
  // The 8-state linearisation (3 modes, 1 % damping) with the weights of the shipped scenario: the Riccati equation's
  // normwise backward error and the P of an independent computation (the Hamiltonian's stable eigenvectors, EigenSolver).
  const auto plant = make_plant(test::deluca_panzer(3, BasisKind::Unconstrained, 0.01));
  const Linearization lin = linearize(*plant, Eigen::VectorXd::Zero(4));
  Eigen::VectorXd w(8);
  w << 10.0, 1e6, 1e6, 1e6, 1e-2, 1e-2, 1e-2, 1e-2;
  const Eigen::MatrixXd Q = w.asDiagonal(), R = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::MatrixXd P = care(lin.A, lin.B, Q, R);
  const Eigen::MatrixXd residual = lin.A.transpose() * P + P * lin.A - P * lin.B * lin.B.transpose() * P + Q;
  // The normwise backward error ‖Res‖_F / (2‖A‖‖P‖ + ‖P‖²‖BR⁻¹Bᵀ‖ + ‖Q‖) (Frobenius): round-off alone gives
  // ~n ε = 2e-15 for n = 8; measured 2.8e-17 (Intel Xeon) after the Newton steps. The entrywise residual relative
  // to the largest term, asserted here before, is not a backward error: the terms cancel to 1e-9 of themselves,
  // and where they do depended on the LAPACK build (1.1e-9 on one machine, 4.0e-9 on another).
  const Eigen::MatrixXd G = lin.B * lin.B.transpose();
  const double scale = 2.0 * lin.A.norm() * P.norm() + P.norm() * P.norm() * G.norm() + Q.norm();
  RecordProperty("care_backward_error", std::to_string(residual.norm() / scale));
  EXPECT_LT(residual.norm() / scale, 1e-14);
  Eigen::MatrixXd H(16, 16);
  H << lin.A, -lin.B * lin.B.transpose(), -Q, -lin.A.transpose();
  const Eigen::EigenSolver<Eigen::MatrixXd> es(H);
  Eigen::MatrixXcd V(16, 8);
  for (Eigen::Index i = 0, k = 0; i < 16; ++i)
    if (es.eigenvalues()(i).real() < 0.0) V.col(k++) = es.eigenvectors().col(i);
  const Eigen::MatrixXd P_eig = (V.bottomRows(8) * V.topRows(8).inverse()).real();
  EXPECT_LT((P - P_eig).cwiseAbs().maxCoeff() / P.cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((lin.A + lin.B * lqr(lin.A, lin.B, Q, R)).eigenvalues().real().maxCoeff(), 0.0);
}

TEST(Lqr, RefusesWhatHasNoStabilisingSolution) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, 2;  // the second unstable state is not reached by the input
  B << 1, 0;
  EXPECT_THROW(care(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1)), InputError);
  EXPECT_THROW(care(A, B, Eigen::MatrixXd::Identity(2, 2), -Eigen::MatrixXd::Identity(1, 1)), InputError);  // R < 0
  EXPECT_THROW(care(A, B, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(1, 1)), InputError);   // size
}

// ---- pole placement ----------------------------------------------------------------------------------------

TEST(PolePlacement, PlacesThePolesOfTheArmsTo1e8) {
  // Single input: the De Luca-Panzer arm (8 states); two inputs: the two-link flexible forearm and the vertical
  // two-link arm under gravity about its set point. The flexible poles moved to ζ = 0.3 at their own frequency.
  const auto dp = make_plant(test::deluca_panzer(3, BasisKind::Unconstrained, 0.01));
  const Linearization l1 = linearize(*dp, Eigen::VectorXd::Zero(4));
  const Eigen::VectorXcd p1 = damped_poles(l1.A, 0.3, 4.0);
  EXPECT_LT(pole_miss(p1, (l1.A + l1.B * place_poles(l1.A, l1.B, p1)).eigenvalues()), 1e-8);

  for (const char* file : {"two_link_flexible_forearm.yaml", "vertical_two_link.yaml"}) {
    const Scenario s = load_scenario(scenario_path(file));
    const auto plant = make_plant(s.arm);
    Eigen::VectorXd q_d;
    equilibrium_gravity_torque(*plant, {0.8, -0.4}, &q_d);
    const Linearization lin = linearize(*plant, q_d);
    const Eigen::VectorXcd p = damped_poles(lin.A, 0.3, 4.0);
    const Eigen::MatrixXd F = place_poles(lin.A, lin.B, p);
    EXPECT_LT(pole_miss(p, (lin.A + lin.B * F).eigenvalues()), 1e-8) << file;
  }
}

TEST(PolePlacement, RefusesUnreachablePoleSets) {
  Eigen::MatrixXd A(3, 3), B(3, 1);
  A << 0, 1, 0, 0, 0, 0, 0, 0, -1;  // the third state is decoupled from the input
  B << 0, 1, 0;
  Eigen::VectorXcd p(3);
  p << -1.0, -2.0, -3.0;
  try {
    place_poles(A, B, p);
    FAIL() << "an uncontrollable pair was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not controllable"), std::string::npos) << e.what();
  }
  B << 0, 1, 1;
  Eigen::VectorXcd twice(3);
  twice << -1.0, -1.0, -2.0;  // a double pole with one input
  EXPECT_THROW(place_poles(A, B, twice), InputError);
  Eigen::VectorXcd lonely(3);
  lonely << std::complex<double>(-1, 1), -1.0, -2.0;  // no conjugate
  EXPECT_THROW(place_poles(A, B, lonely), InputError);
}

// ---- the StateFeedback law from the shipped scenarios ---------------------------------------------------------

// The state a 0.5 rad move in 1 s by the rigid bang-bang torque leaves the arm in (test_controller.cpp's move).
void start_after_the_move(Scenario& s) {
  const auto plant = make_plant(s.arm);
  const double J = 1.95e-3 + 2.975 * std::pow(0.7, 3) / 3.0 + 0.117 * 0.49, level = 4.0 * J * 0.5;
  Scenario move = s;
  move.controller = ControllerSpec{};
  move.sensors.clear();
  move.input.kind = InputKind::Function;
  move.input.function = [level](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = t < 0.5 ? level : (t < 1.0 ? -level : 0.0); };
  move.input.function_breakpoints = {0.5, 1.0};
  move.input.function_piecewise_constant = true;
  move.simulate.duration = 1.0;
  const SimulationResult r = simulate(*plant, move);
  const Eigen::RowVectorXd q = r.q().bottomRows(1), qd = r.qd().bottomRows(1);
  s.initial.theta = {q(0)};
  s.initial.theta_dot = {qd(0)};
  s.initial.delta = {q(1), q(2), q(3)};
  s.initial.delta_dot = {qd(1), qd(2), qd(3)};
}

TEST(StateFeedback, DampsTheResidualVibrationFiveTimesFasterThanTheJointPd) {
  // deluca_panzer_state_feedback.yaml (LQR, full state, 1 kHz) from the state after the move, against the joint PD
  // (kp 1, kd 0.5, 1 kHz) from the same state: the time until the tip vibration stays within 2 % of the PD's peak.
  Scenario s = load_scenario(scenario_path("deluca_panzer_state_feedback.yaml"));
  start_after_the_move(s);
  s.simulate.duration = 8.0;
  s.simulate.output_rate = 200.0;
  const SimulationResult fb = simulate(s);
  Scenario pd = s;
  pd.controller = ControllerSpec{};
  pd.controller.kind = ControllerKind::JointPd;
  pd.controller.kp = {1.0};
  pd.controller.kd = {0.5};
  pd.controller.setpoint = {0.5};
  pd.controller.rate = 1000.0;
  const SimulationResult r_pd = simulate(pd);
  const double band = 0.02 * peak_deflection(r_pd.table);
  const double t_pd = settling_time(r_pd.table, band), t_fb = settling_time(fb.table, band);
  RecordProperty("settling_pd_s", std::to_string(t_pd));
  RecordProperty("settling_state_feedback_s", std::to_string(t_fb));
  EXPECT_GE(t_pd, 5.0 * t_fb) << "PD " << t_pd << " s, state feedback " << t_fb << " s";
  EXPECT_LT(t_pd, s.simulate.duration - 1.0) << "the PD settles within the run (else the ratio is a lower bound only)";
  EXPECT_NEAR(fb.table.column("theta1").back(), 0.5, 1e-4);
  EXPECT_NE(fb.controller.find("LQR"), std::string::npos) << fb.controller;
}

// The time after which the tip angle stays within `fraction` of the step to θ_d, and the decay rate [1/s] of
// |tip angle − θ_d| fitted (least squares on its logarithm) over [t0, t1].
double tip_settling(const CsvTable& t, double theta_d, double fraction) {
  const auto &x = t.column("tip_x"), &y = t.column("tip_y"), &time = t.column("t");
  for (std::size_t k = t.rows(); k-- > 0;)
    if (std::abs(std::atan2(y[k], x[k]) - theta_d) > fraction * std::abs(theta_d)) return time[std::min(k + 1, t.rows() - 1)];
  return 0.0;
}

TEST(StateFeedback, ObserverOnTheHubEncoderAndAStrainGaugeSettlesAsTheFullStateLaw) {
  // deluca_panzer_observer.yaml: the LQR of deluca_panzer_state_feedback.yaml on an observer fed by hub_angle and
  // strain_base, both from rest to 0.5 rad. Closed-loop poles: the state feedback's and the observer's (separation).
  // Measured on the nonlinear simulation: the tip's time to its 2 % band and the decay rate of the slowest pole
  // (fitted over the last 3 s) agree with the full-state law's within 10 %, and that rate with −Re λ_slowest.
  Scenario full = load_scenario(scenario_path("deluca_panzer_state_feedback.yaml"));
  Scenario obs = load_scenario(scenario_path("deluca_panzer_observer.yaml"));
  const SimulationResult a = simulate(full), b = simulate(obs);
  const double t_a = tip_settling(a.table, 0.5, 0.02), t_b = tip_settling(b.table, 0.5, 0.02);
  RecordProperty("settling_full_state_s", std::to_string(t_a));
  RecordProperty("settling_observer_s", std::to_string(t_b));
  EXPECT_GT(t_a, 1.0);
  EXPECT_LT(t_a, full.simulate.duration - 0.5);
  EXPECT_NEAR(t_b, t_a, 0.1 * t_a) << "full state " << t_a << " s, observer " << t_b << " s";
  // The slow closed-loop pair identified from the response: e_k = θ(t_k) − θ_d over the last 4 s (the flexible
  // modes have died out), every 50 ms, fitted by e_{k+1} = a₁e_k + a₂e_{k−1} (least squares); its roots are e^{λh}.
  auto slow_pair = [](const CsvTable& t) {
    const auto& th = t.column("theta1");
    const auto& time = t.column("t");
    const double h = 0.05;
    std::vector<double> e;
    for (std::size_t k = 0; k < th.size(); k += 50)
      if (time[k] >= time.back() - 4.0) e.push_back(th[k] - 0.5);
    Eigen::MatrixXd M(static_cast<Eigen::Index>(e.size()) - 2, 2);
    Eigen::VectorXd rhs(M.rows());
    for (Eigen::Index k = 0; k < M.rows(); ++k) M(k, 0) = e[k + 1], M(k, 1) = e[k], rhs(k) = e[k + 2];
    const Eigen::Vector2d a = M.colPivHouseholderQr().solve(rhs);
    const std::complex<double> disc = std::sqrt(std::complex<double>(a(0) * a(0) + 4.0 * a(1)));
    return std::log(0.5 * (a(0) + disc)) / h;  // the root with the positive imaginary part
  };
  const auto plant = make_plant(obs.arm);
  auto c = make_controller(obs.controller, obs.sensors);
  c->reset(*plant);
  const auto& sf = dynamic_cast<const StateFeedback&>(*c);
  EXPECT_EQ(sf.observer_gain().rows(), 8);
  EXPECT_EQ(sf.observer_gain().cols(), 2);
  std::complex<double> designed = sf.closed_loop_poles()(0);
  for (Eigen::Index i = 0; i < sf.closed_loop_poles().size(); ++i)
    if (sf.closed_loop_poles()(i).real() > designed.real() || (sf.closed_loop_poles()(i).real() == designed.real() &&
                                                               sf.closed_loop_poles()(i).imag() > 0.0))
      designed = sf.closed_loop_poles()(i);
  const std::complex<double> p_a = slow_pair(a.table), p_b = slow_pair(b.table);
  RecordProperty("slow_pole_full_state", std::to_string(p_a.real()) + " + " + std::to_string(p_a.imag()) + "j");
  RecordProperty("slow_pole_observer", std::to_string(p_b.real()) + " + " + std::to_string(p_b.imag()) + "j");
  EXPECT_LT(std::abs(p_a - designed), 0.1 * std::abs(designed)) << p_a << " against the design's " << designed;
  EXPECT_LT(std::abs(p_b - designed), 0.1 * std::abs(designed)) << p_b << " against the design's " << designed;
}

TEST(StateFeedback, ObserverWarmUpOnAMovingArm) {
  // Started on the arm still ringing after the move, the observer's first estimate has no rates: closing the loop at
  // once asks for torque peaks ten times the full-state law's (20 N m against 1.9). With a 0.1 s warm-up (observer
  // running, feedback off) the peak stays below the full-state law's (0.77 N m measured), and the vibration settles
  // within the warm-up + 50 ms of its time (0.28 s against 0.16 s). Measured: 20 ms of warm-up is too short (35 N m),
  // 50 ms still asks 8.3 N m — the strain gauge sees the higher modes weakly, so the estimate converges slower than the
  // observer's poles alone suggest.
  Scenario full = load_scenario(scenario_path("deluca_panzer_state_feedback.yaml"));
  Scenario obs = load_scenario(scenario_path("deluca_panzer_observer.yaml"));
  start_after_the_move(full);
  start_after_the_move(obs);
  for (Scenario* s : {&full, &obs}) s->simulate.duration = 3.0, s->simulate.output_rate = 1000.0;
  Scenario warm = obs;
  warm.controller.observer_warmup = 0.1;
  const SimulationResult a = simulate(full), cold = simulate(obs), b = simulate(warm);
  auto peak_torque = [](const SimulationResult& r) { return r.u().cwiseAbs().maxCoeff(); };
  RecordProperty("peak_torque_full_state", std::to_string(peak_torque(a)));
  RecordProperty("peak_torque_observer_cold", std::to_string(peak_torque(cold)));
  RecordProperty("peak_torque_observer_warm", std::to_string(peak_torque(b)));
  EXPECT_GT(peak_torque(cold), 5.0 * peak_torque(a));
  EXPECT_LT(peak_torque(b), peak_torque(a));
  const double band = 0.02 * peak_deflection(a.table);
  const double t_a = settling_time(a.table, band), t_b = settling_time(b.table, band);
  RecordProperty("settling_full_state_s", std::to_string(t_a));
  RecordProperty("settling_observer_warm_s", std::to_string(t_b));
  EXPECT_LT(t_b, t_a + 0.1 + 0.05) << "full state " << t_a << " s, observer with warm-up " << t_b << " s";
}

TEST(StateFeedback, ObserverOnATipAccelerometer) {
  // The observer of deluca_panzer_observer.yaml fed by the hub encoder and a tip accelerometer instead of the
  // strain gauge: the accelerometer reads the torque in force (D ≠ 0 in the output equation), which the observer
  // subtracts. Settling of the tip within 10 % of the full-state law's.
  Scenario full = load_scenario(scenario_path("deluca_panzer_state_feedback.yaml"));
  Scenario obs = load_scenario(scenario_path("deluca_panzer_observer.yaml"));
  SensorSpec acc;
  acc.name = "tip_acc";
  acc.kind = SensorKind::TipAcceleration;
  acc.link = 1;
  obs.sensors.push_back(acc);
  obs.controller.observer_outputs = {"hub_angle", "tip_acc"};
  const SimulationResult a = simulate(full), b = simulate(obs);
  const double t_a = tip_settling(a.table, 0.5, 0.02), t_b = tip_settling(b.table, 0.5, 0.02);
  RecordProperty("settling_accelerometer_observer_s", std::to_string(t_b));
  EXPECT_NEAR(t_b, t_a, 0.1 * t_a) << "full state " << t_a << " s, accelerometer observer " << t_b << " s";
}

TEST(StateFeedback, ZeroOrderHoldAt1kHzTracksTheContinuousLaw) {
  // The same law continuous (evaluated in the right-hand side) and sampled at 1 kHz: the deflection histories
  // agree within 10 % of their peak, and the settling times within 10 %.
  Scenario zoh = load_scenario(scenario_path("deluca_panzer_state_feedback.yaml"));
  start_after_the_move(zoh);
  zoh.simulate.duration = 3.0;
  zoh.simulate.output_rate = 200.0;
  Scenario cont = zoh;
  cont.controller.rate = 0.0;
  const SimulationResult a = simulate(cont), b = simulate(zoh);
  const double peak = peak_deflection(a.table);
  const auto& da = a.table.column("delta1_1");
  const auto& db = b.table.column("delta1_1");
  double worst = 0.0, range = 0.0;
  for (std::size_t k = 0; k < da.size(); ++k) worst = std::max(worst, std::abs(da[k] - db[k])), range = std::max(range, std::abs(da[k]));
  EXPECT_LT(worst, 0.1 * range);
  const double t_a = settling_time(a.table, 0.02 * peak), t_b = settling_time(b.table, 0.02 * peak);
  EXPECT_NEAR(t_b, t_a, 0.1 * t_a) << "continuous " << t_a << " s, 1 kHz " << t_b << " s";
}

TEST(StateFeedback, PolePlacementPureDampingAndDecentralisedGains) {
  // design: poles — the law's closed loop is where it was asked to be (to 1e-8); pure damping zeroes the δ columns
  // (K_Pδ = 0) and keeps the loop stable; on the two-link arm the decentralised gain is block-diagonal.
  const auto plant = make_plant(test::deluca_panzer(3, BasisKind::Unconstrained, 0.01));
  const Linearization lin = linearize(*plant, Eigen::VectorXd::Zero(4));
  StateFeedbackDesign d;
  d.method = FeedbackDesign::Poles;
  d.poles = damped_poles(lin.A, 0.3, 4.0);
  StateFeedback placed(d);
  placed.reset(*plant);
  EXPECT_LT(pole_miss(d.poles, placed.closed_loop_poles()), 1e-8);

  d.method = FeedbackDesign::Lqr;
  d.q_weight = Eigen::VectorXd(8);
  d.q_weight << 10.0, 1e6, 1e6, 1e6, 1e-2, 1e-2, 1e-2, 1e-2;
  d.r_weight = Eigen::VectorXd::Ones(1);
  d.pure_damping = true;
  StateFeedback damping(d);
  damping.reset(*plant);
  EXPECT_EQ(damping.gain().middleCols(1, 3).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NE(damping.gain()(0, 0), 0.0);
  EXPECT_LT(damping.closed_loop_poles().real().maxCoeff(), 0.0);

  const Scenario two = load_scenario(scenario_path("two_link_flexible_forearm.yaml"));
  const auto p2 = make_plant(two.arm);
  StateFeedbackDesign d2;
  d2.setpoint = {0.8, -0.4};
  const int nq = p2->dofs();
  d2.q_weight = Eigen::VectorXd::Constant(2 * nq, 1.0);
  d2.q_weight.head(2).setConstant(100.0);
  d2.r_weight = Eigen::VectorXd::Ones(2);
  d2.decentralised = true;
  StateFeedback dec(d2);
  dec.reset(*p2);
  const int m1 = p2->basis(0).size();
  for (int c = 0; c < nq; ++c) {
    const int owner = c < 2 ? c : (c - 2 < m1 ? 0 : 1);
    for (int j = 0; j < 2; ++j)
      if (owner != j) {
        EXPECT_EQ(dec.gain()(j, c), 0.0) << j << "," << c;
      }
  }
  EXPECT_LT(dec.closed_loop_poles().real().maxCoeff(), 0.0);
}

TEST(StateFeedback, BadDesignsAreOneLineErrorsNamingTheController) {
  const auto plant = make_plant(test::deluca_panzer(3, BasisKind::Unconstrained, 0.01));
  auto message = [&](StateFeedbackDesign d) -> std::string {
    try {
      StateFeedback c(std::move(d));
      c.reset(*plant);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  StateFeedbackDesign gain;
  gain.method = FeedbackDesign::Gain;
  gain.gain = Eigen::MatrixXd::Zero(1, 6);
  EXPECT_NE(message(gain).find("controller 'state_feedback': the gain is 1 x 6, expected 1 x 8"), std::string::npos) << message(gain);
  StateFeedbackDesign weights;
  weights.q_weight = Eigen::VectorXd::Ones(3);
  weights.r_weight = Eigen::VectorXd::Ones(1);
  EXPECT_NE(message(weights).find("controller 'state_feedback': q has 3 weights for 8 states"), std::string::npos) << message(weights);
  StateFeedbackDesign unstable = gain;
  unstable.gain = Eigen::MatrixXd::Zero(1, 8);
  unstable.gain(0, 0) = 1.0;  // positive position feedback
  EXPECT_NE(message(unstable).find("unstable"), std::string::npos) << message(unstable);

  // from YAML: wrong sizes, an observer on a channel that does not exist, an observer that cannot see the hub
  const std::string base = std::string("links:\n  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, "
                                       "hub: {inertia: 1.95e-3}, modes: {basis: unconstrained, count: 3, damping_ratio: 0.01}}\n"
                                       "payload: {mass: 0.117}\n"
                                       "sensors:\n  - {name: hub_angle, type: joint_angle, joint: 1}\n"
                                       "  - {name: strain_base, type: strain, link: 1, position: 0.02, half_thickness: 0.0005}\n");
  auto yaml_error = [&](const std::string& controller) -> std::string {
    try {
      const Scenario s = parse_scenario(base + controller, "bad.yaml");
      simulate(s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(yaml_error("controller: {type: state_feedback, q: [1, 2, 3], r: [1]}\n")
                .find("bad.yaml:7:39: controller.q: expected 8 values"),
            std::string::npos)
      << yaml_error("controller: {type: state_feedback, q: [1, 2, 3], r: [1]}\n");
  EXPECT_NE(yaml_error("controller: {type: state_feedback, design: poles, poles: [-1, -2]}\n").find("expected 8 poles"),
            std::string::npos);
  EXPECT_NE(yaml_error("controller: {type: state_feedback, rate: 1000, q: [1, 1, 1, 1, 1, 1, 1, 1], "
                       "observer: {outputs: [tip]}}\n")
                .find("'tip' is not a sensor channel of this scenario (sensors: hub_angle, strain_base)"),
            std::string::npos);
  EXPECT_NE(yaml_error("controller: {type: state_feedback, q: [1, 1, 1, 1, 1, 1, 1, 1], observer: {outputs: [hub_angle]}}\n")
                .find("an observer is sampled"),
            std::string::npos);
  const std::string blind = yaml_error("controller: {type: state_feedback, rate: 1000, q: [1, 1, 1, 1, 1, 1, 1, 1], "
                                       "observer: {outputs: [strain_base]}}\n");
  EXPECT_NE(blind.find("controller 'state_feedback': observer: "), std::string::npos) << blind;
  EXPECT_NE(blind.find("not observable"), std::string::npos) << blind;
  EXPECT_NE(yaml_error("controller: {type: state_feedback, kp: [1], q: [1, 1, 1, 1, 1, 1, 1, 1]}\n").find("kp"), std::string::npos);
}

}  // namespace
}  // namespace flexlink
