#pragma once
/// \file make_controller.hpp
/// The scenario's `controller` section as a Controller object.

#include <memory>

#include "flexlink/control/controller.hpp"
#include "flexlink/io/scenario.hpp"

namespace flexlink {

//! The controller the section describes (a JointPd for `joint_pd`), or nullptr for none.
std::unique_ptr<Controller> make_controller(const ControllerSpec& spec);

}  // namespace flexlink
