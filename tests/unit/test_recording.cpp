// Recordings for the diagnosis: strict reading with row/column errors, missing samples counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "flexlink/error.hpp"
#include "flexlink/ident/recording.hpp"
#include "support/feliu.hpp"

using namespace flexlink;
namespace fs = std::filesystem;

namespace {
Scenario scenario_with_sensors() {
  Scenario s;
  s.input.kind = InputKind::File;
  s.input.columns = {"tau"};
  s.sensors = {{"theta", SensorKind::JointAngle, 1, 1, 0, 0}, {"tip", SensorKind::TipPosition, 1, 1, 0, 0}};
  return s;
}
std::string write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("flexlink_rec_" + name + ".csv");
  std::ofstream(p) << text;
  return p.string();
}
std::string rows(int n, double dt = 1e-3) {
  std::string s = "t,tau,theta,tip_x,tip_y\n";
  for (int k = 0; k < n; ++k) s += std::to_string(k * dt) + ",0.1," + std::to_string(0.01 * k) + ",0.7,0.0\n";
  return s;
}
std::string error_of(const std::string& path) {
  try {
    load_recording(path, scenario_with_sensors());
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(Recording, ReadsChannelsAndCountsMissing) {
  std::string text = rows(150);
  // blank the theta cell of row 10 (header is row 1) and write NaN into tip_y of row 20
  const std::size_t r10 = [&] { std::size_t p = 0; for (int i = 0; i < 9; ++i) p = text.find('\n', p) + 1; return p; }();
  const std::size_t c2 = text.find(',', text.find(',', r10) + 1) + 1;
  text.replace(c2, text.find(',', c2) - c2, "");
  const Recording r = load_recording(write("missing", text), scenario_with_sensors());
  EXPECT_EQ(r.samples(), 150u);
  EXPECT_EQ(r.channel_names, (std::vector<std::string>{"theta", "tip_x", "tip_y"}));
  EXPECT_EQ(r.missing[0], 1u);
  EXPECT_TRUE(std::isnan(r.channels[0][8]));
  EXPECT_TRUE(r.uniform);
  EXPECT_NEAR(r.sample_period, 1e-3, 1e-12);
}

TEST(Recording, ErrorsNameRowAndColumn) {
  std::string dup = rows(150);
  const std::size_t p = dup.find("\n0.003000");
  dup.replace(p + 1, 8, "0.002000");  // row 5 repeats row 4's time
  EXPECT_NE(error_of(write("dup", dup)).find("row 5, column 't': duplicate time"), std::string::npos) << error_of(write("dup", dup));
  std::string back = rows(150);
  back.replace(back.find("\n0.003000") + 1, 8, "0.001000");
  EXPECT_NE(error_of(write("back", back)).find("row 5, column 't': time goes backwards"), std::string::npos);
  EXPECT_NE(error_of(write("short", rows(99))).find("99 samples"), std::string::npos);
  std::string no_col = rows(150);
  no_col.replace(0, no_col.find('\n'), "t,torque,theta,tip_x,tip_y");
  EXPECT_NE(error_of(write("nocol", no_col)).find("no column 'tau'"), std::string::npos);
  std::string bad = rows(150);
  bad.replace(bad.find("\n0.004000,0.1") + 10, 3, "abc");
  EXPECT_NE(error_of(write("bad", bad)).find("row 6, column 'tau'"), std::string::npos) << error_of(write("bad", bad));
  std::string missing_input = rows(150);
  missing_input.replace(missing_input.find("\n0.004000,0.1") + 10, 3, "");
  EXPECT_NE(error_of(write("noinput", missing_input)).find("row 6, column 'tau': missing input sample"), std::string::npos);
}

// Ten minutes at 1 kHz (600 001 rows) loads (within a few seconds here; not asserted as a timing).
TEST(Recording, TenMinutesAtOneKilohertz) {
  const fs::path p = fs::temp_directory_path() / "flexlink_rec_long.csv";
  {
    std::ofstream o(p);
    o << "t,tau,theta,tip_x,tip_y\n";
    char line[128];
    for (int k = 0; k <= 600000; ++k) {
      std::snprintf(line, sizeof line, "%.3f,%.6f,%.6f,0.7,%.6f\n", k * 1e-3, std::sin(k * 1e-3), 0.5 * k * 1e-6, 1e-3 * std::cos(k * 1e-3));
      o << line;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Recording r = load_recording(p.string(), scenario_with_sensors());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.samples(), 600001u);
  EXPECT_NEAR(r.t.back(), 600.0, 1e-9);
  RecordProperty("load_seconds", std::to_string(seconds));
  fs::remove(p);
}

namespace {
// t, tau and one theta column from a function of the sample index.
std::string channel_rows(int n, double (*theta)(int), double tau = 0.1, double dt = 1e-3) {
  std::string s = "t,tau,theta\n";
  for (int k = 0; k < n; ++k) s += std::to_string(k * dt) + "," + std::to_string(tau) + "," + std::to_string(theta(k)) + "\n";
  return s;
}
Scenario encoder_only() {
  Scenario s;
  s.input.kind = InputKind::File;
  s.input.columns = {"tau"};
  s.sensors = {{"theta", SensorKind::JointAngle, 1, 1, 0, 0}};
  return s;
}
}  // namespace

// A strain gauge clipped at its amplifier's rail (a sine cut at ±0.5, three times each way): the samples at the rail
// are set aside as missing, with a note; an encoder that comes to rest once at its maximum keeps every sample.
TEST(Recording, SamplesStuckAtARailAreSetAsideWithANote) {
  const Recording clipped = load_recording(
      write("rail", channel_rows(2000, [](int k) { return std::clamp(std::sin(0.01 * k), -0.5, 0.5); })), encoder_only());
  ASSERT_EQ(clipped.notes.size(), 2u);  // the minimum and the maximum
  EXPECT_NE(clipped.notes[0].find("at its minimum -0.5 in 3 runs"), std::string::npos) << clipped.notes[0];
  EXPECT_NE(clipped.notes[1].find("saturated, excluded from the fit"), std::string::npos) << clipped.notes[1];
  EXPECT_GT(clipped.missing[0], 900u);
  const Recording rest = load_recording(
      write("rest", channel_rows(2000, [](int k) { return std::round(1000.0 * (1.0 - std::exp(-0.01 * k))) / 1000.0; })), encoder_only());
  EXPECT_TRUE(rest.notes.empty()) << rest.notes[0];
  EXPECT_EQ(rest.missing[0], 0u);
}

// A cell no model can match (1e308: its square overflows) is a missing sample with a note; a whole channel of
// them leaves nothing, and the error says why.
TEST(Recording, CellsBeyondAnyModelAreMissing) {
  std::string text = channel_rows(200, [](int k) { return 0.01 * k; });
  const std::size_t row = text.find("\n0.050000,") + 1;          // the row of t = 0.05
  const std::size_t theta = text.find(',', text.find(',', row) + 1) + 1;
  text.replace(theta, text.find('\n', theta) - theta, "1e308");  // its theta cell
  const Recording r = load_recording(write("absurd", text), encoder_only());
  EXPECT_EQ(r.missing[0], 1u);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("1 cells infinite or beyond"), std::string::npos) << r.notes[0];
  const std::string err = [&] {
    try {
      load_recording(write("absurd_all", channel_rows(200, [](int) { return 1e308; })), encoder_only());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }();
  EXPECT_NE(err.find("has only 0 samples that are not missing (theta: 200 cells infinite"), std::string::npos) << err;
}

// Feliu's arm (modes at 0.957 and 6.37 Hz) against a recording at 10 Hz: refused, naming the mode above the
// Nyquist frequency and what to do.
TEST(Recording, RefusesASamplingTooCoarseForTheModes) {
  Scenario s = encoder_only();
  s.arm = test::feliu_arm();
  const std::string path = write("coarse", channel_rows(200, [](int k) { return 0.01 * k; }, 0.1, 0.1));
  try {
    load_recording(path, s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too coarse for the scenario's mode 2 of link 1 at 6.3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lower links[0].modes.count to 1"), std::string::npos) << e.what();
  }
}

// A recorded current command beyond the drive's limit (2 A against 1 A): a note; the model's drive clips it.
TEST(Recording, ACommandOverTheDrivesLimitIsNoted) {
  Scenario s = encoder_only();
  s.arm = test::feliu_arm();
  s.arm.joints[0].motor.torque_constant = 0.25;
  s.arm.joints[0].motor.current_limit = 1.0;
  const Recording r = load_recording(write("limit", channel_rows(200, [](int k) { return 0.01 * k; }, 2.0)), s);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("tau: 200 samples of the recorded command exceed joints[0].motor.current_limit 1 A (peak 2)"),
            std::string::npos) << r.notes[0];
}
