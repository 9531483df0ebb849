// flexdiag on the real recordings (../shared/data/real; skipped without it): each dataset's nominal scenario
// (data/scenarios/real), the diagnosis with its default options, and what it found.
#include <gtest/gtest.h>

#include <filesystem>

#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/ident/identify.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/ident/recording.hpp"
#include "flexlink/ident/report.hpp"
#include "flexlink/io/scenario.hpp"
#include "support/real_data.hpp"

namespace flexlink {

// asen2003-rotflex, run flexarm_K1_6 (SRV02, hub P loop on the voltage, 1 kHz, 10 s), replayed in closed loop on
// the recording's reference with the logged voltage v_motor as the compared command. Found (README "Real rigs"):
// the tip-deflection channel reads with the opposite sign to the model's (sensor_gain −0.37, 95 % −0.56 to −0.18:
// the magnitude is confounded with the stick-slip the model lacks, the sign is not), and the hub's friction
// (coulomb_friction 0.058 N m at the link, 95 % 0.049 to 0.066), or equally the amplifier's dead band (0.20 V,
// 0.17 to 0.23) — the stall the dataset's README sees.
// Asserted: the diagnosis finishes inside the 2 minutes, lowers the tip channel's held-out NRMSE by more
// than 20 %, names the reversed sign with an interval below 0, and finds the friction significant on its own.
TEST(RealDiagnosis, Asen2003RotflexNamesTheReversedGaugeAndTheFriction) {
  const std::string path = test::source_dir() + "/data/scenarios/real/asen2003-rotflex.yaml";
  const std::string rec_path = test::recording_of(path);
  if (!std::filesystem::exists(rec_path)) GTEST_SKIP() << "no " << rec_path;
  const Scenario nominal = load_scenario(path);
  const Recording rec = load_recording(rec_path, nominal, {"v_motor"});
  const Diagnosis d = diagnose(nominal, rec);
  RecordProperty("verdict", verdict_line(d));
  RecordProperty("run_time_s", std::to_string(d.run_time));
  EXPECT_LT(d.run_time, 120.0);
  ASSERT_EQ(d.channels.size(), 3u);  // theta, tip_defl, and the command in closed loop
  ASSERT_FALSE(d.selected.empty()) << d.verdict;
  const CandidateFit& top = d.selected[0];
  ASSERT_EQ(top.effects.size(), 1u) << verdict_line(d);
  EXPECT_EQ(top.effects[0].kind, EffectKind::SensorGain) << verdict_line(d);
  EXPECT_EQ(top.effects[0].sensor, "tip_defl");
  EXPECT_LT(top.interval[0][0].second, 0.0) << verdict_line(d);
  EXPECT_LT(top.channel_heldout_after[1], 0.8 * d.channel_heldout_before[1]);
  bool friction = false;
  for (const CandidateFit& c : d.candidates)
    if (c.effects.size() == 1 && c.effects[0].kind == EffectKind::CoulombFriction) {
      friction = c.significant;
      EXPECT_GT(c.interval[0][0].first, 0.0);
      // batch means over the correlated residual: ± 15 % here, where the white-noise σ said ± 0.17 %
      EXPECT_GT(c.interval[0][0].second - c.interval[0][0].first, 0.1 * c.values[0][0]);
    }
  EXPECT_TRUE(friction);
  // the amplifier's dead band on the voltage explains the stall as well: 0.20 V, where the hub sticks with 0.10-0.14 V
  bool band = false;
  for (const CandidateFit& c : d.candidates)
    if (c.effects.size() == 1 && c.effects[0].kind == EffectKind::DeadZone) {
      band = c.significant;
      EXPECT_GT(c.interval[0][0].first, 0.05);
      EXPECT_LT(c.interval[0][0].second, 0.5);
    }
  EXPECT_TRUE(band);
  // fitted.yaml keeps the rig's motor (it was dropped once: the joints were rewritten from friction and actuator only)
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "flexlink_real_asen_diag";
  write_diagnosis(out.string(), d, nominal, rec);
  const Scenario fitted = load_scenario((out / "fitted.yaml").string());
  EXPECT_TRUE(fitted.arm.joints.at(0).motor.active());
  EXPECT_EQ(fitted.arm.joints.at(0).motor.command, MotorCommand::Voltage);
}

// daisy-robot-arm (no parameters: identification only; Ts unknown, so frequencies in cycles per sample): the
// identified modes include the arm's two spectral peaks, 0.056-0.062 and 0.126 cycles/sample (the dataset
// README's empirical transfer estimate), each within 5 %.
TEST(RealIdentification, DaisyRobotArmFindsTheSpectralPeaks) {
  const std::string path = test::real_data("daisy-robot-arm/robot_arm.csv");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const CsvTable t = read_csv(path);
  IdentifyOptions opt;
  opt.real_poles = 0;
  opt.f_min = 0.01, opt.f_max = 0.25;  // the input's energy lies below 0.2 cycles/sample
  const Identification id = identify(t.column("u"), {t.column("y")}, {"y"}, 1.0, opt);
  std::string found;
  for (const IdentifiedMode& m : id.modes) found += std::to_string(m.frequency) + " (ζ " + std::to_string(m.damping) + ") ";
  RecordProperty("modes", found);
  for (double peak : {0.059, 0.126}) {
    bool near = false;
    for (const IdentifiedMode& m : id.modes) near = near || std::abs(m.frequency / peak - 1.0) < 0.05;
    EXPECT_TRUE(near) << "no mode within 5 % of " << peak << " cycles/sample: " << found;
  }
}

}  // namespace flexlink
