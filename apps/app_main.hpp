#pragma once
// Shared skeleton of the command-line apps: --help/--version, and the exit-code contract
// 0 success, 1 failure while running (solver), 2 bad input (scenario, recording, option).

#include <algorithm>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "flexlink/error.hpp"
#include "flexlink/version.hpp"

namespace flexlink::app {

inline int run(int argc, char** argv, const char* name, const char* usage,
               const std::function<int(const std::vector<std::string>&)>& body) {
  std::vector<std::string> args(argv + 1, argv + argc);
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") {
      std::cout << usage;
      return 0;
    }
    if (a == "--version") {
      std::cout << name << " (flexlink) " << flexlink::version << "\n";
      return 0;
    }
  }
  try {
    return body(args);
  } catch (const flexlink::InputError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  } catch (const flexlink::Error& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << name << ": internal error: " << e.what() << "\n";
    return 1;
  }
}

//! Value of option `flag` at args[i] (advancing i), or InputError when it is missing.
inline std::string option_value(const std::vector<std::string>& args, std::size_t& i) {
  if (i + 1 >= args.size()) throw flexlink::InputError("option " + args[i] + " needs a value");
  return args[++i];
}

//! An option's comma-separated value ("i1_cmd,i2_cmd"); an empty item is an InputError naming the option.
inline std::vector<std::string> comma_list(const std::string& value, const std::string& option) {
  std::vector<std::string> out;
  for (std::size_t a = 0; a <= value.size();) {
    const std::size_t b = std::min(value.find(',', a), value.size());
    if (b == a) throw flexlink::InputError("option " + option + ": empty item in '" + value + "'");
    out.push_back(value.substr(a, b - a));
    a = b + 1;
  }
  return out;
}

//! The common command line of flexsim and flextraj: one scenario, `-o FILE`, `--quiet`.
struct ScenarioArgs {
  std::string scenario;
  std::string output;
  bool quiet = false;
};
inline ScenarioArgs parse_scenario_args(const std::vector<std::string>& args) {
  ScenarioArgs a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "-o" || args[i] == "--output") a.output = option_value(args, i);
    else if (args[i] == "--quiet") a.quiet = true;
    else if (!args[i].empty() && args[i][0] == '-') throw flexlink::InputError("unknown option " + args[i] + " (see --help)");
    else if (a.scenario.empty()) a.scenario = args[i];
    else throw flexlink::InputError("unexpected argument " + args[i] + " (one scenario at a time)");
  }
  if (a.scenario.empty()) throw flexlink::InputError("no scenario given (see --help)");
  return a;
}

}  // namespace flexlink::app
