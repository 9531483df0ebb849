#pragma once
/// \file flexlink.hpp
/// Umbrella header: everything a C++ user of flexlink needs, layer by layer (README "Architecture"). The
/// truth plants (flexlink/truth/, target flexlink_truth) are not part of it.

#include "flexlink/error.hpp"
#include "flexlink/table.hpp"
#include "flexlink/version.hpp"

#include "flexlink/model/arm.hpp"
#include "flexlink/model/motor.hpp"
#include "flexlink/model/surface.hpp"

#include "flexlink/modes/beam_modes.hpp"
#include "flexlink/modes/fem_modes.hpp"
#include "flexlink/modes/lumped_modes.hpp"
#include "flexlink/modes/make_basis.hpp"
#include "flexlink/modes/modal_integrals.hpp"
#include "flexlink/modes/polynomial_modes.hpp"
#include "flexlink/modes/quadrature.hpp"

#include "flexlink/dynamics/constraint.hpp"
#include "flexlink/dynamics/coordinate_partition.hpp"
#include "flexlink/dynamics/discretize.hpp"
#include "flexlink/dynamics/linear_link.hpp"
#include "flexlink/dynamics/linear_system.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/dynamics/plant.hpp"
#include "flexlink/dynamics/transfer.hpp"

#include "flexlink/control/controller.hpp"
#include "flexlink/control/exosystem.hpp"
#include "flexlink/control/force_position.hpp"
#include "flexlink/control/inversion.hpp"
#include "flexlink/control/joint_pd.hpp"
#include "flexlink/control/lqr.hpp"
#include "flexlink/control/nested_loop.hpp"
#include "flexlink/control/nonlinear_regulator.hpp"
#include "flexlink/control/pole_placement.hpp"
#include "flexlink/control/reference.hpp"
#include "flexlink/control/state_feedback.hpp"
#include "flexlink/control/tip_regulation.hpp"
#include "flexlink/control/two_time_scale.hpp"

#include "flexlink/sim/drive_chain.hpp"
#include "flexlink/sim/input_signal.hpp"
#include "flexlink/sim/nominal.hpp"
#include "flexlink/sim/setup.hpp"
#include "flexlink/sim/simulate.hpp"

#include "flexlink/traj/flat_output.hpp"

#include "flexlink/io/csv.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/planner.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/tables.hpp"

#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/ident/identify.hpp"
#include "flexlink/ident/identify_report.hpp"
#include "flexlink/ident/recording.hpp"
#include "flexlink/ident/report.hpp"
