#pragma once
// The geometrically exact beam of tests/reference/geometrically-exact (Exudyn ANCF; see its README): the De
// Luca-Panzer arm under the rigid bang-bang ±0.6274 N m (× 1, 0.1, 0.01), sampled every 1 ms from t = 0.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/paths.hpp"

namespace flexlink::test {

//! w_tip [m] of FILE (bang_bang_full.csv, bang_bang_tenth.csv, bang_bang_hundredth.csv), one value per ms.
inline std::vector<double> exact_beam_tip(const std::string& file) {
  std::ifstream in(source_dir() + "/tests/reference/geometrically-exact/" + file);
  std::string line;
  std::getline(in, line);  // t,theta_hub,w_tip
  std::vector<double> w;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string t, th, wt;
    std::getline(row, t, ',');
    std::getline(row, th, ',');
    std::getline(row, wt, ',');
    w.push_back(std::stod(wt));
  }
  return w;
}

}  // namespace flexlink::test
