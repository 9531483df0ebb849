// The nominal scenarios of data/scenarios/real against the recordings they are meant for (../shared/data/real;
// skipped without it).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"
#include "support/real_data.hpp"
#include "support/tables.hpp"

namespace flexlink {
using test::recording_of;

// asen2003-rotflex (SRV02, flexible link, hub P loop, run flexarm_K1_6), built from the lab's parameters. The link's
// stiffness EI = K_arm L/3 (the lab's lumped spring read as the cantilever's tip stiffness) puts the clamped first
// mode at 1.88 Hz; the recording rings at 1.79 Hz while the hub is stuck (3.5-7.2 s: the mean period between the
// tip deflection's upward zero crossings) — 4.8 % apart, inside the 5 % asserted, from parameters alone. The closed loop runs on the recording's
// own reference; its command follows the logged voltage to an NRMSE of 0.066 (asserted < 0.1) although the
// frictionless nominal overshoots where the real hub sticks short of the reference (0.173 against 0.087 rad): the
// mismatch the diagnosis is to name.
TEST(RealNominalScenarios, Asen2003RotflexFromTheLabsParameters) {
  const std::string path = test::source_dir() + "/data/scenarios/real/asen2003-rotflex.yaml";
  const std::string rec_path = recording_of(path);
  ASSERT_FALSE(rec_path.empty()) << "the scenario's first line names its recording";
  if (!std::filesystem::exists(rec_path)) GTEST_SKIP() << "no " << rec_path;
  const CsvTable rec = read_csv(rec_path);
  const auto& t = rec.column("t");
  const auto& d = rec.column("tip_defl");
  double mean = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > 3.5 && t[k] < 7.2) mean += d[k], ++count;
  mean /= count;
  std::vector<double> up;
  for (std::size_t k = 1; k < t.size(); ++k)
    if (t[k] > 3.5 && t[k] < 7.2 && d[k - 1] - mean < 0.0 && d[k] - mean >= 0.0) up.push_back(t[k]);
  ASSERT_GE(up.size(), 4u);
  const double measured_hz = (up.size() - 1) / (up.back() - up.front());
  const Scenario s = load_scenario(path);
  const auto plant = make_plant(s.arm);
  const double model_hz = std::sqrt(natural_frequencies_squared(*plant, Eigen::VectorXd::Zero(plant->dofs()), true)(0)) /
                          (2.0 * 3.14159265358979323846);
  RecordProperty("measured_stuck_hub_ringing_hz", std::to_string(measured_hz));
  RecordProperty("model_clamped_first_mode_hz", std::to_string(model_hz));
  EXPECT_NEAR(model_hz, measured_hz, 0.05 * measured_hz);
  const SimulationResult r = simulate(s);
  const Eigen::MatrixXd u = r.u();
  const auto& v = rec.column("v_motor");
  double e = 0.0, lo = 1e300, hi = -1e300;
  const std::size_t n = std::min<std::size_t>(v.size(), static_cast<std::size_t>(u.rows()));
  for (std::size_t k = 0; k < n; ++k) {
    e += (u(static_cast<Eigen::Index>(k), 0) - v[k]) * (u(static_cast<Eigen::Index>(k), 0) - v[k]);
    lo = std::min(lo, v[k]);
    hi = std::max(hi, v[k]);
  }
  const double nrmse = std::sqrt(e / n) / (hi - lo);
  RecordProperty("command_nrmse", std::to_string(nrmse));
  EXPECT_LT(nrmse, 0.1);
}

// Its voltage drive has no limit, so the plant between the loop's 1 kHz samples is linear and flexsim advances it by
// the exact discretisation (sim/drive_chain.hpp): equal to CVODE BDF at rtol 1e-13, atol 1e-18 within 1e-8 of each
// channel's range over its first 2 s (the sensors unrounded here: CVODE's round-off would flip a logger's digit).
TEST(RealNominalScenarios, Asen2003RotflexAdvancesExactly) {
  const std::string path = test::source_dir() + "/data/scenarios/real/asen2003-rotflex.yaml";
  if (!std::filesystem::exists(recording_of(path))) GTEST_SKIP() << "no " << recording_of(path);
  Scenario s = load_scenario(path);
  s.simulate.duration = 2.0;
  for (SensorSpec& sen : s.sensors) sen.resolution = 0.0;
  const SimulationResult exact = simulate(s);
  EXPECT_TRUE(exact.stats.exact) << exact.stats.exact_blocker;
  Scenario tight = s;
  tight.simulate.method = SimulationMethod::Cvode;
  tight.simulate.rtol = 1e-13;
  tight.simulate.atol = 1e-18;
  const SimulationResult cvode = simulate(tight);
  ASSERT_EQ(exact.table.rows(), cvode.table.rows());
  const double worst = test::worst_channel_difference(exact.table, cvode.table);
  RecordProperty("worst_relative_difference", std::to_string(worst));
  EXPECT_LT(worst, 1e-8);
}

}  // namespace flexlink
