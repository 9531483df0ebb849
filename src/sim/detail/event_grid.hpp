#pragma once
// The times a simulation restarts its integrator at (sim/simulate.hpp): the input's breakpoints (shifted by the drive's
// delay), every controller sample k/rate and the end T, sorted, those in (0, T] only, and events closer than a few ulps
// merged (e.g. k/rate_c and m/rate_out computed two ways). Shared by simulate() and the contact run.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "flexlink/sim/input_signal.hpp"

namespace flexlink::detail {

inline std::vector<double> event_grid(const InputSignal& input, double delay, double controller_rate, double T) {
  std::vector<double> events = input.breakpoints(T);
  for (double& e : events) e += delay;
  if (controller_rate > 0.0) {
    const long n_ctrl = static_cast<long>(std::floor(T * controller_rate * (1.0 + 1e-12)));
    for (long k = 1; k <= n_ctrl; ++k) events.push_back(k / controller_rate);
  }
  events.push_back(T);
  std::sort(events.begin(), events.end());
  std::vector<double> ev;
  for (double e : events)
    if (e > 0.0 && e <= T && (ev.empty() || e - ev.back() > 1e-12 * std::max(1.0, T))) ev.push_back(e);
  return ev;
}

//! `events` (of event_grid()) without the input breakpoints at which a piecewise-constant input keeps its value: an
//! event stays when it is the last, a controller sample k/rate, or the input on the segment after it (at its middle,
//! delayed) differs from the one before it.
inline std::vector<double> without_unchanged_breakpoints(const std::vector<double>& events, const InputSignal& input,
                                                         int joints, double delay, double controller_rate) {
  std::vector<double> kept;
  if (events.empty()) return kept;
  Eigen::VectorXd before(joints), after(joints);  // the input on the segments ending and starting at events[e]
  input.evaluate(0.5 * events[0] - delay, before);
  for (std::size_t e = 0; e + 1 < events.size(); ++e) {
    const double t = events[e];
    const bool sample = controller_rate > 0.0 && std::abs(t * controller_rate - std::round(t * controller_rate)) < 1e-9;
    input.evaluate(0.5 * (t + events[e + 1]) - delay, after);
    if (sample || before != after) kept.push_back(t);
    before.swap(after);
  }
  kept.push_back(events.back());
  return kept;
}

}  // namespace flexlink::detail
