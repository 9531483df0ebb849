#pragma once
// flexdiag's command line (apps/flexdiag.cpp), apart so that the fuzzing harness (tests/unit/test_fuzz.cpp) can
// run it on mutated argument lists: every wrong option is an InputError naming it.
#include <algorithm>
#include <string>
#include <vector>

#include "app_main.hpp"
#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/parse.hpp"

namespace flexlink::app {

struct DiagArgs {
  std::string scenario, recording, out;
  std::vector<std::string> input_columns;  //!< --input-column's items (empty: the default)
  bool quiet = false;
  DiagnosisOptions options;                //!< replay, segment, threads (no progress callback)
};

//! Parses flexdiag's arguments (after the program name); `threads` is --threads' default.
inline DiagArgs parse_flexdiag_args(const std::vector<std::string>& args, int threads) {
  DiagArgs d;
  d.options.threads = threads;
  std::string input_column;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--scenario") d.scenario = option_value(args, i);
    else if (a == "--recording") d.recording = option_value(args, i);
    else if (a == "--out" || a == "-o") d.out = option_value(args, i);
    else if (a == "--input-column") input_column = option_value(args, i);
    else if (a == "--segment") d.options.segment_duration = real_option(a, option_value(args, i), 0.05);
    else if (a == "--threads") d.options.threads = static_cast<int>(std::min(integer_option(a, option_value(args, i), 1), 1024L));
    else if (a == "--quiet") d.quiet = true;
    else if (a == "--replay") d.options.replay = replay_mode(option_value(args, i), "option --replay");
    else throw InputError("unknown option " + a + " (see --help)");
  }
  if (d.scenario.empty() || d.recording.empty() || d.out.empty())
    throw InputError("--scenario, --recording and --out are all required (see --help)");
  if (!input_column.empty()) d.input_columns = comma_list(input_column, "--input-column");
  return d;
}

}  // namespace flexlink::app
