// flexdiag's speed target (issue #6): a 20 s recording at 1 kHz diagnosed with every candidate in under 60 s on
// the 2-core machine. The recording is made here on the truth plant (nominal_closed.yaml: the digital PD move,
// Coulomb friction 0.004 N m concealed, seed 5, kept 20 s at 1 kHz); the diagnosis runs with its defaults
// (2 threads). One iteration: the figure is the wall time of one diagnosis.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/ident/recording.hpp"
#include "flexlink/truth/truth_plant.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/scenario.hpp"

using namespace flexlink;

static void Diagnosis20sAt1kHz(benchmark::State& state) {
  Scenario nominal = load_scenario(std::string(FLEXLINK_SOURCE_DIR) + "/data/recordings/nominal_closed.yaml");
  nominal.simulate.duration = 20.0;
  nominal.simulate.output_rate = 1000.0;
  TruthEffects fx;
  parse_truth_effect("coulomb_friction:torque=0.004", nominal, fx);
  TruthOptions opt;
  opt.seed = 5;
  const std::string path = (std::filesystem::temp_directory_path() / "flexlink_bench_diag_20s.csv").string();
  write_csv(record_truth(nominal, fx, opt).table, path);
  const Recording rec = load_recording(path, nominal);
  std::remove(path.c_str());
  std::string verdict;
  for (auto _ : state) {
    const Diagnosis d = diagnose(nominal, rec);
    verdict = d.verdict;
    benchmark::ClobberMemory();
  }
  state.SetLabel(verdict);
}
BENCHMARK(Diagnosis20sAt1kHz)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
