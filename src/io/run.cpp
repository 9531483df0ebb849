#include "flexlink/io/run.hpp"

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/planner.hpp"

namespace flexlink {

void read_input_file(InputSpec& input) {
  if (input.kind != InputKind::File || !input.times.empty()) return;
  const CsvTable table = read_csv(input.file);
  input.times = table.column("t", input.file);
  input.samples.clear();
  for (const std::string& name : input.columns) input.samples.push_back(table.column(name, input.file));
}

std::unique_ptr<Plant> scenario_plant(const Scenario& scenario) {
  if (scenario.contact.active()) return std::make_unique<MultilinkPlant>(scenario.arm);
  return make_plant(scenario.arm);
}

SimulationResult simulate(const Scenario& scenario) { return simulate(*scenario_plant(scenario), scenario); }

namespace {
// Runs the scenario under `given`, or under its own controller section when `own` (a trajectory section becomes
// the feedforward input, and the reference of that controller).
SimulationResult run(const Plant& plant, const Scenario& scenario, Controller* given, bool own) {
  Scenario planned;
  if (scenario.trajectory.kind != TrajectoryKind::None && scenario.input.kind == InputKind::None) {
    planned = scenario;
    apply_plan(plan_torque(scenario), planned);
  }
  const Scenario& s = planned.trajectory.kind != TrajectoryKind::None ? planned : scenario;
  std::unique_ptr<Controller> made;
  if (own) made = make_controller(s.controller, s.sensors, &plant);
  return simulate(plant, simulation_setup(s), own ? made.get() : given);
}
}  // namespace

SimulationResult simulate(const Plant& plant, const Scenario& scenario) { return run(plant, scenario, nullptr, true); }

SimulationResult simulate(const Plant& plant, const Scenario& scenario, Controller* controller) {
  return run(plant, scenario, controller, false);
}

SimulationSetup simulation_setup(const Scenario& s) {
  SimulationSetup setup;
  setup.initial = s.initial;
  setup.input = s.input;
  read_input_file(setup.input);
  setup.sensors = s.sensors;
  setup.options = s.simulate;
  setup.energy = s.output.energy;
  setup.contact = s.contact;
  return setup;
}

}  // namespace flexlink
