// Identification without a model (issue #14 item 4): recordings of known linear arms, the modes recovered from
// the data alone.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/ident/identify.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"
#include "support/feliu.hpp"

using namespace flexlink;
namespace fs = std::filesystem;

namespace {

// Simulates `yaml` (its input is input.csv, column tau1) under a seeded white torque held over each 2 ms sample, or
// its second difference (`blue`: a torque whose motor-angle response is spectrally flat above the first mode).
SimulationResult run_white(const std::string& name, const std::string& yaml, double duration, double amplitude, bool blue = false) {
  const fs::path dir = fs::temp_directory_path() / ("flexlink_identify_" + name);
  fs::create_directories(dir);
  CsvTable u;
  u.names = {"t", "tau1"};
  u.columns.resize(2);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> white(0.0, amplitude);
  double w1 = 0.0, w2 = 0.0;
  for (int k = 0; k <= static_cast<int>(duration * 500); ++k) {
    const double w = white(rng);
    u.columns[0].push_back(k / 500.0), u.columns[1].push_back(blue ? w - 2.0 * w1 + w2 : w);
    w2 = w1, w1 = w;
  }
  write_csv(u, (dir / "input.csv").string());
  std::ofstream((dir / "s.yaml").string()) << yaml;
  return simulate(load_scenario((dir / "s.yaml").string()));
}

Scenario written(const std::string& name) {
  return load_scenario((fs::temp_directory_path() / ("flexlink_identify_" + name) / "s.yaml").string());
}

void add_noise(std::vector<double>& y, double relative, unsigned seed) {
  double m = 0, s2 = 0;
  for (double v : y) m += v;
  m /= static_cast<double>(y.size());
  for (double v : y) s2 += (v - m) * (v - m);
  const double sd = std::sqrt(s2 / static_cast<double>(y.size()));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, relative * sd);
  for (double& v : y) v += n(rng);
}

// The orders tried and the modes found, for failure messages.
std::string describe(const Identification& id) {
  std::string s;
  for (const OrderCandidate& o : id.orders)
    s += "N=" + std::to_string(o.modes) + " held-out " + std::to_string(o.heldout) + " dBIC " + std::to_string(o.delta_bic) + (o.kept ? " kept" : "") + "; ";
  for (double a : id.real_poles) s += " real " + std::to_string(a);
  for (const IdentifiedMode& m : id.modes)
    s += " | " + std::to_string(m.frequency) + " Hz [" + std::to_string(m.frequency_low) + ", " + std::to_string(m.frequency_high) +
         "] zeta " + std::to_string(m.damping) + " [" + std::to_string(m.damping_low) + ", " + std::to_string(m.damping_high) + "]";
  return s;
}

}  // namespace

// A 3-mode arm (unconstrained basis, free hub, modal damping 0.03 / 0.02 / 0.04), white torque for 60 s at 500 Hz,
// strain gauge and tip accelerometer with 1 % noise: N = 3 is chosen among 1-5 (held-out error 74, 16.8, 1.54, 1.54,
// 1.54 for N = 1-5, where 1 is the estimate's own error), the frequencies come out within 1 % and the damping ratios
// within 20 % of the model's (asserted; found 4.053, 12.35, 22.87 Hz and ζ 0.0319, 0.0200, 0.0401), each inside its
// 95 % interval where one is given.
TEST(Identify, ThreeModeArmFromItsRecordingAlone) {
  const char* yaml = R"(name: three_modes
gravity: [0.0, 0.0]
links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 3, damping_ratio: [0.03, 0.02, 0.04]}}
payload: {mass: 0.117}
input: {type: file, file: input.csv, column: tau1, interpolation: zoh}
sensors:
  - {name: strain, type: strain, position: 0.02, half_thickness: 0.0005}
  - {name: acc, type: tip_acceleration}
simulate: {duration: 60.0, output_rate: 500}
)";
  const SimulationResult r = run_white("three", yaml, 60.0, 0.05);
  std::vector<double> u = r.table.column("tau1"), strain = r.table.column("strain"), acc = r.table.column("acc");
  add_noise(strain, 0.01, 1), add_noise(acc, 0.01, 2);
  IdentifyOptions opt;
  opt.max_modes = 5;
  opt.real_poles = 2;  // the default: the two real poles a tip accelerometer and the strain gauge need besides the modes
  const Identification id = identify(u, {strain, acc}, {"strain", "acc"}, 1.0 / 500, opt);
  RecordProperty("identified", describe(id));
  ASSERT_EQ(id.modes.size(), 3u) << describe(id);
  EXPECT_TRUE(id.orders.at(2).kept) << describe(id);  // N = 3 chosen by the held-out/BIC rule
  const OneLinkPlant plant(written("three").arm);
  const double zeta[3] = {0.03, 0.02, 0.04};
  for (int i = 0; i < 3; ++i) {
    const double f = plant.basis(0).omega(i) / (2.0 * M_PI);
    EXPECT_NEAR(id.modes[i].frequency / f, 1.0, 0.01) << "mode " << i + 1 << " at " << f << " Hz";
    EXPECT_NEAR(id.modes[i].damping / zeta[i], 1.0, 0.2) << "mode " << i + 1;
    if (std::isfinite(id.modes[i].frequency_low)) {
      EXPECT_LE(id.modes[i].frequency_low, f) << "mode " << i + 1;
      EXPECT_GE(id.modes[i].frequency_high, f) << "mode " << i + 1;
    }
  }
}

// Feliu's two-mass arm (seed 002 sect. 6, lumped): the mass angles' responses to the motor angle, (34) and (35),
// identified from a recording under a blue torque (the second difference of white noise, so that the motor angle,
// the input here, is not a random walk whose low frequencies leak over the second mode): N = 2 chosen and the poles' natural
// frequencies 6.014 and 40.0116 rad/s within 1 %. The seed's arm is undamped; 1 % modal damping is added (it does
// not move |s| = ω_n), since an undamped arm under random torque rings forever and no finite record resolves it.
TEST(Identify, FeliuTwoMassPolesFromTheMassAngles) {
  const char* yaml = R"(name: feliu_identify
gravity: [0.0, 0.0]
links:
  - length: 0.3048
    linear_density: 0.0
    flexural_rigidity: 0.020622268
    hub: {mass: 0.0, inertia: 6.2469e-4}
    point_masses:
      - {position: 0.1524, mass: 0.054884677}
      - {position: 0.3048, mass: 0.054884677}
    modes: {basis: lumped, count: 2, damping_ratio: 0.01}
joints: [{friction: {viscous: 1.37389e-3}}]
input: {type: file, file: input.csv, column: tau1, interpolation: zoh}
sensors:
  - {name: motor, type: joint_angle}
  - {name: mid, type: point_angle, position: 0.1524}
  - {name: tip, type: point_angle, position: 0.3048}
simulate: {duration: 120.0, output_rate: 500}
)";
  const SimulationResult r = run_white("feliu", yaml, 120.0, 0.02, true);
  IdentifyOptions opt;
  opt.max_modes = 4;
  opt.real_poles = 0;
  opt.direct_term = false;
  opt.f_max = 20.0;
  const Identification id = identify(r.table.column("motor"), {r.table.column("mid"), r.table.column("tip")}, {"mid", "tip"},
                                     1.0 / 500, opt);
  RecordProperty("identified", describe(id));
  ASSERT_EQ(id.modes.size(), 2u) << describe(id);
  EXPECT_TRUE(id.orders.at(1).kept) << describe(id);
  EXPECT_NEAR(2.0 * M_PI * id.modes[0].frequency / 6.014, 1.0, 0.01);
  EXPECT_NEAR(2.0 * M_PI * id.modes[1].frequency / 40.0116, 1.0, 0.01);
}

// A constant input has nothing to identify from; too few samples, a band without bins: one clear message each.
TEST(Identify, RefusesWhatCannotBeIdentified) {
  std::vector<double> u(1000, 1.0), y(1000, 0.0);
  for (int k = 0; k < 1000; ++k) y[k] = std::sin(0.1 * k);
  EXPECT_THROW(identify(u, {y}, {"y"}, 0.01), InputError);
  EXPECT_THROW(identify(std::vector<double>(10, 0.0), {std::vector<double>(10, 0.0)}, {"y"}, 0.01), InputError);
  for (int k = 0; k < 1000; ++k) u[k] = std::cos(0.37 * k * k);
  IdentifyOptions opt;
  opt.f_min = 10.0, opt.f_max = 10.5;  // one or two bins
  EXPECT_THROW(identify(u, {y}, {"y"}, 0.01, opt), InputError);
}
