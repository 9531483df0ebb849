// The rigs' own controllers against what the real rigs logged (../shared/data/real; skipped without it).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "flexlink/control/rig_feedback.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/scenario.hpp"
#include "support/real_data.hpp"

namespace flexlink {
using test::real_data;

// Quanser 2DSFL (quanser-2dsfl/lqr_sqwave_last20s.csv, 2026 run, 500 Hz): the per-stage LQR of the rig's files,
// K1 = (15.811388, −42.931266, 2.182528, −0.706541), K2 = (15.811388, −40.334902, 0.423885, −0.710903) on
// (θ, α, θ̇, α̇) with 40 Hz, ζ 0.9 filtered derivatives, fed the logged θ, α and reference, gives the logged current
// command to 2.1 % (stage 1) and 3.1 % (stage 2) of its RMS (asserted: 2.5 %, 3.5 %). The rest is the rig's own
// discretisation of the filters, which its files do not give (a zero-order hold instead leaves 8.5 % and 3.5 %).
TEST(RealRigControllers, QuanserLqrReproducesTheLoggedCurrentCommand) {
  const std::string path = real_data("quanser-2dsfl/lqr_sqwave_last20s.csv");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const CsvTable rec = read_csv(path);
  const auto& t = rec.column("t");
  const std::size_t rows = t.size();
  RigFeedbackGains g;
  g.K = {Eigen::Vector4d(15.811388, -42.931266, 2.182528, -0.706541), Eigen::Vector4d(15.811388, -40.334902, 0.423885, -0.710903)};
  g.deflection = {"alpha1", "alpha2"};
  g.rate = 500.0;
  const double t0 = t[0];
  g.reference = [&](double time, Eigen::Ref<Eigen::VectorXd> th, Eigen::Ref<Eigen::VectorXd> thd, Eigen::Ref<Eigen::VectorXd> thdd) {
    const std::size_t k = std::min(rows - 1, static_cast<std::size_t>(std::llround((time - t0) * 500.0)));
    th(0) = rec.column("theta1_ref")[k];
    th(1) = rec.column("theta2_ref")[k];
    thd.setZero();
    thdd.setZero();
  };
  RigFeedback law(g);
  // reset() only sizes the law: any two-joint arm
  const auto plant = make_plant(load_scenario(test::source_dir() + "/data/scenarios/two_link_flexible_forearm.yaml").arm);
  law.reset(*plant);
  Measurement m;
  m.joint_angle = Eigen::VectorXd::Zero(2);
  m.joint_rate = Eigen::VectorXd::Zero(2);
  m.sensors = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd u(2);
  double err[2] = {0, 0}, rms[2] = {0, 0};
  for (std::size_t k = 0; k < rows; ++k) {
    m.t = t[k];
    m.joint_angle << rec.column("theta1")[k], rec.column("theta2")[k];
    m.sensors << rec.column("alpha1")[k], rec.column("alpha2")[k];
    law.update(m, u);
    const double cmd[2] = {rec.column("i1_cmd")[k], rec.column("i2_cmd")[k]};
    for (int j = 0; j < 2; ++j) {
      err[j] += (u(j) - cmd[j]) * (u(j) - cmd[j]);
      rms[j] += cmd[j] * cmd[j];
    }
  }
  const double e1 = std::sqrt(err[0] / rms[0]), e2 = std::sqrt(err[1] / rms[1]);
  RecordProperty("stage1_relative_rms_error", std::to_string(e1));
  RecordProperty("stage2_relative_rms_error", std::to_string(e2));
  EXPECT_LT(e1, 0.025);
  EXPECT_LT(e2, 0.035);
}

}  // namespace flexlink
