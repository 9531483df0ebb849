#pragma once
// Comparing two simulations' tables channel by channel.
#include <algorithm>
#include <cmath>
#include <string>

#include "flexlink/table.hpp"

namespace flexlink::test {

//! The largest difference of any channel (every column but the first, t) of `a` from `b`, relative to that channel's
//! range in `b` (its largest |value|; channels that are 0 throughout are skipped); the channel's name in `which`.
//! The tables must have the same columns and rows.
inline double worst_channel_difference(const CsvTable& a, const CsvTable& b, std::string* which = nullptr) {
  double worst = 0.0;
  for (std::size_t c = 1; c < a.columns.size(); ++c) {
    double range = 0.0, diff = 0.0;
    for (std::size_t r = 0; r < b.rows(); ++r) range = std::max(range, std::abs(b.columns[c][r]));
    for (std::size_t r = 0; r < b.rows(); ++r) diff = std::max(diff, std::abs(a.columns[c][r] - b.columns[c][r]));
    if (range > 0.0 && diff / range > worst) {
      worst = diff / range;
      if (which) *which = a.names[c];
    }
  }
  return worst;
}

}  // namespace flexlink::test
