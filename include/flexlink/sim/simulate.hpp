#pragma once
/// \file simulate.hpp
/// Time simulation of a Plant with SUNDIALS CVODE (BDF + dense Newton, or Adams + fixed point), an
/// open-loop input, any Controller (flexlink/control/controller.hpp) — continuous, evaluated in the
/// right-hand side, or sampled at its rate with zero-order hold — and sensors, sampled on a uniform output
/// grid. The integrator is restarted (CVodeReInit) at every input discontinuity and controller sample, so no
/// step straddles a jump of u. Where the plant between those events is linear time-invariant and the torque is
/// held (the one-link model without gravity, Coulomb friction or drive dynamics; zoh or piecewise-constant inputs;
/// a sampled or no controller) the state instead advances exactly, x ← Φ(h)x + Γ(h)u with (Φ, Γ) of
/// zoh_discretisation() for each interval length h (SimulationOptions::method; SimulationStats::exact says which
/// path ran).
///
/// Contact (SimulationSetup::contact, Rocco-Book (3)-(10)): the tip moves freely until it reaches a surface (CVODE
/// root finding on the gaps Φ_k), an impact law (plastic unless `restitution`) puts it on, and the constrained model
/// runs — the reduced ODE (9) on CVODE with q_r1 solved from Φ = 0 by Newton, or the stabilised index-2 DAE on IDA,
/// both restarted from consistent states (λ from (10), q̈ from (9)) — until a multiplier λ_k reaches zero (root
/// finding again), where the tip leaves the surface. The table then ends with `contact` (surfaces touched), and per
/// surface `lambdaK` (normal force [N], 0 when free) and `gapK` [m]. Contact runs need the multilink model and
/// torque-driven joints (no drive states), and a controller that does not read the tip acceleration; one that reads
/// the contact forces (Measurement::contact_force, the multipliers under the torque in force) must be sampled.
///
/// Sampling convention (DESIGN.md): the row at t_k holds the state at t_k, `tau` is the torque applied
/// from t_k on, and sensors are read just before input sample k is applied (tip acceleration uses the
/// torque in force on [t_{k−1}, t_k)).

#include <string>
#include <vector>

#include "flexlink/control/controller.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/dynamics/plant.hpp"
#include "flexlink/sim/options.hpp"
#include "flexlink/sim/sensors.hpp"
#include "flexlink/sim/setup.hpp"
#include "flexlink/table.hpp"

namespace flexlink {

struct SimulationStats {
  long steps = 0;           //!< CVODE internal steps
  long rhs_evaluations = 0; //!< right-hand side calls (including difference-quotient Jacobians)
  long restarts = 0;        //!< CVodeReInit calls at discontinuities
  double final_time = 0.0;  //!< [s]
  long saturated_rows = 0;  //!< output rows where a commanded torque exceeded SimulationOptions::torque_limit
  double peak_demand = 0.0; //!< the largest commanded |τ_j| before the limit, over the rows [N m]
  long noisy_samples = 0;   //!< controller samples that saw measurement noise
  bool exact = false;       //!< the exact discretisation ran (steps then counts its intervals), not CVODE
  std::string exact_blocker;  //!< why it did not apply ("" when it did)
};

//! A change of contact: the tip reached a surface (make) or its multiplier reached zero (break).
struct ContactEvent {
  double t = 0.0;             //!< [s], from the integrator's root finding
  std::string surface;        //!< its name
  bool make = true;           //!< true: contact made; false: broken
  double normal_speed = 0.0;  //!< make: the tip's approach speed −n·ṗ before the impact [m/s]
  bool stayed = true;         //!< make: the tip stayed on (plastic) rather than bouncing or pulling away at once
};

struct SimulationResult {
  CsvTable table;  //!< columns per DESIGN.md: t, theta…, dtheta…, delta…, ddelta…, tau…, tip_x, tip_y, sensors, energies
  SimulationStats stats;
  int joints = 0, dofs = 0;         //!< of the simulated plant
  std::size_t sensor_channels = 0;  //!< sensor columns (after tip_y)
  std::string controller;           //!< the controller's describe() after the run ("" open loop)
  std::vector<ContactEvent> contact_events;  //!< makes and breaks, in time order (contact runs)
  std::size_t contact_surfaces = 0;  //!< surfaces of a contact run (its table ends with contact, lambda…, gap…)

  //! The output times t_k (rows).
  Eigen::VectorXd t() const;
  //! q(t_k): rows × dofs, in the order of q (θ…, δ…).
  Eigen::MatrixXd q() const;
  //! q̇(t_k): rows × dofs.
  Eigen::MatrixXd qd() const;
  //! The commanded joint torques from t_k on (input + controller): rows × joints.
  Eigen::MatrixXd u() const;
  //! The sensor channels (sensor_columns() order): rows × sensor_channels.
  Eigen::MatrixXd sensors() const;
  //! The normal forces λ_k [N] of a contact run (0 off the surface): rows × contact_surfaces.
  Eigen::MatrixXd contact_forces() const;
};

//! What a simulation needs besides the plant and the controller.
struct SimulationSetup {
  InitialSpec initial;              //!< q(0), q̇(0); empty vectors are zeros
  InputSpec input;                  //!< open-loop torque, added to the controller's
  std::vector<SensorSpec> sensors;  //!< recorded channels (and what a controller may read)
  SimulationOptions options;        //!< duration, integrator, tolerances, output rate
  bool energy = false;              //!< add kinetic_energy and potential_energy columns
  ContactSpec contact;              //!< surfaces the tip may touch (empty: free motion)
};

//! Simulates `plant` from `setup` under `controller` (nullptr: open loop), which is reset() first and then
//! driven as controller.hpp says. The arm's drive (JointSpec::actuator) passes the command to the joints.
//! Throws InputError for sizes that do not match the plant or a controller that reads what the setup does not
//! measure, and SolverError (with the simulated time) when CVODE fails.
SimulationResult simulate(const Plant& plant, const SimulationSetup& setup, Controller* controller = nullptr);


//! Column names of a simulation of `plant` with these sensors (the CSV header).
std::vector<std::string> output_columns(const Plant& plant, const std::vector<SensorSpec>& sensors, bool energy);

}  // namespace flexlink
