#pragma once
/// \file make_controller.hpp
/// The scenario's `controller` section as a Controller object.

#include <memory>
#include <vector>

#include "flexlink/control/controller.hpp"
#include "flexlink/io/scenario.hpp"

namespace flexlink {

//! The controller the section describes (any ControllerKind), or nullptr for none. `sensors` are the scenario's: a
//! state-feedback observer reads its outputs through them. `plant` is the model an inversion_feedforward's nominal
//! and a nonlinear_regulator's π are computed on (required for those laws: InputError without it).
std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, const std::vector<SensorSpec>& sensors = {},
                                            const Plant* plant = nullptr);

}  // namespace flexlink
