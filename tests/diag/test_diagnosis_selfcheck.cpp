// flexdiag's pipeline on recordings made by the modal model itself plus seeded sensor noise — a check of
// the machinery (fit, selection, fitted.yaml), not the proof against the independent truth plant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include "flexlink/error.hpp"
#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/ident/report.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"

using namespace flexlink;
namespace fs = std::filesystem;

namespace {
const char* kNominal = R"(name: selfcheck
gravity: [0.0, 0.0]
links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 2, damping_ratio: 0.01}}
payload: {mass: 0.117}
joints: [{friction: {viscous: 0.002}}]
input: {type: file, file: input.csv, column: tau1}
sensors:
  - {name: hub_angle, type: joint_angle}
  - {name: strain_base, type: strain, position: 0.02, half_thickness: 0.0005}
simulate: {duration: 4.0, output_rate: 500}
)";

struct Case {
  fs::path dir;
  Scenario nominal;
  Recording rec;
};

// Writes the input, simulates `truth` (nominal + an effect), adds 0.5 % noise, reads it back as a recording.
Case make_case(const std::string& name, void (*effect)(Scenario&)) {
  Case c;
  c.dir = fs::temp_directory_path() / ("flexlink_selfcheck_" + name);
  fs::create_directories(c.dir);
  CsvTable u;
  u.names = {"t", "tau1"};
  u.columns.resize(2);
  for (int k = 0; k <= 2000; ++k) {
    const double t = k / 500.0;
    u.columns[0].push_back(t);
    u.columns[1].push_back(0.15 * std::sin(2 * M_PI * 0.5 * t) + 0.05 * std::sin(2 * M_PI * 2.3 * t));
  }
  write_csv(u, (c.dir / "input.csv").string());
  std::ofstream((c.dir / "nominal.yaml").string()) << kNominal;
  c.nominal = load_scenario((c.dir / "nominal.yaml").string());
  Scenario truth = c.nominal;
  effect(truth);
  const SimulationResult r = simulate(truth);
  CsvTable rec;
  rec.names = {"t", "tau1", "hub_angle", "strain_base"};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (const std::string& n : rec.names) rec.columns.push_back(r.table.column(n));
  for (std::size_t ch = 2; ch < 4; ++ch) {
    double m = 0, s2 = 0;
    for (double v : rec.columns[ch]) m += v;
    m /= rec.columns[ch].size();
    for (double v : rec.columns[ch]) s2 += (v - m) * (v - m);
    const double sd = std::sqrt(s2 / rec.columns[ch].size());
    for (double& v : rec.columns[ch]) v += 0.005 * sd * noise(rng);
  }
  write_csv(rec, (c.dir / "rec.csv").string());
  c.rec = load_recording((c.dir / "rec.csv").string(), c.nominal);
  return c;
}
}  // namespace

// Coulomb friction 0.004 N m hidden: named first, its torque within 10 % and inside its 95 % interval, held-out
// NRMSE down by ≥ 30 %; fitted.yaml replayed by simulate() gives the fitted curves back (1e-6 of each channel's range).
TEST(DiagnosisSelfCheck, FindsCoulombFrictionAndFittedYamlReproducesIt) {
  const Case c = make_case("coulomb", [](Scenario& s) {
    s.arm.joints[0].friction.coulomb = 0.004;
    s.arm.joints[0].friction.coulomb_velocity = 0.01;
  });
  DiagnosisOptions opt;
  opt.replay = ReplayMode::OpenLoop;
  const Diagnosis d = diagnose(c.nominal, c.rec, opt);
  ASSERT_EQ(d.verdict, "missing: coulomb_friction");
  EXPECT_NEAR(d.selected[0].values[0][0], 0.004, 0.1 * 0.004);
  EXPECT_LT(d.selected[0].heldout_after, 0.7 * d.selected[0].heldout_before);
  // its 95 % interval (batch means over 20 time batches, Student's t) contains the concealed 0.004 N m and is not
  // degenerate; verdict_line prints it
  const auto [lo, hi] = d.selected[0].interval[0][0];
  EXPECT_LT(lo, 0.004);
  EXPECT_GT(hi, 0.004);
  EXPECT_GT(hi - lo, 1e-3 * 0.004);  // not the white-noise σ of a cost that rounding made a staircase
  EXPECT_NE(verdict_line(d).find(", 95 % "), std::string::npos) << verdict_line(d);
  write_diagnosis((c.dir / "out").string(), d, c.nominal, c.rec);
  const Scenario fitted = load_scenario((c.dir / "out" / "fitted.yaml").string());
  const SimulationResult r = simulate(fitted);
  for (std::size_t ch = 0; ch < d.channels.size(); ++ch) {
    const auto& v = r.table.column(d.channels[ch]);
    ASSERT_EQ(v.size(), d.fitted[ch].size());
    double lo = 1e300, hi = -1e300, worst = 0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      lo = std::min(lo, v[k]), hi = std::max(hi, v[k]);
      worst = std::max(worst, std::abs(v[k] - d.fitted[ch][k]));
    }
    EXPECT_LT(worst, 1e-6 * (hi - lo)) << d.channels[ch];
  }
}

// The recording the nominal model made itself (noise only): verdict "nothing missing". The progress: one line
// per candidate, each ending "[k/N, T s, about R s left]" with k counting 1..N, T not decreasing, R = 0 at the end.
TEST(DiagnosisSelfCheck, CleanRecordingNothingMissing) {
  const Case c = make_case("clean", [](Scenario&) {});
  DiagnosisOptions opt;
  opt.replay = ReplayMode::OpenLoop;
  std::vector<std::string> lines;
  opt.progress = [&](const std::string& line) { lines.push_back(line); };
  const Diagnosis d = diagnose(c.nominal, c.rec, opt);
  EXPECT_EQ(d.verdict, "nothing missing");
  ASSERT_EQ(lines.size(), d.candidates.size());
  const std::regex tail(R"(\[(\d+)/(\d+), ([0-9.e+]+) s, about ([0-9.e+]+) s left\]$)");
  double last_t = 0.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::smatch m;
    ASSERT_TRUE(std::regex_search(lines[i], m, tail)) << lines[i];
    EXPECT_EQ(std::stoul(m[1]), i + 1) << lines[i];
    EXPECT_EQ(std::stoul(m[2]), lines.size()) << lines[i];
    EXPECT_GE(std::stod(m[3]), last_t) << lines[i];
    last_t = std::stod(m[3]);
    if (i + 1 == lines.size()) {
      EXPECT_EQ(std::stod(m[4]), 0.0) << lines[i];
    }
  }
}

// A strain gauge wired the other way round (the recording's channel is −1 × the model's): named sensor_gain
// with a negative gain, −1 within 1 % and inside its 95 % interval.
TEST(DiagnosisSelfCheck, AReversedStrainGaugeIsANegativeGain) {
  const Case c = make_case("reversed_gauge", [](Scenario& s) { s.sensors[1].gain = -1.0; });
  DiagnosisOptions opt;
  opt.replay = ReplayMode::OpenLoop;
  const Diagnosis d = diagnose(c.nominal, c.rec, opt);
  ASSERT_EQ(d.verdict, "missing: sensor_gain") << verdict_line(d);
  EXPECT_EQ(d.selected[0].effects[0].sensor, "strain_base");
  EXPECT_NEAR(d.selected[0].values[0][0], -1.0, 0.01);
  EXPECT_LT(d.selected[0].interval[0][0].first, -1.0);
  EXPECT_GT(d.selected[0].interval[0][0].second, -1.0);
}

// EI twice the nominal lies beyond stiffness_error's search (0.5-1.5): the fit ends at the bound and is reported
// as such, never as a finding.
TEST(DiagnosisSelfCheck, AFitThatEndsAtABoundIsNotAFinding) {
  const Case c = make_case("stiff", [](Scenario& s) { s.arm.links[0].flexural_rigidity *= 2.0; });
  DiagnosisOptions opt;
  opt.replay = ReplayMode::OpenLoop;
  const Diagnosis d = diagnose(c.nominal, c.rec, opt);
  bool seen = false;
  for (const CandidateFit& f : d.candidates) {
    if (f.effects.size() != 1 || f.effects[0].kind != EffectKind::StiffnessError) continue;
    seen = true;
    EXPECT_DOUBLE_EQ(f.values[0][0], 1.5);
    ASSERT_EQ(f.at_bound[0].size(), 1u);
    EXPECT_TRUE(f.at_bound[0][0]);
    EXPECT_FALSE(f.significant);
    EXPECT_NE(f.evidence.find("ended at a bound of its search"), std::string::npos) << f.evidence;
  }
  EXPECT_TRUE(seen);
  EXPECT_NE(d.verdict, "missing: stiffness_error");
}

// A replay predicts a sensor's mean reading: the model's channels are not rounded to the sensors' resolution
// (rounding would make the fit's cost a staircase in every parameter).
TEST(DiagnosisSelfCheck, TheReplayDoesNotRoundToTheResolution) {
  Case c = make_case("resolution", [](Scenario&) {});
  c.nominal.sensors[1].resolution = 1e-3;  // coarser than the whole strain signal
  const Scenario s = replay_scenario(c.nominal, c.rec, ReplayMode::OpenLoop);
  for (const SensorSpec& sen : s.sensors) EXPECT_EQ(sen.resolution, 0.0) << sen.name;
}

// A channel with no spread (a dead sensor, or one overwritten with a constant) cannot be compared: refused with
// the column named, before anything is fitted.
TEST(DiagnosisSelfCheck, AConstantChannelIsRefused) {
  Case c = make_case("constant", [](Scenario&) {});
  std::fill(c.rec.channels[1].begin(), c.rec.channels[1].end(), 1e-3);
  try {
    diagnose(c.nominal, c.rec);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("column 'strain_base' is constant"), std::string::npos) << e.what();
  }
}
