// flexsim SCENARIO [-o out.csv]: simulate a scenario, write the CSV, print a summary paragraph.
#include <filesystem>

#include "app_main.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"

static const char* kUsage =
    "usage: flexsim SCENARIO.yaml [-o OUT.csv] [--quiet]\n"
    "Simulates the scenario and writes a CSV (t, theta1.., dtheta1.., delta1_1.., ddelta1_1.., tau1..,\n"
    "tip_x, tip_y, one column per sensor, kinetic_energy and potential_energy with output.energy;\n"
    "with a contact section then contact, lambda1.. [N] and gap1.. [m], one per surface).\n"
    "The output file is -o, else the scenario's output.file, else NAME.csv in the current folder;\n"
    "'-o -' writes to stdout. A one-paragraph summary goes to stderr (--quiet suppresses it).\n"
    "Exit codes: 0 success, 1 failure while running (reported with the simulated time), 2 bad input.\n";

int main(int argc, char** argv) {
  return flexlink::app::run(argc, argv, "flexsim", kUsage, [](const std::vector<std::string>& args) {
    const flexlink::app::ScenarioArgs a = flexlink::app::parse_scenario_args(args);
    std::string out = a.output;
    const bool quiet = a.quiet;
    const flexlink::Scenario scenario = flexlink::load_scenario(a.scenario);
    if (out.empty()) out = !scenario.output.file.empty() ? scenario.output.file : scenario.name + ".csv";
    const auto plant = flexlink::scenario_plant(scenario);
    const flexlink::SimulationResult result = flexlink::simulate(*plant, scenario);
    flexlink::write_csv(result.table, out);
    if (!quiet) std::cerr << flexlink::simulation_summary(*plant, scenario, result, out == "-" ? "stdout" : out) << "\n";
    return 0;
  });
}
