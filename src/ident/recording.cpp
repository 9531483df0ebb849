#include "flexlink/ident/recording.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "flexlink/dynamics/plant.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/format.hpp"

namespace flexlink {

int Recording::channel(const std::string& name) const {
  for (std::size_t i = 0; i < channel_names.size(); ++i)
    if (channel_names[i] == name) return static_cast<int>(i);
  return -1;
}

namespace {

// Sets aside, as missing samples with a note, the cells of column `name` no model can match: infinite or beyond
// ±1e150 (their squares overflow), and the samples at the channel's rail: its exact minimum or maximum, when the
// channel sits there in at least three separate runs and max(20, 1 % of the samples) in all, as when an amplifier
// or ADC saturates again and again (an arm that comes to rest once at its extreme is kept).
void set_aside(const std::string& name, std::vector<double>& c, std::vector<std::string>& notes) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::size_t absurd = 0;
  for (double& v : c)
    if (!std::isnan(v) && !(std::abs(v) <= 1e150)) v = kNaN, ++absurd;
  if (absurd) notes.push_back(name + ": " + std::to_string(absurd) + " cells infinite or beyond ±1e150, treated as missing");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : c)
    if (!std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(hi > lo)) return;  // constant (refused by the diagnosis) or all missing (refused by the caller's count)
  const std::size_t min_total = std::max<std::size_t>(20, c.size() / 100);
  for (const double rail : {lo, hi}) {
    std::size_t at = 0, runs = 0;
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c[k] == rail) ++at, runs += (k == 0 || c[k - 1] != rail);
    if (runs < 3 || at < min_total) continue;
    for (double& v : c)
      if (v == rail) v = kNaN;
    notes.push_back(name + ": " + std::to_string(at) + " samples at its " + (rail == lo ? "minimum " : "maximum ") + format_number(rail) +
                    " in " + std::to_string(runs) + " runs: saturated, excluded from the fit");
  }
}

}  // namespace

Recording load_recording(const std::string& path, const Scenario& scenario, const std::vector<std::string>& columns) {
  Recording r;
  r.path = path;
  r.input_names = columns.empty() ? scenario.input.columns : columns;
  // A closed-loop scenario has no input of its own: its recordings carry the controller's torque as tauI
  // (flexrecord's and flexsim's name).
  if (r.input_names.empty() && scenario.controller.kind != ControllerKind::None)
    for (std::size_t j = 1; j <= scenario.arm.links.size(); ++j) r.input_names.push_back("tau" + std::to_string(j));
  if (r.input_names.empty())
    throw InputError(path + ": the scenario names no input column (input: {file, column}) to replay");
  if (scenario.controller.kind != ControllerKind::None && r.input_names.size() != scenario.arm.links.size())
    throw InputError(path + ": " + std::to_string(r.input_names.size()) + " command columns for a controller of " +
                     std::to_string(scenario.arm.links.size()) + " joints (one per joint, e.g. --input-column i1_cmd,i2_cmd)");
  r.channel_names = sensor_columns(scenario.sensors);
  if (r.channel_names.empty()) throw InputError(path + ": the scenario has no sensors to compare the recording with");
  CsvReadOptions options;
  options.allow_missing = true;
  const CsvTable table = read_csv(path, options);
  auto require = [&](const std::string& name, const char* what) -> const std::vector<double>& {
    const int c = table.find(name);
    if (c < 0) throw InputError(path + ": no column '" + name + "' (" + what + "); the header has " +
                                std::to_string(table.names.size()) + " columns");
    return table.columns[static_cast<std::size_t>(c)];
  };
  r.t = require("t", "sample times");
  const std::size_t n = r.t.size();
  if (n < kMinimumRecordingSamples)
    throw InputError(path + ": " + std::to_string(n) + " samples; a diagnosis needs at least " +
                     std::to_string(kMinimumRecordingSamples));
  for (std::size_t k = 0; k < n; ++k) {
    const std::string where = path + ": row " + std::to_string(k + 2) + ", column 't': ";
    if (std::isnan(r.t[k])) throw InputError(where + "missing time");
    if (k > 0 && !(r.t[k] > r.t[k - 1]))
      throw InputError(where + (r.t[k] == r.t[k - 1] ? "duplicate time " : "time goes backwards to ") +
                       std::to_string(r.t[k]) + " s (times must increase strictly)");
  }
  for (const std::string& name : r.input_names) {
    const std::vector<double>& u = require(name, "the applied input named by input.column");
    for (std::size_t k = 0; k < n; ++k)
      if (std::isnan(u[k]))
        throw InputError(path + ": row " + std::to_string(k + 2) + ", column '" + name +
                         "': missing input sample (the input must be complete to be replayed)");
    r.inputs.push_back(u);
  }
  for (const std::string& name : r.channel_names) {
    r.channels.push_back(require(name, "a sensor of the scenario"));
    auto& c = r.channels.back();
    set_aside(name, c, r.notes);
    r.missing.push_back(static_cast<std::size_t>(std::count_if(c.begin(), c.end(), [](double v) { return std::isnan(v); })));
    if (r.missing.back() + kMinimumRecordingSamples > n)
      throw InputError(path + ": column '" + name + "' has only " + std::to_string(n - r.missing.back()) +
                       " samples that are not missing" +
                       (!r.notes.empty() && r.notes.back().rfind(name + ": ", 0) == 0 ? " (" + r.notes.back() + ")" : ""));
  }
  std::vector<double> dt(n - 1);
  for (std::size_t k = 1; k < n; ++k) dt[k - 1] = r.t[k] - r.t[k - 1];
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  r.sample_period = sorted[sorted.size() / 2];
  r.uniform = std::all_of(dt.begin(), dt.end(), [&](double d) { return std::abs(d - r.sample_period) <= 1e-6 * r.sample_period; });
  // Sampled too coarsely for the scenario's modes: a mode above the Nyquist frequency aliases onto the ones below
  const double nyquist = 0.5 / r.sample_period;
  const auto plant = scenario.arm.links.empty() ? nullptr : make_plant(scenario.arm);
  for (int l = 0; plant && l < plant->joints(); ++l)
    for (int m = 0; m < plant->basis(l).size(); ++m) {
      const double f = plant->basis(l).omega(m) / (2.0 * M_PI);
      if (f > nyquist)
        throw InputError(path + ": sampled at " + format_number(1.0 / r.sample_period) + " Hz (Nyquist " + format_number(nyquist) +
                         " Hz), too coarse for the scenario's mode " + std::to_string(m + 1) + " of link " + std::to_string(l + 1) +
                         " at " + format_number(f) + " Hz: lower links[" + std::to_string(l) + "].modes.count to " +
                         std::to_string(m) + " or record above " + format_number(2.0 * f) + " Hz");
    }
  // A recorded command beyond its drive's limit: the replay clips it, as the amplifier does
  for (std::size_t j = 0; j < r.inputs.size() && j < scenario.arm.joints.size(); ++j) {
    const MotorSpec& m = scenario.arm.joints[j].motor;
    const double limit = !m.active() ? 0.0 : m.command == MotorCommand::Current ? m.current_limit : m.voltage_limit;
    if (!(limit > 0.0)) continue;
    std::size_t over = 0;
    double peak = 0.0;
    for (double v : r.inputs[j])
      if (std::abs(v) > limit) ++over, peak = std::max(peak, std::abs(v));
    if (over)
      r.notes.push_back(r.input_names[j] + ": " + std::to_string(over) + " samples of the recorded command exceed joints[" + std::to_string(j) +
                        "].motor." + (m.command == MotorCommand::Current ? "current_limit " : "voltage_limit ") + format_number(limit) +
                        (m.command == MotorCommand::Current ? " A" : " V") + " (peak " + format_number(peak) + "); the model's drive clips them");
  }
  return r;
}

}  // namespace flexlink
