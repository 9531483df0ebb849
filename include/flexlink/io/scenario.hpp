#pragma once
/// \file scenario.hpp
/// Scenario contract v1 (DESIGN.md): a YAML file describing an arm, its initial state, its input or
/// controller, its sensors and the simulation. Loading is strict: an unknown key, a wrong type, a
/// missing required key or a non-physical value throws InputError naming the key and its line:column.
/// Nothing below this header includes yaml-cpp; the loader only fills plain structs.

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "flexlink/control/inversion.hpp"
#include "flexlink/control/nonlinear_regulator.hpp"
#include "flexlink/control/state_feedback.hpp"
#include "flexlink/model/arm.hpp"
#include "flexlink/sim/options.hpp"
#include "flexlink/sim/setup.hpp"
#include "flexlink/traj/optimal_kind.hpp"
#include "flexlink/traj/shaper_kind.hpp"

namespace flexlink {

enum class TrajectoryKind {
  None,
  Polynomial,      ///< flat-output polynomial of degree 4 n_e + 5 (seed 003 sect. 4)
  SmoothBangBang,  ///< five-phase smooth bang-bang with two-stage scaling (seed 003 sect. 4)
  InputShaped,     ///< rigid bang-bang/trapezoid torque convolved with ZV/ZVD/EI shapers (Singer-Seering)
  FrequencyInversion,  ///< non-causal inversion of the tip angle (6.135)-(6.142), starts before the motion
  Optimal,         ///< minimum time / peak / energy by multiple shooting with Ipopt or NLopt (optimal_planner.hpp)
  WienerFeedforward,  ///< Feliu's motor-angle reference Ĝ_n P_p (seed 002 (16)-(18)) for a joint PD to track
};

//! A planned rest-to-rest motion of a one-link arm; its torque is applied as feedforward and a
//! controller, if any, tracks its hub angle.
struct TrajectorySpec {
  TrajectoryKind kind = TrajectoryKind::None;
  std::vector<double> displacement;  //!< Δθ [rad], one per joint
  double duration = 0.0;             //!< T [s]; 0 with smooth_bang_bang: from tau_max (case (b))
  double tau_max = 0.0;              //!< [N m] (smooth_bang_bang case (b))
  double start_fraction = 0.2;       //!< T̃_S
  double mid_fraction = 0.2;         //!< T̃_M
  int modes = 0;                     //!< n_e of the planner / modes shaped (0: the link's mode count)
  ShaperKind shaper = ShaperKind::ZVD;                    //!< input_shaped
  RigidCommandKind command = RigidCommandKind::BangBang;  //!< input_shaped: the rigid command shaped
  double tolerance = 0.05;                                //!< input_shaped, shaper ei: V_tol
  OptimalObjective objective = OptimalObjective::MinimumTime;  //!< optimal (tau_max: the bound; duration: T)
  int intervals = 200;                                         //!< optimal: N shooting intervals
  OptimalSolver solver = OptimalSolver::Ipopt;                 //!< optimal
  HessianKind hessian = HessianKind::Exact;                    //!< optimal, solver ipopt
  double acceleration = 0.0;  //!< wiener_feedforward: the quasi-parabolic profile's level A [rad/s²]
  double snap = 0.0;          //!< wiener_feedforward: its fourth derivative C [rad/s⁴]
};

enum class ControllerKind {
  None, JointPd, StateFeedback, Inversion, InversionFeedforward, TipRegulation, TwoTimeScale, NonlinearRegulator, NestedLoop,
  RigFeedback, ForcePosition
};

//! The `controller` section: joint_pd — u = K_P (θ_d − θ) − K_D θ̇ (6.85), optionally sampled at `rate` with
//! zero-order hold; state_feedback — u = u_d + F Δx (6.103), control/state_feedback.hpp.
struct ControllerSpec {
  ControllerKind kind = ControllerKind::None;
  std::vector<double> kp;        //!< joint_pd: [N m/rad], one per joint
  std::vector<double> kd;        //!< joint_pd: [N m s/rad]
  std::vector<double> setpoint;  //!< θ_d [rad]
  double rate = 0.0;             //!< sampling rate [Hz]; 0 = continuous-time law
  //! Add the gravity torque at the set point, u_d = g_θ(θ_d, δ_d) with K δ_d + g_δ(θ_d, δ_d) = 0 (6.85)-(6.86).
  bool gravity_compensation = false;
  //! Sampled law only: the rate as a digital controller gets it, (θ_k − θ_{k−1})·rate from the encoder
  //! readings (0 at the first sample), instead of the true joint rate.
  bool rate_from_encoder = false;
  //! Optional moving reference (θ_d(t), θ̇_d(t)); the law then is K_P (θ_d − θ) + K_D (θ̇_d − θ̇).
  std::function<void(double, Eigen::Ref<Eigen::VectorXd>, Eigen::Ref<Eigen::VectorXd>)> reference;

  // state_feedback (StateFeedbackDesign's fields)
  FeedbackDesign design = FeedbackDesign::Lqr;
  std::vector<double> q_weight, r_weight;          //!< LQR diagonals: 2 × coordinates, one per joint
  std::vector<std::complex<double>> poles;         //!< closed-loop poles (2 × coordinates)
  bool pure_damping = false, decentralised = false;
  std::vector<std::string> observer_outputs;       //!< sensor channels; empty: full state
  std::vector<std::complex<double>> observer_poles;
  double observer_speed = 3.0;
  double observer_warmup = 0.0;                    //!< [s]

  // inversion, inversion_feedforward (control/inversion.hpp): kp [1/s²], kd [1/s] of (6.110)
  InversionOutput output = InversionOutput::Joints;  //!< inversion only
  bool scheduled_gains = true;                       //!< inversion_feedforward: (6.120)-(6.121), else (6.122)
  bool quintic = false;                              //!< a `reference: {type: quintic, …}` was given
  std::vector<double> reference_from, reference_to;  //!< θ at its start (initial.theta) and end [rad]
  double reference_start = 0.0, reference_duration = 0.0;  //!< [s]
  double nominal_duration = 0.0;                     //!< inversion_feedforward: the nominal's length (simulate.duration)

  // tip_regulation (control/tip_regulation.hpp): kp, kd of the joint PD
  std::vector<double> tip;                           //!< p_d [m]
  bool elbow_positive = true;

  // two_time_scale (control/two_time_scale.hpp): kp, kd, setpoint or the quintic reference as for inversion
  std::vector<std::complex<double>> fast_poles;      //!< 2 × deflection coordinates; empty: fast_damping
  double fast_damping = 0.7;
  bool fast_rate_from_deflection = false;            //!< `fast_rate: backward_difference`

  // nonlinear_regulator (control/nonlinear_regulator.hpp): the exosystem, π's degree, F (kp, kd or q, r)
  RegulatorOutput regulator_output = RegulatorOutput::Tip;
  RegulatorFeedback regulator_feedback = RegulatorFeedback::JointPd;
  int degree = 1;
  double exo_period = 0.0;                           //!< [s]
  bool go_and_return = false;                        //!< `reference: {type: go_and_return}`, else fourier
  std::vector<double> exo_offset;                    //!< fourier: y₀ [rad], one per joint
  std::vector<std::vector<double>> exo_cos, exo_sin; //!< fourier: a_k, b_k per harmonic, one per joint
  std::vector<double> move_displacement;             //!< go_and_return: Δy [rad], one per joint
  double move_duration = 0.0, move_start = 0.0;      //!< go_and_return [s]
  int move_order = 6, harmonics = 0;                 //!< smoothstep order; Fourier terms kept

  // nested_loop (control/nested_loop.hpp): NestedLoopGains' fields and the tip profile
  std::vector<std::string> masses;                   //!< point_angle channels, hub to tip
  bool motor_step = false;                           //!< `motor_step:` the inner loop alone, θ_mr a step
  double motor_step_size = 0.0;                      //!< [rad]
  double profile_displacement = 0.0, profile_acceleration = 0.0, profile_snap = 0.0, profile_from = 0.0;
  int outer_every = 2;
  double bandwidth = 100.0, damping = 0.8, coulomb = 0.0, coulomb_velocity = 0.01;
  bool coupling = true, feedforward = true;
  double payload = -1.0;                             //!< the tip mass the feedforward is tuned for (37) [kg]; < 0: the model's

  // rig_feedback (control/rig_feedback.hpp): K per joint on (θ, α, θ̇, α̇), α's channels, the derivative filter,
  // θ_ref from a recording's columns (or the setpoint)
  std::vector<std::vector<double>> rig_gains;
  std::vector<std::string> deflection_channels;
  double filter_frequency = 40.0, filter_damping = 0.9;
  std::string reference_file;                        //!< resolved path; empty: the setpoint
  std::vector<std::string> reference_columns;        //!< one per joint

  // force_position (control/force_position.hpp): kp, kd (optional), bandwidth/damping of the position loops,
  // setpoint q^M, fast_damping, rate; the force loop on the contact section's surfaces
  std::vector<double> force_setpoint;                //!< λ_d [N], one per contact surface
  double force_gain = 30.0, force_start = 0.0;       //!< K_I^F [1/s]; when the loop closes [s]
  bool fast_control = true, fast_design_free = false, chord_angles = false;
  bool fast_under_slow_loop = false;  //!< force_position `fast_model: slow_loop_closed`
  double fast_filter = 0.0;                          //!< ζ̄'s low pass [rad/s]; 0: the position bandwidth
  std::vector<Surface> force_surfaces;               //!< the contact section's surfaces (filled by the loader)
};

struct OutputSpec {
  std::string file;     //!< default output CSV (resolved relative to the scenario's folder); may be empty
  bool energy = false;  //!< add kinetic_energy and potential_energy columns
};

struct Scenario {
  std::string name;
  std::string path;  //!< the file it was loaded from ("" when parsed from a string)
  ArmSpec arm;
  InitialSpec initial;
  InputSpec input;
  ControllerSpec controller;
  TrajectorySpec trajectory;
  std::vector<SensorSpec> sensors;
  SimulationOptions simulate;
  OutputSpec output;
  ContactSpec contact;  //!< `contact`: surfaces the tip may touch (README "Contact")
};

//! Loads and validates a scenario file; throws InputError "FILE:LINE:COL: KEY: what is wrong".
Scenario load_scenario(const std::string& path);

//! Same from YAML text; `origin` stands in for the file name in messages, `base_dir` resolves files.
Scenario parse_scenario(const std::string& yaml_text, const std::string& origin = "<string>",
                        const std::string& base_dir = ".");

}  // namespace flexlink
