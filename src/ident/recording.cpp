#include "flexlink/ident/recording.hpp"

#include <algorithm>
#include <cmath>

#include "flexlink/error.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"

namespace flexlink {

int Recording::channel(const std::string& name) const {
  for (std::size_t i = 0; i < channel_names.size(); ++i)
    if (channel_names[i] == name) return static_cast<int>(i);
  return -1;
}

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
    const auto& c = r.channels.back();
    r.missing.push_back(static_cast<std::size_t>(std::count_if(c.begin(), c.end(), [](double v) { return std::isnan(v); })));
    if (r.missing.back() + kMinimumRecordingSamples > n)
      throw InputError(path + ": column '" + name + "' has only " + std::to_string(n - r.missing.back()) +
                       " samples that are not missing");
  }
  std::vector<double> dt(n - 1);
  for (std::size_t k = 1; k < n; ++k) dt[k - 1] = r.t[k] - r.t[k - 1];
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  r.sample_period = sorted[sorted.size() / 2];
  r.uniform = std::all_of(dt.begin(), dt.end(), [&](double d) { return std::abs(d - r.sample_period) <= 1e-6 * r.sample_period; });
  return r;
}

}  // namespace flexlink
