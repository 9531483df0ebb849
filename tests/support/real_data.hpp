#pragma once
// Where the real-data tests (label real) find ../shared/data/real and the recording a nominal scenario is meant for.
#include <filesystem>
#include <fstream>
#include <string>

#include "support/paths.hpp"

namespace flexlink::test {

//! `file` under ../shared/data/real (beside the source tree); the tests skip when it is absent.
inline std::string real_data(const std::string& file) {
  return (std::filesystem::path(source_dir()) / ".." / "shared" / "data" / "real" / file).lexically_normal().string();
}

//! The recording a nominal scenario names on its first line, "# recording: PATH" (relative to the scenario); "" without.
inline std::string recording_of(const std::string& scenario) {
  std::ifstream f(scenario);
  std::string line;
  std::getline(f, line);
  const std::string tag = "# recording: ";
  if (line.rfind(tag, 0) != 0) return "";
  return (std::filesystem::path(scenario).parent_path() / line.substr(tag.size())).lexically_normal().string();
}

}  // namespace flexlink::test
