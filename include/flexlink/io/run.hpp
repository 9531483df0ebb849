#pragma once
/// \file run.hpp
/// A scenario run: where the YAML aggregate meets the simulator. The scenario's trajectory is planned (its
/// torque the feedforward, its hub angle the controller's reference), its controller section made into a
/// Controller, its input file read, and sim/simulate.hpp driven with them.

#include <memory>
#include <string>

#include "flexlink/io/scenario.hpp"
#include "flexlink/sim/simulate.hpp"

namespace flexlink {

//! Reads a file input's `t` column and its `columns` into `input.times` and `input.samples` (InputError
//! "FILE: row R, column 'NAME': …" for a bad file); other kinds are left as they are.
void read_input_file(InputSpec& input);

//! The scenario's initial state, input (its file read), sensors, `simulate` options and output.energy.
SimulationSetup simulation_setup(const Scenario& scenario);

//! Simulates `plant` under the scenario: its trajectory (planned, as feedforward and the controller's
//! reference), its controller (make_controller()) and simulation_setup() (the scenario's arm is not used:
//! the plant carries its own).
SimulationResult simulate(const Plant& plant, const Scenario& scenario);

//! The same with `controller` in place of the scenario's controller section (nullptr: open loop). The trajectory
//! is still planned into the feedforward; `controller` is reset() by the simulator and gets no reference from it.
SimulationResult simulate(const Plant& plant, const Scenario& scenario, Controller* controller);

//! The plant a run of the scenario needs: make_plant(arm), or the multilink model when the scenario has contact
//! (the tip kinematics of constraints are the multilink model's, also for one link).
std::unique_ptr<Plant> scenario_plant(const Scenario& scenario);

//! Builds the plant with scenario_plant() and simulates it.
SimulationResult simulate(const Scenario& scenario);

//! One paragraph saying what was simulated: the arm and its modes, input, controller, integrator and
//! its statistics, and a few figures of the motion (final angles, peak tip deflection).
std::string simulation_summary(const Plant& plant, const Scenario& scenario, const SimulationResult& result,
                               const std::string& output_path);

}  // namespace flexlink
