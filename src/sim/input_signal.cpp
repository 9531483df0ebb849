#include "flexlink/sim/input_signal.hpp"

#include <algorithm>
#include <cmath>

#include "flexlink/error.hpp"

namespace flexlink {

InputSignal::InputSignal(const InputSpec& spec, int joints) : spec_(spec), joints_(joints) {
  auto amplitude = [&](int j) { return spec.amplitude.size() == 1 ? spec.amplitude[0] : spec.amplitude.at(j); };
  if ((spec.kind == InputKind::Step || spec.kind == InputKind::Pulse)) {
    if (spec.amplitude.size() != 1 && static_cast<int>(spec.amplitude.size()) != joints)
      throw InputError("input.amplitude: " + std::to_string(spec.amplitude.size()) + " values for " +
                       std::to_string(joints) + " joints");
    spec_.amplitude.resize(joints);
    for (int j = 0; j < joints; ++j) spec_.amplitude[j] = amplitude(j);
  }
  if (spec.kind != InputKind::File) return;
  if (static_cast<int>(spec.columns.size()) != joints)
    throw InputError("input.column: " + std::to_string(spec.columns.size()) + " columns for " +
                     std::to_string(joints) + " joints");
  const std::string origin = spec.file.empty() ? std::string("input") : spec.file;
  if (spec.times.empty() && !spec.file.empty())
    throw InputError(origin + ": the file's samples are not read (flexlink/io/run.hpp: read_input_file)");
  t_ = spec.times;
  for (std::size_t r = 1; r < t_.size(); ++r)
    if (!(t_[r] > t_[r - 1]))
      throw InputError(origin + ": row " + std::to_string(r + 2) + ", column 't': times must increase strictly");
  if (t_.empty()) throw InputError(origin + ": no samples");
  if (spec.samples.size() != spec.columns.size())
    throw InputError(origin + ": " + std::to_string(spec.samples.size()) + " sample columns for " +
                     std::to_string(spec.columns.size()) + " input columns");
  for (const std::vector<double>& u : spec.samples) {
    if (u.size() != t_.size())
      throw InputError(origin + ": " + std::to_string(u.size()) + " samples for " + std::to_string(t_.size()) + " times");
    u_.push_back(u);
  }
  spec_.times.clear();  // kept in t_, u_
  spec_.samples.clear();
}

void InputSignal::evaluate(double t, Eigen::Ref<Eigen::VectorXd> u) const {
  u.setZero();
  switch (spec_.kind) {
    case InputKind::None: return;
    case InputKind::Function:
      if (spec_.function) spec_.function(t, u);
      return;
    case InputKind::Step:
      if (t >= spec_.start) for (int j = 0; j < joints_; ++j) u(j) = spec_.amplitude[j];
      return;
    case InputKind::Pulse:
      if (t >= spec_.start && t < spec_.start + spec_.duration)
        for (int j = 0; j < joints_; ++j) u(j) = spec_.amplitude[j];
      return;
    case InputKind::File: {
      if (t < t_.front()) return;
      // index of the last sample at or before t
      const std::size_t k = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
      const bool hold = spec_.interpolation == Interpolation::Zoh || k + 1 >= t_.size();
      for (int j = 0; j < joints_; ++j) {
        const std::vector<double>& v = u_[j];
        u(j) = hold ? v[k] : v[k] + (v[k + 1] - v[k]) * (t - t_[k]) / (t_[k + 1] - t_[k]);
      }
      return;
    }
  }
}

std::vector<double> InputSignal::breakpoints(double t_end) const {
  std::vector<double> b;
  auto add = [&](double t) { if (t > 0.0 && t < t_end) b.push_back(t); };
  switch (spec_.kind) {
    case InputKind::None: break;
    case InputKind::Function: for (double t : spec_.function_breakpoints) add(t); break;
    case InputKind::Step: add(spec_.start); break;
    case InputKind::Pulse: add(spec_.start); add(spec_.start + spec_.duration); break;
    case InputKind::File: for (double t : t_) add(t); break;
  }
  return b;
}

}  // namespace flexlink
