#pragma once
/// \file options.hpp
/// Integrator settings; the scenario's `simulate` section fills this struct.

#include <string>
#include <utility>
#include <vector>

namespace flexlink {

enum class Integrator {
  CvodeBdf,    ///< CVODE, variable-order BDF with Newton iterations and a dense linear solver (stiff arms)
  CvodeAdams,  ///< CVODE, Adams-Moulton with fixed-point iterations (non-stiff, cheap steps)
};

//! How simulate() advances the state: `Auto` takes the exact discretisation wherever it applies (simulate.hpp),
//! `Cvode` always integrates, `Exact` insists (InputError saying why when it does not apply).
enum class SimulationMethod { Auto, Cvode, Exact };

struct SimulationOptions {
  double duration = 1.0;         //!< simulated time span from t = 0 [s]
  Integrator integrator = Integrator::CvodeBdf;
  SimulationMethod method = SimulationMethod::Auto;
  double rtol = 1e-8;            //!< CVODE relative tolerance
  double atol = 1e-10;           //!< CVODE absolute tolerance (same for every state)
  double output_rate = 1000.0;   //!< rows per second in the output [Hz]
  double max_step = 0.0;         //!< largest internal step [s]; 0 lets CVODE choose
  long max_steps = 100000;       //!< internal steps allowed between two outputs before giving up
  //! The amplifier's saturation |τ_j| ≤ limit_j of the commanded torque (open-loop input + controller) before
  //! the drive [N m]: one per joint, one for all, or empty (none).
  std::vector<double> torque_limit;
  //! Measurement noise a sampled controller sees (white, Gaussian, drawn per sample; the recorded rows stay
  //! noise-free so the loop's response is seen undisturbed): σ of each encoder angle [rad] and rate [rad/s],
  //! σ per named sensor channel (its unit), and the generator's seed (std::mt19937_64).
  double noise_joint_angle = 0.0;
  double noise_joint_rate = 0.0;
  std::vector<std::pair<std::string, double>> noise_sensors;
  unsigned long long noise_seed = 1;
};

const char* to_string(Integrator integrator);

}  // namespace flexlink
