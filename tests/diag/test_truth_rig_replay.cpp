// Issue #14's closed-loop replay check: a synthetic recording of a rig (the independent truth plant, a current-driven
// DC motor, a rig-style state feedback on the current, sensor noise) replayed by the modal model in closed loop
// follows it; replayed open loop under the recorded current it drifts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/ident/recording.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/truth/truth_plant.hpp"

using namespace flexlink;
namespace fs = std::filesystem;

namespace {

const char* kRig = R"(name: rig_current_drive
gravity: [0.0, 0.0]
links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 0.05},
     modes: {basis: unconstrained, count: 6, damping_ratio: 0.01}}
payload: {mass: 0.117}
joints:
  - friction: {viscous: 0.002}
    motor: {torque_constant: 0.05, gear_ratio: 10, rotor_inertia: 2.0e-5, command: current, current_limit: 30}
initial: {theta: [0.0]}
controller:
  type: rig_feedback
  gains_per_joint: [[20.0, -5.0, 8.0, -0.2]]   # A/rad, A/rad, A s/rad, A s/rad on (theta, alpha, dtheta, dalpha)
  deflection: [alpha]
  rate: 500
  setpoint: [0.1]
sensors:
  - {name: theta, type: joint_angle}
  - {name: alpha, type: deflection, half_thickness: 0.0005}
simulate: {duration: 6.0, output_rate: 500}
)";

// NRMSE of a replayed channel against the recording, and the channel's white-noise floor from second differences
// (var(Δ²y) = 6σ² for white noise).
double nrmse(const std::vector<double>& model, const std::vector<double>& measured) {
  double m = 0, s2 = 0, e2 = 0;
  for (double v : measured) m += v;
  m /= static_cast<double>(measured.size());
  for (std::size_t k = 0; k < measured.size(); ++k) s2 += (measured[k] - m) * (measured[k] - m), e2 += std::pow(measured[k] - model[k], 2);
  return std::sqrt(e2 / s2);
}
double noise_floor(const std::vector<double>& y) {
  double m = 0, s2 = 0, d2 = 0;
  for (double v : y) m += v;
  m /= static_cast<double>(y.size());
  for (double v : y) s2 += (v - m) * (v - m);
  for (std::size_t k = 1; k + 1 < y.size(); ++k) d2 += std::pow(y[k + 1] - 2 * y[k] + y[k - 1], 2);
  return std::sqrt(d2 / (6.0 * static_cast<double>(y.size() - 2)) * static_cast<double>(y.size()) / s2);
}

}  // namespace

// A 0.1 rad step of the hub under the rig's feedback on the current (500 Hz, the truth plant's default sensor noise,
// 6 modes in the model). Closed loop, the modal model's replay of the hub angle stays within twice the noise floor
// (found: NRMSE 0.00106 against a floor of 0.00099; without the noise the model's own error is 0.00012); open loop,
// under the recorded current command, the hub drifts away to 0.0110, more than five times as far (asserted). At a
// 0.4 rad step the truth plant's geometric nonlinearity alone leaves 0.0010, 4× the noise floor there: the check
// holds where the modal model's small-deflection assumption does.
TEST(RigReplay, ClosedLoopFollowsARigRecordingWhereOpenLoopDrifts) {
  const fs::path dir = fs::temp_directory_path() / "flexlink_rig_replay";
  fs::create_directories(dir);
  const Scenario rig = parse_scenario(kRig);
  TruthEffects fx;
  fx.default_noise = true;
  TruthOptions opt;
  opt.seed = 3;
  const TruthRecording truth = record_truth(rig, fx, opt);
  write_csv(truth.table, (dir / "rec.csv").string());
  const Recording rec = load_recording((dir / "rec.csv").string(), rig);
  auto replay = [&](ReplayMode mode) {
    Scenario s = replay_scenario(rig, rec, mode);
    s.simulate.rtol = 1e-8, s.simulate.atol = 1e-10;
    return simulate(s).table.column("theta");
  };
  const std::vector<double>& measured = rec.channels[0];
  std::vector<double> closed = replay(ReplayMode::ClosedLoop), open = replay(ReplayMode::OpenLoop);
  closed.resize(measured.size()), open.resize(measured.size());
  const double floor = noise_floor(measured), e_closed = nrmse(closed, measured), e_open = nrmse(open, measured);
  RecordProperty("hub_nrmse_closed", std::to_string(e_closed));
  RecordProperty("hub_nrmse_open", std::to_string(e_open));
  RecordProperty("hub_noise_floor", std::to_string(floor));
  EXPECT_LT(e_closed, 2.0 * floor) << "closed " << e_closed << ", open " << e_open << ", floor " << floor;
  EXPECT_GT(e_open, 5.0 * e_closed) << "closed " << e_closed << ", open " << e_open << ", floor " << floor;
}
