// A seeded mutation fuzzer (issue #17 item 7) over the three readers of user input: the scenario loader (and the
// plant it builds), the recording reader, and flexdiag's options. Each input is a mutation of a valid one (bytes
// flipped, inserted, deleted; lines duplicated, dropped, swapped, spliced from another seed; numbers replaced by
// nan, inf, 1e308, −1, 0, …; cells emptied) and must either load or throw flexlink::InputError — the plant build
// may also throw another flexlink::Error — never another exception, a crash (the sanitizer pass runs this too)
// or a hang. FLEXLINK_FUZZ_ITERATIONS sets the inputs per target (default 1500, about a second each at -O2);
// the long run of README "Tests" is FLEXLINK_FUZZ_ITERATIONS=350000. A finding is written to
// fuzz-finding-TARGET-ITERATION.txt in the working folder and named in the failure; with FLEXLINK_FUZZ_KEEP set,
// every input is written to fuzz-current-TARGET.txt before it runs (what a crash leaves behind).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../../apps/flexdiag_args.hpp"
#include "flexlink/dynamics/plant.hpp"
#include "flexlink/error.hpp"
#include "flexlink/ident/recording.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"
#include "support/paths.hpp"

namespace fs = std::filesystem;
using namespace flexlink;

namespace {

long iterations() {
  const char* v = std::getenv("FLEXLINK_FUZZ_ITERATIONS");
  return v ? std::max(1L, std::atol(v)) : 1500L;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(s);
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// Tokens a user (or a broken exporter) puts where a number or a structure belongs.
const std::vector<std::string> kTokens = {
    "nan", "NaN", "inf", "-inf", "1e308", "-1e308", "1e309", "1e-320", "0", "-0", "-1", "1", "2", "1000000000",
    "99999999999999999999", "0.5", "", " ", ",", ":", "-", "[", "]", "{", "}", "[]", "{}", "\n", "\t", "#", "~",
    "null", "true", "false", "'", "\"", "&a", "*a", "!!str", "<<: *a", "- ", ": x", "\xff\xfe", "%", "?"};

// One to four random edits of `s`; `corpus` supplies lines to splice in.
std::string mutate(const std::string& s, std::mt19937_64& rng, const std::vector<std::string>& corpus, bool csv) {
  std::string out = s;
  auto pick = [&](std::size_t n) { return n ? std::uniform_int_distribution<std::size_t>(0, n - 1)(rng) : 0; };
  const int edits = 1 + static_cast<int>(pick(4));
  for (int e = 0; e < edits; ++e) {
    std::vector<std::string> lines = split_lines(out);
    switch (pick(10)) {
      case 0:  // a byte changed
        if (!out.empty()) out[pick(out.size())] = static_cast<char>(pick(256));
        break;
      case 1:  // a token inserted
        out.insert(pick(out.size() + 1), kTokens[pick(kTokens.size())]);
        break;
      case 2: {  // a span deleted
        const std::size_t a = pick(out.size() + 1);
        out.erase(a, pick(40));
        break;
      }
      case 3:  // a line duplicated
        if (!lines.empty()) {
          const std::size_t i = pick(lines.size());
          lines.insert(lines.begin() + static_cast<long>(i), lines[i]);
          out = join_lines(lines);
        }
        break;
      case 4:  // a line dropped (a gap in a recording's times)
        if (!lines.empty()) {
          lines.erase(lines.begin() + static_cast<long>(pick(lines.size())));
          out = join_lines(lines);
        }
        break;
      case 5:  // two lines swapped
        if (lines.size() > 1) {
          std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
          out = join_lines(lines);
        }
        break;
      case 6: {  // a line of another seed spliced in
        const std::vector<std::string> other = split_lines(corpus[pick(corpus.size())]);
        if (!other.empty()) {
          lines.insert(lines.begin() + static_cast<long>(pick(lines.size() + 1)), other[pick(other.size())]);
          out = join_lines(lines);
        }
        break;
      }
      case 7:  // truncated
        out.resize(pick(out.size() + 1));
        break;
      default: {  // a number (or, in a CSV, a cell) replaced by a token
        std::vector<std::size_t> starts;
        for (std::size_t i = 0; i < out.size(); ++i)
          if ((csv && (i == 0 || out[i - 1] == ',' || out[i - 1] == '\n')) ||
              (!csv && std::isdigit(static_cast<unsigned char>(out[i])) && (i == 0 || !std::isalnum(static_cast<unsigned char>(out[i - 1])))))
            starts.push_back(i);
        if (starts.empty()) break;
        const std::size_t a = starts[pick(starts.size())];
        std::size_t b = a;
        while (b < out.size() && out[b] != ',' && out[b] != '\n' && (csv || out[b] != ' ') && out[b] != ']' && out[b] != '}') ++b;
        out.replace(a, b - a, kTokens[pick(12)]);
      }
    }
  }
  return out;
}

// What one target does with an input: nothing (accepted), InputError (refused), or anything else (a finding).
enum class Allowed { InputErrorOnly, AnyFlexlinkError };

struct Finding {
  long iteration = -1;
  std::string what;
};

// Runs `n` mutations of the seeds through `target`; the first finding (a foreign exception or an input that took
// longer than `hang_seconds`) is returned and its input written to a file.
Finding fuzz(const std::string& name, const std::vector<std::string>& seeds, long n, std::uint64_t seed, bool csv,
             const std::function<void(const std::string&)>& target, Allowed allowed, double hang_seconds = 10.0,
             long* accepted = nullptr) {
  std::mt19937_64 rng(seed);
  const bool keep = std::getenv("FLEXLINK_FUZZ_KEEP") != nullptr;  // each input to a file first: a crash leaves it
  for (long k = 0; k < n; ++k) {
    const std::string input = mutate(seeds[k % seeds.size()], rng, seeds, csv);
    if (keep) std::ofstream("fuzz-current-" + name + ".txt", std::ios::binary | std::ios::trunc) << input;
    std::string what;
    const auto start = std::chrono::steady_clock::now();
    try {
      target(input);
      if (accepted) ++*accepted;
    } catch (const InputError&) {
    } catch (const Error& e) {
      if (allowed == Allowed::InputErrorOnly) what = std::string("flexlink::Error that is not an InputError: ") + e.what();
    } catch (const std::exception& e) {
      what = std::string("foreign exception: ") + e.what();
    } catch (...) {
      what = "an exception that is not a std::exception";
    }
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (what.empty() && took > hang_seconds) what = "took " + std::to_string(took) + " s (a hang?)";
    if (!what.empty()) {
      const std::string file = "fuzz-finding-" + name + "-" + std::to_string(k) + ".txt";
      std::ofstream(file, std::ios::binary) << input;
      return {k, what + " (input written to " + file + ")"};
    }
  }
  return {};
}

std::vector<std::string> scenario_seeds() {
  std::vector<std::string> seeds;
  for (const auto& folder : {fs::path(test::source_dir()) / "data/scenarios", fs::path(test::source_dir()) / "data/recordings",
                             fs::path(test::test_data_dir()) / "scenarios", fs::path(test::test_data_dir()) / "scenarios/malformed"})
    for (const auto& e : fs::directory_iterator(folder))
      if (e.path().extension() == ".yaml") seeds.push_back(read_file(e.path()));
  return seeds;
}

// A recording cut to its first `rows` rows (the readers' checks do not need more, and it keeps the runs short).
std::string head_of(const fs::path& p, std::size_t rows) {
  std::vector<std::string> lines = split_lines(read_file(p));
  if (lines.size() > rows + 1) lines.resize(rows + 1);
  return join_lines(lines);
}

}  // namespace

TEST(FuzzHarness, ReportsAForeignExceptionAndKeepsTheInput) {
  // the harness itself: a target that throws std::out_of_range on inputs containing "inf" is a finding, one that
  // throws InputError on "null" is not
  const Finding f = fuzz("selfcheck", {"abc: 1\n"}, 500, 1, false, [](const std::string& s) {
    if (s.find("null") != std::string::npos) throw InputError("null");
    if (s.find("inf") != std::string::npos) throw std::out_of_range("inf");
  }, Allowed::InputErrorOnly);
  ASSERT_GE(f.iteration, 0) << "500 mutations never produced an 'inf'";
  EXPECT_NE(f.what.find("foreign exception: inf"), std::string::npos) << f.what;
  EXPECT_NE(read_file("fuzz-finding-selfcheck-" + std::to_string(f.iteration) + ".txt").find("inf"), std::string::npos);
  fs::remove("fuzz-finding-selfcheck-" + std::to_string(f.iteration) + ".txt");
}

TEST(Fuzz, ScenarioLoaderAndPlantBuildRefuseOrAccept) {
  const std::vector<std::string> seeds = scenario_seeds();
  ASSERT_GE(seeds.size(), 100u);  // the shipped scenarios, the proof nominals and every malformed one
  const std::string base = test::source_dir() + "/data/scenarios";
  long accepted = 0;
  // loading throws only InputError; a plant built from what loaded throws only flexlink errors
  const Finding load = fuzz("scenario", seeds, iterations(), 20261221, false, [&](const std::string& text) {
    parse_scenario(text, "<fuzz>", base);
  }, Allowed::InputErrorOnly, 10.0, &accepted);
  EXPECT_LT(load.iteration, 0) << "iteration " << load.iteration << ": " << load.what;
  EXPECT_GT(accepted, iterations() / 50) << "almost no mutation loads: the fuzzer only tests the first line";
  const Finding plant = fuzz("plant", seeds, iterations() / 5, 20261222, false, [&](const std::string& text) {
    const Scenario s = parse_scenario(text, "<fuzz>", base);
    scenario_plant(s);
  }, Allowed::AnyFlexlinkError);
  EXPECT_LT(plant.iteration, 0) << "iteration " << plant.iteration << ": " << plant.what;
}

TEST(Fuzz, RecordingReaderRefusesOrAcceptsAndNothingNonFiniteGetsThrough) {
  const fs::path rec = fs::path(test::source_dir()) / "data/recordings";
  const Scenario open = load_scenario((rec / "nominal_open.yaml").string());
  const Scenario closed = load_scenario((rec / "nominal_closed.yaml").string());
  const std::vector<std::string> seeds = {head_of(rec / "open_payload_mass.csv", 300), head_of(rec / "closed_clean.csv", 300)};
  const fs::path file = fs::temp_directory_path() / ("flexlink_fuzz_" + std::to_string(::getpid()) + ".csv");
  long accepted = 0, calls = 0;
  const Finding f = fuzz("recording", seeds, iterations(), 7, true, [&](const std::string& text) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
    // input k is a mutation of seed k % 2: read it against that seed's scenario (open loop, or the closed PD loop)
    const Recording r = load_recording(file.string(), calls++ % 2 == 0 ? open : closed);
    // what loads is usable: times finite and increasing, inputs finite, channels finite or NaN (missing)
    for (std::size_t k = 0; k < r.t.size(); ++k)
      if (!std::isfinite(r.t[k]) || (k && !(r.t[k] > r.t[k - 1]))) throw std::logic_error("bad time at row " + std::to_string(k));
    for (const auto& u : r.inputs)
      for (double v : u)
        if (!std::isfinite(v)) throw std::logic_error("non-finite input accepted");
    for (const auto& c : r.channels)
      for (double v : c)
        if (std::isinf(v) || std::fabs(v) > 1e150) throw std::logic_error("value beyond any model accepted");
  }, Allowed::InputErrorOnly, 10.0, &accepted);
  fs::remove(file);
  EXPECT_LT(f.iteration, 0) << "iteration " << f.iteration << ": " << f.what;
  EXPECT_GT(accepted, iterations() / 50);
}

TEST(Fuzz, FlexdiagOptionsRefuseOrAccept) {
  // argument lists as lines (one argument per line), mutated like text
  const std::vector<std::string> seeds = {
      "--scenario\ns.yaml\n--recording\nr.csv\n--out\nd\n",
      "--scenario\ns.yaml\n--recording\nr.csv\n-o\nd\n--threads\n2\n--segment\n0.5\n--replay\nmultiple_shooting\n",
      "--scenario\ns.yaml\n--recording\nr.csv\n--out\nd\n--input-column\ni1_cmd,i2_cmd\n--quiet\n--replay\nclosed_loop\n"};
  long accepted = 0;
  const Finding f = fuzz("options", seeds, iterations() * 4, 11, false, [](const std::string& text) {
    const app::DiagArgs a = app::parse_flexdiag_args(split_lines(text), 2);
    if (a.options.threads < 1 || a.options.threads > 1024 || !(a.options.segment_duration >= 0.05) ||
        !std::isfinite(a.options.segment_duration))
      throw std::logic_error("an option value outside its range was accepted");
    for (const std::string& c : a.input_columns)
      if (c.empty()) throw std::logic_error("an empty input column was accepted");
  }, Allowed::InputErrorOnly, 10.0, &accepted);
  EXPECT_LT(f.iteration, 0) << "iteration " << f.iteration << ": " << f.what;
  EXPECT_GT(accepted, iterations() / 20);
}
