#pragma once
/// \file planner.hpp
/// The scenario's `trajectory` section turned into a plan, and a plan turned into simulation inputs.

#include <memory>

#include "flexlink/io/scenario.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/traj/flat_output.hpp"
#include "flexlink/traj/frequency_inversion.hpp"
#include "flexlink/traj/input_shaping.hpp"
#include "flexlink/traj/optimal_planner.hpp"
#include "flexlink/traj/wiener_feedforward.hpp"

namespace flexlink {

//! The flat-output model (5)-(6) of a scenario's (single, uniform) link: unconstrained modes with its hub
//! and payload, n_e = trajectory.modes (or the link's mode count), the link's modes.damping_ratio (applied to
//! these unconstrained modes: exact when the scenario's basis is `unconstrained`) and the joint's viscous
//! friction. Coulomb friction and Kelvin-Voigt damping are not planned for.
FlatOutputModel planning_model(const Scenario& scenario);

//! The flat-output plan the scenario's trajectory section asks for (polynomial, smooth_bang_bang; InputError
//! when it has none, it is invalid or of another type — plan_torque() gives every type).
FlatOutputPlan plan_trajectory(const Scenario& scenario);

//! The input-shaped command of an `input_shaped` section: the rigid command sized on J = M_θθ of the
//! scenario's linear model, shaped for its first trajectory.modes (default all) modes K φ = ω² M φ with
//! their damping ratios.
InputShapedPlan input_shaped_plan(const Scenario& scenario);

//! The inversion of a `frequency_inversion` section on the scenario's full linear model (all its modes):
//! y_d = Δθ·S_3(t/T) (degree 7) for the tip angle (6.136); the window starts lead() before the motion
//! and the tails are cut at e^{−σt} < 1e-12.
FrequencyInversionPlan frequency_inversion_plan(const Scenario& scenario);

//! The plan of an `optimal` section (optimal_planner.hpp) on the scenario's linear one-link model (OneLinkPlant:
//! all its modes, its basis, modal damping and viscous friction), warm-started from the smooth bang-bang plan
//! with the default fractions.
OptimalPlan optimal_trajectory_plan(const Scenario& scenario);

//! The motor-angle plan of a `wiener_feedforward` section: Feliu's design (16)-(18) on the tip transfer
//! function θ_tip/θ_motor of the scenario's linear model (motor_angle_transfer), applied to the quasi-parabolic
//! profile (displacement, acceleration, snap); the scenario's joint PD tracks it (InputError without one).
WienerMotorPlan wiener_feedforward_plan(const Scenario& scenario);

//! Any trajectory type as a torque plan.
std::shared_ptr<const TorquePlan> plan_torque(const Scenario& scenario);

//! Sets `scenario.input` to the plan's torque (held at 0 after its duration) and, when the scenario has a
//! joint PD, makes it track the plan's hub angle and rate; a plan with an initial state (frequency
//! inversion) also sets `scenario.initial` (θ shifted by the scenario's initial angle). The plan is shared
//! by the returned callbacks. (A FlatOutputPlan pointer converts.)
void apply_plan(const std::shared_ptr<const TorquePlan>& plan, Scenario& scenario);

//! The rigid-body bound T_min = 2 √(J Δθ / τ_max) of seed 003 (13).
double rigid_minimum_time(double J, double displacement, double tau_max);

}  // namespace flexlink

namespace flexlink {

//! What flextraj reports about a plan.
struct PlanReport {
  double duration = 0.0;        //!< T [s]
  double peak_torque = 0.0;     //!< max |τ| [N m]
  double level = 0.0;           //!< bang-bang level (smooth bang-bang), else the peak [N m]
  double rigid_minimum = 0.0;   //!< T_min = 2 √(J Δθ/τ_peak) (13) [s]
  double peak_deflection = 0.0; //!< max |w(ℓ)| during the motion on the full model [m]
  double residual = 0.0;        //!< max |w(ℓ)| after T (for max(1 s, 3 periods of mode 1)) on the full model [m]
  //! The same on the large-motion model (the scenario's modes with geometric stiffening, README "Large motions"),
  //! open-loop plans of a scenario without it; 0 otherwise [m].
  double large_motion_peak = 0.0, large_motion_residual = 0.0;
  double tip_error = 0.0;       //!< wiener_feedforward: max |tip angle − θ_nr| tracked by the joint PD [rad]
  std::string summary;          //!< one paragraph
};

//! The plan's table (t, tau1, theta1 = hub angle; flat-output plans add y, delta1_1…) at the scenario's output rate over [0, T].
CsvTable plan_table(const TorquePlan& plan, double output_rate);

//! Simulates the plan open loop on the scenario's full model (all its modes, its basis, friction, damping)
//! and reports peak torque, duration, the rigid bound and the residual vibration; a wiener_feedforward plan
//! is simulated with the scenario's joint PD tracking it (peak torque: the PD's) and reports the tip's error. An
//! open-loop plan is also replayed on the large-motion model (geometric stiffening on, the same modes), where a
//! plan made on the linear model leaves the vibration a real arm shows (issue #15).
PlanReport report_plan(const TorquePlan& plan, const Scenario& scenario);

}  // namespace flexlink
