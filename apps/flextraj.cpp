// flextraj SCENARIO [-o traj.csv]: plan the scenario's rest-to-rest trajectory, write it, report on it.
#include "app_main.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/planner.hpp"

static const char* kUsage =
    "usage: flextraj SCENARIO.yaml [-o TRAJ.csv] [--quiet]\n"
    "Plans the scenario's trajectory section (type: polynomial | smooth_bang_bang | input_shaped |\n"
    "frequency_inversion | optimal) for a one-link arm, writes t,tau1,theta1 (the hub angle; flat-output\n"
    "plans add y,delta1_1,... in the planner's unconstrained modes, optimal plans delta1_1,... in the\n"
    "scenario's basis) at simulate.output_rate, and prints a summary\n"
    "on stderr: peak torque,\n"
    "duration, the rigid-body bound T_min = 2 sqrt(J dtheta / tau_max) of (13) and the ratio to it, and the\n"
    "residual vibration when the plan is simulated open loop on the scenario's full model.\n"
    "The output file is -o, else NAME_traj.csv in the current folder; '-o -' writes to stdout.\n"
    "Exit codes: 0 success, 1 failure while running, 2 bad input.\n";

int main(int argc, char** argv) {
  return flexlink::app::run(argc, argv, "flextraj", kUsage, [](const std::vector<std::string>& args) {
    const flexlink::app::ScenarioArgs a = flexlink::app::parse_scenario_args(args);
    std::string out = a.output;
    const bool quiet = a.quiet;
    const flexlink::Scenario s = flexlink::load_scenario(a.scenario);
    if (s.trajectory.kind == flexlink::TrajectoryKind::None)
      throw flexlink::InputError(a.scenario + ": no trajectory section to plan");
    if (out.empty()) out = s.name + "_traj.csv";
    const auto plan = flexlink::plan_torque(s);
    const flexlink::PlanReport report = flexlink::report_plan(*plan, s);
    flexlink::write_csv(flexlink::plan_table(*plan, s.simulate.output_rate), out);
    if (!quiet) std::cerr << report.summary << "\n";
    return 0;
  });
}
