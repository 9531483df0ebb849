// The control layer (control/controller.hpp): a user-written Controller plugged into simulate(), the built-in
// JointPd through the same interface, state feedback on linearize()'s (A, B), and the hosts' checks.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "flexlink/control/joint_pd.hpp"
#include "flexlink/control/lqr.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/run.hpp"
#include "support/arms.hpp"

namespace flexlink {
namespace {

// The PD law (6.85) written as a user would: sampled at `rate`, true joint rate, constant set point.
class MyPd : public Controller {
 public:
  MyPd(double kp, double kd, double setpoint, double rate) : kp_(kp), kd_(kd), sp_(setpoint), rate_(rate) {}
  std::string name() const override { return "my_pd"; }
  double rate() const override { return rate_; }
  ControllerReads reads() const override {
    ControllerReads r;
    r.joint_angles = r.joint_rates = true;
    return r;
  }
  void reset(const Plant&) override {}
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override {
    tau(0) = kp_ * (sp_ - m.joint_angle(0)) + kd_ * (0.0 - m.joint_rate(0)) + 0.0;
  }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<MyPd>(*this); }

 private:
  double kp_, kd_, sp_, rate_;
};

// Full-state feedback τ = u_d − K (x − x_d), x = (q, q̇), on the model's state.
class StateFeedback : public Controller {
 public:
  StateFeedback(Eigen::MatrixXd K, Eigen::VectorXd x_d, double rate) : K_(std::move(K)), x_d_(std::move(x_d)), rate_(rate) {}
  std::string name() const override { return "state_feedback"; }
  double rate() const override { return rate_; }
  ControllerReads reads() const override {
    ControllerReads r;
    r.full_state = true;
    return r;
  }
  void reset(const Plant& plant) override { x_ = Eigen::VectorXd::Zero(2 * plant.dofs()); }
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override {
    x_ << m.q, m.qd;
    tau.noalias() = -K_ * (x_ - x_d_);
  }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<StateFeedback>(*this); }

 private:
  Eigen::MatrixXd K_;
  Eigen::VectorXd x_d_, x_;
  double rate_;
};

// Reads a named sensor channel and keeps what it saw (to compare with the recorded column).
class SensorLogger : public Controller {
 public:
  explicit SensorLogger(std::string channel, double rate = 100.0) : channel_(std::move(channel)), rate_(rate) {}
  std::string name() const override { return "sensor_logger"; }
  double rate() const override { return rate_; }
  ControllerReads reads() const override {
    ControllerReads r;
    r.sensors = {channel_};
    return r;
  }
  void reset(const Plant&) override { seen.clear(); }
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override {
    seen.emplace_back(m.t, m.sensors(0));
    tau(0) = 0.05 * std::sin(20.0 * m.t);  // something to make the arm move
  }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<SensorLogger>(*this); }
  std::vector<std::pair<double, double>> seen;

 private:
  std::string channel_;
  double rate_;
};

Scenario default_like() {
  Scenario s;
  s.name = "controller_test";
  s.arm = test::deluca_panzer(3, BasisKind::Unconstrained, 0.01);
  s.controller.kind = ControllerKind::JointPd;
  s.controller.kp = {1.0};
  s.controller.kd = {0.5};
  s.controller.setpoint = {0.5};
  s.controller.rate = 1000.0;
  SensorSpec strain;
  strain.name = "strain_base";
  strain.kind = SensorKind::Strain;
  strain.position = 0.02;
  strain.half_thickness = 0.0005;
  SensorSpec acc;
  acc.name = "tip_acc";
  acc.kind = SensorKind::TipAcceleration;
  s.sensors = {strain, acc};
  s.simulate.duration = 2.0;
  return s;
}

double max_relative_difference(const CsvTable& a, const CsvTable& b) {
  EXPECT_EQ(a.names, b.names);
  double worst = 0.0;
  for (std::size_t c = 0; c < a.columns.size(); ++c) {
    double range = 0.0;
    for (double v : a.columns[c]) range = std::max(range, std::abs(v));
    for (std::size_t r = 0; r < a.rows(); ++r)
      worst = std::max(worst, std::abs(a.columns[c][r] - b.columns[c][r]) / std::max(range, 1e-300));
  }
  return worst;
}

// |w(ℓ)| of the one-link arm relative to the rigid line of joint 1, per row.
std::vector<double> tip_deflection(const CsvTable& t) {
  const auto &th = t.column("theta1"), &x = t.column("tip_x"), &y = t.column("tip_y");
  std::vector<double> w(t.rows());
  for (std::size_t k = 0; k < t.rows(); ++k) w[k] = std::abs(-x[k] * std::sin(th[k]) + y[k] * std::cos(th[k]));
  return w;
}

// The time after which |w| stays below `threshold` [m].
double settling_time(const CsvTable& t, double threshold) {
  const std::vector<double> w = tip_deflection(t);
  const auto& time = t.column("t");
  for (std::size_t k = w.size(); k-- > 0;)
    if (w[k] > threshold) return time[std::min(k + 1, w.size() - 1)];
  return 0.0;
}

TEST(Controller, UserWrittenPdEqualsTheBuiltIn) {
  const Scenario s = default_like();
  const auto plant = make_plant(s.arm);
  const SimulationResult builtin = simulate(*plant, s);  // through the scenario: make_controller → JointPd
  MyPd mine(1.0, 0.5, 0.5, 1000.0);
  const SimulationResult user = simulate(*plant, simulation_setup(s), &mine);
  const double diff = max_relative_difference(builtin.table, user.table);
  EXPECT_LE(diff, 1e-12) << "user PD vs built-in, relative to each channel's range";
  RecordProperty("max_relative_difference", std::to_string(diff));
  // continuous too
  Scenario c = s;
  c.controller.rate = 0.0;
  MyPd mine_c(1.0, 0.5, 0.5, 0.0);
  EXPECT_LE(max_relative_difference(simulate(*plant, c).table, simulate(*plant, simulation_setup(c), &mine_c).table), 1e-12);
}

TEST(Controller, TypedResultsAreTheTable) {
  const Scenario s = default_like();
  const auto plant = make_plant(s.arm);
  const SimulationResult r = simulate(*plant, s);
  ASSERT_EQ(r.t().size(), static_cast<Eigen::Index>(r.table.rows()));
  EXPECT_EQ(r.q().cols(), 4);
  EXPECT_EQ(r.q()(7, 0), r.table.column("theta1")[7]);
  EXPECT_EQ(r.q()(7, 3), r.table.column("delta1_3")[7]);
  EXPECT_EQ(r.qd()(9, 2), r.table.column("ddelta1_2")[9]);
  EXPECT_EQ(r.u()(11, 0), r.table.column("tau1")[11]);
  ASSERT_EQ(r.sensors().cols(), 2);
  EXPECT_EQ(r.sensors()(13, 1), r.table.column("tip_acc")[13]);
}

TEST(Controller, StateFeedbackOnTheLinearisationDampsFiveTimesFasterThanThePd) {
  // A De Luca-Panzer move of 0.5 rad in 1 s by the rigid bang-bang torque (level 4JΔθ/T², J = J_h + ρℓ³/3 +
  // M_pℓ²) leaves the arm vibrating (1 % modal damping); from that state the default scenario's joint PD
  // (kp 1, kd 0.5: the quickest here of kp ∈ {1, 5, 20, 50} × kd ∈ {0.5, 2}) and an LQR on linearize()'s (A, B)
  // about the target (Q = diag(10, 1e6·I, 1e-2·I), R = 1; control/lqr.hpp), both
  // sampled at 1 kHz, regulate the hub at 0.5 rad. Settling: the tip vibration stays within 2 % of its peak
  // under the PD. Measured: PD 1.16 s, LQR 0.16 s (peak torque 1.87 N m against the move's 0.80 N m).
  Scenario s = default_like();
  s.sensors.clear();
  s.simulate.output_rate = 200.0;
  const auto plant = make_plant(s.arm);
  const double J = 1.95e-3 + 2.975 * std::pow(0.7, 3) / 3.0 + 0.117 * 0.49, level = 4.0 * J * 0.5;
  Scenario move = s;
  move.controller = ControllerSpec{};
  move.input.kind = InputKind::Function;
  move.input.function = [level](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = t < 0.5 ? level : (t < 1.0 ? -level : 0.0); };
  move.input.function_breakpoints = {0.5, 1.0};
  move.input.function_piecewise_constant = true;
  move.simulate.duration = 1.0;
  const SimulationResult moved = simulate(*plant, move);
  const Eigen::RowVectorXd q_end = moved.q().bottomRows(1), qd_end = moved.qd().bottomRows(1);
  Scenario after = s;
  after.initial.theta = {q_end(0)};
  after.initial.theta_dot = {qd_end(0)};
  after.initial.delta = {q_end(1), q_end(2), q_end(3)};
  after.initial.delta_dot = {qd_end(1), qd_end(2), qd_end(3)};
  after.simulate.duration = 8.0;
  const SimulationResult pd = simulate(*plant, after);

  Eigen::VectorXd theta(1);
  theta << 0.5;
  const Linearization lin = linearize(*plant, static_equilibrium(*plant, theta));
  const Eigen::Index nx = lin.A.rows();
  Eigen::VectorXd weights(nx);
  weights << 10.0, 1e6, 1e6, 1e6, 1e-2, 1e-2, 1e-2, 1e-2;  // θ, δ1..3, then the rates
  const Eigen::MatrixXd K = -lqr(lin.A, lin.B, weights.asDiagonal(), Eigen::MatrixXd::Identity(1, 1));  // τ = −K x
  Eigen::VectorXd x_d = Eigen::VectorXd::Zero(nx);
  x_d.head(4) = lin.q_d;
  StateFeedback lqr_law(K, x_d, 1000.0);
  const SimulationResult fb = simulate(*plant, simulation_setup(after), &lqr_law);

  const std::vector<double> w_pd = tip_deflection(pd.table);
  const double band = 0.02 * *std::max_element(w_pd.begin(), w_pd.end());
  const double t_pd = settling_time(pd.table, band), t_fb = settling_time(fb.table, band);
  RecordProperty("settling_pd_s", std::to_string(t_pd));
  RecordProperty("settling_state_feedback_s", std::to_string(t_fb));
  EXPECT_GT(t_fb, 0.0);
  EXPECT_GE(t_pd, 5.0 * t_fb) << "PD " << t_pd << " s, state feedback " << t_fb << " s";
  EXPECT_LT(t_pd, after.simulate.duration - 1.0) << "the PD settles within the run (else the ratio is a lower bound only)";
  // the hub weight is light (10): its slow pole leaves 2.3e-5 rad after 8 s
  EXPECT_NEAR(fb.table.column("theta1").back(), 0.5, 1e-4) << "the state feedback reaches the target";
}

TEST(Controller, ReadsTheScenariosSensorsAsRecorded) {
  Scenario s = default_like();
  s.controller = ControllerSpec{};
  s.simulate.output_rate = 100.0;
  for (const char* channel : {"strain_base", "tip_acc"}) {
    SensorLogger logger(channel);
    const SimulationResult r = simulate(*make_plant(s.arm), simulation_setup(s), &logger);
    const auto& col = r.table.column(channel);
    ASSERT_EQ(logger.seen.size(), col.size()) << channel;
    for (std::size_t k = 0; k < col.size(); ++k) ASSERT_EQ(logger.seen[k].second, col[k]) << channel << " row " << k;
  }
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(Controller, BadControllersAreOneLineErrorsNamingThem) {
  Scenario s = default_like();
  s.simulate.duration = 0.1;
  const auto plant = make_plant(s.arm);
  const SimulationSetup setup = simulation_setup(s);
  SensorLogger unmeasured("tip_strain");
  EXPECT_EQ(message_of([&] { simulate(*plant, setup, &unmeasured); }),
            "controller 'sensor_logger': reads sensor 'tip_strain', which the scenario does not measure (sensors: "
            "strain_base, tip_acc)");
  SensorLogger continuous_acc("tip_acc", 0.0);
  EXPECT_NE(message_of([&] { simulate(*plant, setup, &continuous_acc); }).find("controller 'sensor_logger': a continuous law cannot read"),
            std::string::npos);
  MyPd negative(1.0, 0.5, 0.5, -100.0);
  EXPECT_EQ(message_of([&] { simulate(*plant, setup, &negative); }).rfind("controller 'my_pd': a sampled controller needs a rate > 0 Hz", 0), 0u);
  MyPd nan_rate(1.0, 0.5, 0.5, std::nan(""));
  EXPECT_EQ(message_of([&] { simulate(*plant, setup, &nan_rate); }).rfind("controller 'my_pd': a sampled controller", 0), 0u);
  JointPdGains g;
  g.kp = {1.0, 2.0, 3.0};
  g.kd = {0.5};
  JointPd wrong_size(g);
  EXPECT_EQ(message_of([&] { simulate(*plant, setup, &wrong_size); }), "controller 'joint_pd': kp has 3 values for 1 joint");
  g.kp = {1.0};
  g.rate = -1.0;
  EXPECT_EQ(message_of([&] { JointPd{g}; }).rfind("controller 'joint_pd': rate must be > 0 Hz", 0), 0u);
  g.rate = 0.0;
  g.backward_difference = true;
  EXPECT_EQ(message_of([&] { JointPd{g}; }), "controller 'joint_pd': backward_difference needs a sampled controller (rate > 0)");
  // a real arm (the truth plant) does not give the model's state to a state-feedback law
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(1, 8);
  StateFeedback fb(K, Eigen::VectorXd::Zero(8), 100.0);
  EXPECT_EQ(message_of([&] { check_controller(fb, {"strain_base"}, false); }),
            "controller 'state_feedback': reads the full model state, which this arm does not measure");
}

TEST(Controller, ClonesKeepTheirOwnMemory) {
  JointPdGains g;
  g.kp = {2.0};
  g.kd = {1.0};
  g.rate = 100.0;
  g.backward_difference = true;
  JointPd a(g);
  const auto plant = make_plant(test::deluca_panzer());
  a.reset(*plant);
  Measurement m;
  size_measurement(a, *plant, m);
  Eigen::VectorXd tau(1);
  m.joint_angle(0) = 0.1;
  a.update(m, tau);  // first sample: rate 0
  EXPECT_DOUBLE_EQ(tau(0), -0.2);
  std::unique_ptr<Controller> b = a.clone();  // carries a's previous angle
  b->reset(*plant);                           // … until reset
  m.joint_angle(0) = 0.2;
  a.update(m, tau);  // (0.2 − 0.1)·100 = 10 rad/s
  EXPECT_DOUBLE_EQ(tau(0), -0.4 - 10.0);
  b->update(m, tau);  // its first sample
  EXPECT_DOUBLE_EQ(tau(0), -0.4);
}


TEST(Controller, TorqueLimitSaturatesTheCommandAndIsReported) {
  // The default-like PD (kp 1, kd 0.5) asks 0.5 N m at t = 0 for the 0.5 rad step; a 0.2 N m limit clips it. Every
  // recorded τ is within the limit, the rows where the demand exceeded it are counted, and the summary says so;
  // a limit never reached leaves the run byte-identical to one without.
  Scenario s = default_like();
  s.sensors.clear();
  s.simulate.output_rate = 1000.0;
  const auto plant = make_plant(s.arm);
  const SimulationResult free = simulate(*plant, s);
  s.simulate.torque_limit = {0.2};
  const SimulationResult clipped = simulate(*plant, s);
  const auto& tau = clipped.table.column("tau1");
  EXPECT_LE(*std::max_element(tau.begin(), tau.end()), 0.2);
  EXPECT_GT(clipped.stats.saturated_rows, 10);
  EXPECT_GE(clipped.stats.peak_demand, 0.5);  // kp × 0.5 rad at t = 0, more when the hub swings back (kd θ̇)
  const std::string summary = simulation_summary(*plant, s, clipped, "");
  EXPECT_NE(summary.find("torque limit 0.2 N m HIT on " + std::to_string(clipped.stats.saturated_rows) + " of 2001 rows (peak demand 0.6"),
            std::string::npos) << summary;
  s.simulate.torque_limit = {10.0};
  const SimulationResult roomy = simulate(*plant, s);
  EXPECT_EQ(roomy.stats.saturated_rows, 0);
  EXPECT_EQ(max_relative_difference(roomy.table, free.table), 0.0);
  s.simulate.torque_limit = {-1.0};
  EXPECT_EQ(message_of([&] { simulate(*plant, s); }), "simulate.torque_limit: every limit must be > 0 N m");
}

TEST(Controller, MeasurementNoiseReachesTheSampledLawWithItsSigma) {
  // Encoder noise σ = 1e-3 rad on the PD sampled at 1 kHz: the commanded torque differs from the noise-free run by
  // kp·n_k (plus the small change of the state it causes), so its standard deviation is kp σ = 1e-3 N m within 10 %;
  // the same seed repeats the run exactly, another seed does not. A continuous law cannot take per-sample noise.
  Scenario s = default_like();
  s.sensors.clear();
  s.simulate.output_rate = 1000.0;
  s.simulate.duration = 1.0;
  const auto plant = make_plant(s.arm);
  const SimulationResult clean = simulate(*plant, s);
  s.simulate.noise_joint_angle = 1e-3;
  s.simulate.noise_seed = 7;
  const SimulationResult noisy = simulate(*plant, s), again = simulate(*plant, s);
  EXPECT_EQ(noisy.stats.noisy_samples, 1001);
  const auto &a = clean.table.column("tau1"), &b = noisy.table.column("tau1");
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) sum += b[k] - a[k], sum2 += (b[k] - a[k]) * (b[k] - a[k]);
  const double n = static_cast<double>(a.size()), sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sd, 1e-3, 1e-4);
  EXPECT_EQ(max_relative_difference(noisy.table, again.table), 0.0);
  s.simulate.noise_seed = 8;
  EXPECT_GT(max_relative_difference(simulate(*plant, s).table, noisy.table), 0.0);
  EXPECT_NE(simulation_summary(*plant, s, noisy, "").find("measurement noise on 1001 controller samples"), std::string::npos);
  s.controller.rate = 0.0;
  EXPECT_EQ(message_of([&] { simulate(*plant, s); }).rfind("simulate.measurement_noise: controller 'joint_pd' is continuous", 0), 0u);
}

TEST(Controller, SaturationAndNoiseFromYaml) {
  const std::string arm = "links:\n  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3}, "
                          "modes: {basis: unconstrained, count: 2}}\nsensors:\n  - {name: strain_base, type: strain, link: 1, position: 0.02, "
                          "half_thickness: 0.0005}\ncontroller: {type: joint_pd, kp: 1, kd: 0.5, setpoint: 0.5, rate: 100}\n";
  const Scenario s = parse_scenario(arm + "simulate: {torque_limit: 0.3, measurement_noise: {joint_angle: 1.0e-4, "
                                          "joint_rate: 2.0e-3, sensors: {strain_base: 1.0e-7}, seed: 5}}\n");
  EXPECT_EQ(s.simulate.torque_limit, std::vector<double>{0.3});
  EXPECT_EQ(s.simulate.noise_joint_angle, 1e-4);
  EXPECT_EQ(s.simulate.noise_joint_rate, 2e-3);
  ASSERT_EQ(s.simulate.noise_sensors.size(), 1u);
  EXPECT_EQ(s.simulate.noise_sensors[0].first, "strain_base");
  EXPECT_EQ(s.simulate.noise_seed, 5u);
  EXPECT_EQ(message_of([&] { parse_scenario(arm + "simulate: {measurement_noise: {sensors: {tip: 1}}}\n", "n.yaml"); })
                .rfind("n.yaml:6:42: simulate.measurement_noise.sensors.tip: unknown key (allowed here: strain_base)", 0),
            0u)
      << message_of([&] { parse_scenario(arm + "simulate: {measurement_noise: {sensors: {tip: 1}}}\n", "n.yaml"); });
  EXPECT_EQ(message_of([&] { parse_scenario(arm + "simulate: {torque_limit: [0.1, 0.2]}\n", "n.yaml"); })
                .rfind("n.yaml:6:26: simulate.torque_limit: expected 1 value (one per joint), got 2", 0),
            0u)
      << message_of([&] { parse_scenario(arm + "simulate: {torque_limit: [0.1, 0.2]}\n", "n.yaml"); });
}

}  // namespace
}  // namespace flexlink
