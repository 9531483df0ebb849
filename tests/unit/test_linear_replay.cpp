// The diagnosis' exact zero-order-hold replay (src/linear_replay.hpp) equals CVODE (simulate()) on the same
// scenario, with every linear drive effect on, and refuses the nonlinear models.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../../src/ident/detail/linear_replay.hpp"
#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {
// A 2 s recording at 500 Hz of a rough torque (the replay's worst case: a new value every sample).
Recording recording(const Scenario& s) {
  CsvTable t;
  t.names = {"t", "tau1"};
  t.columns.resize(2);
  for (int k = 0; k <= 1000; ++k) {
    t.columns[0].push_back(k / 500.0);
    t.columns[1].push_back(0.1 * std::sin(2 * M_PI * 1.3 * k / 500.0) + 0.02 * std::sin(1.7 * k * k));
  }
  for (const std::string& c : sensor_columns(s.sensors)) {
    t.names.push_back(c);
    t.columns.emplace_back(t.columns[0].size(), 0.0);
  }
  const std::string path = (std::filesystem::temp_directory_path() / "flexlink_linear_replay.csv").string();
  write_csv(t, path);
  return load_recording(path, s);
}

Scenario arm_with(void (*setup)(Scenario&)) {
  Scenario s;
  s.name = "linear_replay";
  s.arm = test::deluca_panzer(3, BasisKind::Unconstrained, 0.01);
  s.arm.joints[0].friction.viscous = 0.003;
  s.input.columns = {"tau1"};
  s.sensors = {{"hub", SensorKind::JointAngle, 1, 1, 0.0, 0.0},
               {"strain", SensorKind::Strain, 1, 1, 0.02, 5e-4},
               {"acc", SensorKind::TipAcceleration, 1, 1, 0.0, 0.0},
               {"tip", SensorKind::TipPosition, 1, 1, 0.0, 0.0}};
  s.sensors[0].gain = 1.03;
  s.sensors[1].bias = 1e-6;
  setup(s);
  return s;
}

// max |fast − CVODE| over each channel relative to the channel's range
void expect_equal_to_cvode(const Scenario& s, double tol) {
  const Recording rec = recording(s);
  const auto lin = detail::LinearReplay::make(s, rec);
  ASSERT_TRUE(lin);
  std::vector<std::vector<double>> fast(rec.channel_names.size(), std::vector<double>(rec.samples()));
  lin->run(0, rec.samples(), {0.0}, {}, {}, {}, fast);
  Scenario r = replay_scenario(s, rec, ReplayMode::OpenLoop);
  r.simulate.rtol = 1e-11;
  r.simulate.atol = 1e-13;
  r.simulate.integrator = Integrator::CvodeBdf;
  const SimulationResult sim = simulate(r);
  for (std::size_t c = 0; c < rec.channel_names.size(); ++c) {
    const auto& v = sim.table.column(rec.channel_names[c]);
    ASSERT_EQ(v.size(), fast[c].size());
    double lo = 1e300, hi = -1e300, worst = 0.0;
    for (std::size_t k = 0; k < v.size(); ++k) lo = std::min(lo, v[k]), hi = std::max(hi, v[k]), worst = std::max(worst, std::abs(v[k] - fast[c][k]));
    EXPECT_LT(worst, tol * (hi - lo)) << rec.channel_names[c];
  }
}
}  // namespace

// Plain arm (modal damping, viscous friction, sensor gain and bias): 1e-7 of each channel's range.
TEST(LinearReplay, EqualsCvodePlain) { expect_equal_to_cvode(arm_with([](Scenario&) {}), 1e-7); }

// With a lag, a delay of 3.4 samples (fractional: two sub-steps per sample) and a gearbox spring to a motor.
TEST(LinearReplay, EqualsCvodeWithDrive) {
  expect_equal_to_cvode(arm_with([](Scenario& s) {
                          ActuatorSpec& a = s.arm.joints[0].actuator;
                          a.lag = 0.004;
                          a.delay = 3.4 / 500.0;
                          a.joint_stiffness = 30.0;
                          a.motor_inertia = 4e-4;
                        }),
                        1e-7);
}

// Nonlinear models are refused (CVODE replays them): Coulomb friction, dead zone, backlash, gravity,
// geometric stiffening, a PD whose period is neither a multiple nor a fraction of the sample period.
TEST(LinearReplay, RefusesNonlinearModels) {
  const Scenario base = arm_with([](Scenario&) {});
  const Recording rec = recording(base);
  EXPECT_TRUE(detail::LinearReplay::make(base, rec));
  std::vector<Scenario> bad(7, base);
  bad[0].arm.joints[0].friction.coulomb = 0.01;
  bad[1].arm.joints[0].actuator.dead_zone = 0.01;
  bad[2].arm.joints[0].actuator.joint_stiffness = 30.0, bad[2].arm.joints[0].actuator.motor_inertia = 1e-4,
  bad[2].arm.joints[0].actuator.backlash = 1e-3;
  bad[3].arm.gravity = Eigen::Vector2d(0.0, -9.81);
  bad[4].arm.geometric_stiffening = true;
  bad[5].controller.kind = ControllerKind::JointPd;  // sampled off the recording's grid (500 Hz): 1.5 samples a period
  bad[5].controller.kp = bad[5].controller.kd = {1.0};
  bad[5].controller.rate = 1000.0 / 3.0;
  bad[6] = bad[5];
  bad[6].controller.rate = 0.0;  // continuous-time law
  for (const Scenario& s : bad) EXPECT_FALSE(detail::LinearReplay::make(s, rec));
}

// Closed loop: a digital PD (backward-difference rate on the calibrated encoder) at the recording's rate, at half
// of it (a sample every second recording sample) and at twice it (two sub-steps a sample), with a lag and a
// gearbox spring; sensors and the PD's torque equal CVODE's to 1e-6 of their ranges (the tip acceleration's
// high-frequency content is where CVODE at rtol 1e-11 differs most, 2e-7).
class LinearReplayClosedLoop : public ::testing::TestWithParam<double> {};
TEST_P(LinearReplayClosedLoop, PdEqualsCvode) {
  Scenario s = arm_with([](Scenario& x) {
    x.arm.joints[0].actuator.lag = 0.004;
    x.arm.joints[0].actuator.joint_stiffness = 200.0;
    x.arm.joints[0].actuator.motor_inertia = 2e-3;
    x.controller.kind = ControllerKind::JointPd;
    x.controller.kp = {0.5};
    x.controller.kd = {0.05};
    x.controller.setpoint = {0.5};
    x.controller.rate_from_encoder = true;
  });
  s.controller.rate = GetParam();
  const Recording rec = recording(s);
  Scenario r = replay_scenario(s, rec, ReplayMode::ClosedLoop);
  const auto lin = detail::LinearReplay::make(r, rec);
  ASSERT_TRUE(lin);
  std::vector<std::vector<double>> fast(rec.channel_names.size() + 1, std::vector<double>(rec.samples()));
  lin->run(0, rec.samples(), {0.0}, {}, {}, {}, fast);
  r.simulate.rtol = 1e-11;
  r.simulate.atol = 1e-13;
  r.simulate.integrator = Integrator::CvodeBdf;
  const SimulationResult sim = simulate(r);
  std::vector<std::string> names = rec.channel_names;
  names.push_back("tau1");
  EXPECT_LT(std::abs(sim.table.column("hub").back()), 1.0);  // a stable loop (the overshoot settles)
  for (std::size_t c = 0; c < names.size(); ++c) {
    const auto& v = sim.table.column(names[c]);
    double lo = 1e300, hi = -1e300, worst = 0.0;
    for (std::size_t k = 0; k < v.size(); ++k) lo = std::min(lo, v[k]), hi = std::max(hi, v[k]), worst = std::max(worst, std::abs(v[k] - fast[c][k]));
    RecordProperty("worst_" + names[c], std::to_string(worst / (hi - lo)));
    EXPECT_LT(worst, 1e-6 * (hi - lo)) << names[c];
  }
}
INSTANTIATE_TEST_SUITE_P(PdRates, LinearReplayClosedLoop, ::testing::Values(500.0, 250.0, 1000.0),
                         [](const ::testing::TestParamInfo<double>& i) { return "at" + std::to_string(static_cast<int>(i.param)) + "Hz"; });

// Multiple shooting's segment state: on noise-free data of the model itself (the rough torque, from rest), the
// least-squares start state at sample 500 from the segment's first 125 samples is the state the replay from
// rest passes through (δ, δ̇ to 1e-7 of their size), and replaying the segment from it reproduces every
// channel to 1e-7 of its range — the accelerometer's velocity products included (two Gauss-Newton steps).
TEST(LinearReplay, SegmentStartStateByLeastSquares) {
  const Scenario s = arm_with([](Scenario& sc) { sc.sensors.pop_back(); });  // hub, strain, acc
  const Recording rec = recording(s);
  const auto lin = detail::LinearReplay::make(s, rec);
  ASSERT_TRUE(lin);
  const std::size_t N = rec.samples(), first = 500, C = 3;
  std::vector<std::vector<double>> truth(C, std::vector<double>(N)), seg = truth;
  std::vector<double> d_true, dd_true;
  lin->run(0, N, {0.0}, {}, {}, {}, truth);
  lin->run(0, first + 1, {0.0}, {}, {}, {}, seg, &d_true, &dd_true);
  std::vector<char> use(N, 0);
  for (std::size_t k = first; k < first + 125; ++k) use[k] = 1;
  std::vector<double> w;
  for (std::size_t c = 0; c < C; ++c) {
    double m = 0, v = 0;
    for (double x : truth[c]) m += x / N;
    for (double x : truth[c]) v += (x - m) * (x - m);
    w.push_back(1.0 / v);
  }
  const Eigen::VectorXd x0 = lin->estimate_start(first, N, truth, w, use);
  const int nq = lin->dofs();
  ASSERT_EQ(x0.size(), 2 * nq);
  for (int i = 1; i < nq; ++i) {
    EXPECT_NEAR(x0(i), d_true[i - 1], 1e-7 * std::abs(d_true[i - 1]) + 1e-15) << "delta " << i;
    EXPECT_NEAR(x0(nq + i), dd_true[i - 1], 1e-7 * std::abs(dd_true[i - 1]) + 1e-13) << "delta_dot " << i;
  }
  const std::vector<double> d(x0.data() + 1, x0.data() + nq), dd(x0.data() + nq + 1, x0.data() + 2 * nq);
  lin->run(first, N, {x0(0)}, {x0(nq)}, d, dd, seg);
  for (std::size_t c = 0; c < C; ++c) {
    double lo = 1e300, hi = -1e300, worst = 0.0;
    for (std::size_t k = first + 1; k < N; ++k)
      lo = std::min(lo, truth[c][k]), hi = std::max(hi, truth[c][k]), worst = std::max(worst, std::abs(seg[c][k] - truth[c][k]));
    EXPECT_LT(worst, 1e-7 * (hi - lo)) << rec.channel_names[c];
  }
}
