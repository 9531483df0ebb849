#pragma once
/// \file truth_plant.hpp
/// The "truth" plant that makes recordings for the diagnosis (issue #6): a one-link arm of higher fidelity
/// than, and independent of, the modal models flexdiag fits (no modal basis enters its dynamics). Two-link
/// arms: TwoLinkTruthPlant (truth_two_link.hpp), with the same effects, options and record_truth().
///
/// Model. One link rotating in a plane about a revolute joint with hub inertia J_h, uniform or made of
/// sections (piecewise-constant ρ, EI), optional point masses, tip payload (mass M_p, inertia I_p about the
/// tip). The deflection w(x) is discretised by N Hermite-cubic elements (default 24, at least 20 unless
/// asked otherwise in C++) in the hub frame, clamped at x = 0: q = (θ, w_1, w_1', …, w_N, w_N'). The
/// kinematics is geometrically nonlinear: the point x sits at R(θ)(x + u(x), w(x)) with the axial
/// foreshortening u(x) = −½∫₀ˣ w'² dξ, and the kinetic energy ½∫ρ|ṗ|² + ½J_hθ̇² + ½M_p|ṗ(ℓ)|² +
/// ½I_p(θ̇ + ẇ'(ℓ))² is integrated on the elements by 6-point Gauss quadrature (the partial integrals up
/// to each point exactly), so Coriolis, centrifugal and centrifugal-stiffening terms are all kept. Elastic
/// energy ½aᵀKa with the exact element stiffness EI/h³[12 6h −12 6h; …] (Euler-Bernoulli, rotary inertia of
/// the cross-section neglected) plus, with the foreshortening, the exact curvature's ½∫EI w''²w'² (κ = w''(1 +
/// ½w'²) to the kinematics' order; 5-point Gauss per element, exact for its degree 6). Gravity g_0 (the scenario's plus the tilt effect) acts on the link, the
/// point masses and the payload. Integrated with SUNDIALS CVODE BDF (Newton; the Jacobian by difference
/// quotients, cached and refreshed; the linear systems reduced to the velocity block).
///
/// The scenario's nominal physics is part of the truth: joint friction (viscous + smoothed Coulomb of
/// `joints[0].friction`), modal damping ζ_j of `modes.damping_ratio` (mapped onto the FEM: the Rayleigh
/// dissipation ½Σ 2ζ_jω_j η̇_j² of the first `count` FEM modes of the same kind — hub free for the
/// unconstrained and pinned bases, clamped for the others — η_j = v_jᵀMq their mass-normalised
/// amplitudes; the last ratio carries over to the unmodelled FEM modes up to the high-mode cutoff, above
/// which TruthOptions::high_mode_damping applies), gravity, payload. The effects below add to it.
///
/// Joint, actuator and sensors: friction acts on the joint rate (on the motor rate under joint_compliance
/// or backlash, where the encoder — every joint_angle sensor — reads the motor angle θ_m, and θ_m(0) =
/// θ(0)). A joint PD acts on the first joint_angle sensor's measurement (gain, bias, noise, quantisation
/// included) with the backward difference of those measurements as its rate (TruthOptions::
/// rate_from_encoder), plus the scenario's feedforward; gravity compensation is the nominal modal model's.
/// Strain ε = −h w''(x) (Hermite curvature, the element to the right at a node); tip acceleration along the
/// deformed tip normal (−w', 1 + u')/|·|, no gravity pick-up; tip position R(θ)(ℓ + u(ℓ), w(ℓ)).
/// An initial δ of the scenario (its own basis's coordinates) is mapped onto the nodes through that
/// basis's shapes (hub-frame bases only).
///
/// Sampling (as flexsim): the row at t_k holds the state at t_k; the input column holds the command
/// applied from t_k on (zero-order hold until the next command); sensors are read just before the sample
/// is applied (the accelerometer at t_k sees the torque in force on [t_{k−1}, t_k)). Commands are
/// issued at the controller's rate when it is sampled, else at the output rate; the truth applies them
/// with zero-order hold, then delay → dead zone → lag.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "flexlink/io/csv.hpp"
#include "flexlink/io/scenario.hpp"

namespace flexlink {

//! Effects the truth can add to the scenario's nominal physics; all off by default. The member names
//! are the diagnosis vocabulary and the `flexrecord --effect NAME:param=value` names.
struct TruthEffects {
  //! Joint Coulomb friction τ_f = −torque·tanh(θ̇/velocity) (on the motor rate under compliance).
  struct CoulombFriction { double torque = 0.0; double velocity = 0.01; } coulomb_friction;
  //! Joint viscous friction τ_f = −coefficient·θ̇ [N m s/rad].
  struct ViscousFriction { double coefficient = 0.0; } viscous_friction;
  //! Stribeck stiction: τ_f = −torque·exp(−(θ̇/velocity)²)·tanh(θ̇/v_c), torque = F_s − F_c the breakaway
  //! torque above Coulomb [N m], velocity v_s [rad/s], v_c = coulomb_friction.velocity.
  struct Stiction { double torque = 0.0; double velocity = 0.02; } stiction;
  //! Kelvin-Voigt damping D = (2ζ_1/ω_1)K (ω_1 the first clamped FEM frequency): mode j gets ζ_1ω_j/ω_1.
  struct StructuralDamping { double ratio = 0.0; } structural_damping;
  //! Mass [kg] and inertia [kg m²] added to the scenario's payload at the tip.
  struct PayloadMass { double mass = 0.0; double inertia = 0.0; } payload_mass;
  //! Tilt [rad] of the plane of motion: adds (0, −9.81 sin(tilt)) m/s² to the scenario's gravity.
  struct Gravity { double tilt = 0.0; } gravity;
  //! First-order actuator lag τ̇_a = (u − τ_a)/time_constant [s], τ_a(0) = 0.
  struct ActuatorLag { double time_constant = 0.0; } actuator_lag;
  //! Pure delay [s]: the torque applied at t is the command of t − delay (zero before).
  struct TimeDelay { double delay = 0.0; } time_delay;
  //! Gearbox compliance: a motor DOF, J_m θ̈_m = τ − k(θ_m − θ) + τ_f(θ̇_m), the hub gets k(θ_m − θ), the
  //! encoder reads θ_m. motor_inertia 0 means the hub's inertia J_h (or 1e-3 of the link's when J_h = 0).
  struct JointCompliance { double stiffness = 0.0; double motor_inertia = 0.0; } joint_compliance;
  //! Backlash: a dead band of total width `gap` [rad] in the joint spring, its corners smoothed over
  //! ε = 1e-3 gap (torque k·(sp(d − gap/2) − sp(−d − gap/2)), sp(z) = ½(z + √(z² + ε²))). Without
  //! joint_compliance the spring is 100 k_1 (k_1 = ω_1²·J_link, ω_1 the first clamped frequency, J_link =
  //! ∫ρx² + Σm x² + M_pℓ² + I_p) and J_m = 0.1 J_h (1e-3 J_link when J_h = 0).
  struct Backlash { double gap = 0.0; } backlash;
  //! Actuator dead zone: applied = sign(u)·max(|u| − width, 0) [N m].
  struct DeadZone { double width = 0.0; } dead_zone;
  //! EI_true = factor × scenario EI (every section).
  struct StiffnessError { double factor = 1.0; } stiffness_error;
  //! Per sensor channel (a sensor's column name; NAME_x / NAME_y for tip_position): measured =
  //! quantise(gain·clean + bias + noise), quantise(y) = step·round(y/step) when step > 0.
  std::map<std::string, double> sensor_gain, sensor_bias, noise, quantisation;
  //! Noise on every channel without its own `noise` entry, at its kind's default (default_noise_std).
  bool default_noise = false;

  //! The effects set (vocabulary order), each as its name and its parameters in words, e.g.
  //! {"coulomb_friction", "torque 0.02 N m, velocity 0.01 rad/s"}, {"sensor_gain", "hub_angle 1.04"}.
  std::vector<std::pair<std::string, std::string>> set() const;
  //! Their names, e.g. {"coulomb_friction", "sensor_gain"}.
  std::vector<std::string> active() const;
};

//! The effect names `--effect` accepts and, for each, its parameters: the first is required (and `sensor`
//! for the sensor effects; `quantisation` takes `step` or `counts` per revolution).
const std::vector<std::pair<std::string, std::vector<std::string>>>& truth_effect_parameters();

//! Applies one `NAME:param=value,…` specification to `effects`; sensor names are checked against the
//! scenario's channels. Throws InputError naming the valid effects, parameters or sensors.
void parse_truth_effect(const std::string& spec, const Scenario& scenario, TruthEffects& effects);

//! Default noise standard deviation of a sensor kind: joint_angle 2e-5 rad, strain 1e-6, tip_acceleration
//! 0.02 m/s², tip_position 2e-4 m.
double default_noise_std(SensorKind kind);

struct TruthOptions {
  int elements = 24;            //!< Hermite elements along the link
  bool foreshortening = true;   //!< keep u(x) = −½∫w'² (false: small-deflection kinematics, a diagnostic)
  double duration = 0.0;        //!< [s]; 0 = the scenario's simulate.duration
  double output_rate = 0.0;     //!< [Hz]; 0 = the scenario's simulate.output_rate
  //! CVODE tolerances: relative, absolute on the positions [rad, m] and the lag torque, the energies [J],
  //! and on the rates [rad/s, m/s] (not the scenario's: the truth's are set far below sensor noise).
  double rtol = 1e-7, atol = 1e-9, atol_rate = 1e-7;
  //! Two links: the absolute tolerance on the rates of the nodes (ẇ, ẇ' of both links) and of the elbow θ̇2
  //! [m/s, rad/s]; 0 = 10 × atol_rate. Every step of the elbow torque rings the shoulder link's tip (the
  //! torque's reaction acts on a tip slope with almost no inertia, and θ2 is measured from that slope): tiny,
  //! fast transients that CVODE would follow to atol_rate after every command, for 40 % more steps. Measured
  //! on data/scenarios/two_link_steel_strip.yaml against 1e-7: encoders within 3e-7 rad, tip acceleration
  //! within 2e-4 m/s² (1 % of its noise). One link: not used (atol_rate everywhere).
  double atol_flexible_rate = 0.0;
  std::uint64_t seed = 1;       //!< noise (std::mt19937_64, Box-Muller)
  //! The PD's rate from the backward difference of the measured encoder (a real rig); false: the true rate.
  bool rate_from_encoder = true;
  double jacobian_refresh = 0.1;  //!< [s] of simulated time a difference-quotient Jacobian is reused
  //! The truth's own free-hub FEM modes above `high_mode_cutoff` get ζ_j = high_mode_damping·ω_j/ω_c: a
  //! stand-in for the material and joint damping that grows with frequency in real links. These modes lie
  //! far above what the modal models carry and what a recording resolves; undamped, every torque sample
  //! would set them ringing and CVODE would have to follow them (a hundred times the work). The modes
  //! between the scenario's last modelled mode and the cutoff get the scenario's last damping ratio.
  double high_mode_damping = 0.2;
  //! [Hz]; 0 = 50 × the first free-hub frequency (200 Hz on De Luca-Panzer's arm; two links: the arm's first
  //! free-joint frequency)
  double high_mode_cutoff = 0.0;
};

//! The link model: mass matrix, forces, energies and sensors of the configuration q = (θ, a), a the
//! nodal (w_i, w_i'), i = 1…N. Scratch buffers inside: not for concurrent use.
class TruthPlant {
 public:
  //! Builds the model of `arm` (one link) with the effects that change the link (payload, stiffness
  //! error, structural damping, gravity) and the options' elements, foreshortening and high-mode damping;
  //! throws InputError on an arm it cannot model.
  TruthPlant(const ArmSpec& arm, const TruthEffects& effects = {}, const TruthOptions& options = {});

  int elements() const { return n_el_; }
  int dofs() const { return nq_; }                      //!< 1 + 2N
  int tip_index() const { return nq_ - 2; }             //!< index of w(ℓ) in q
  double length() const { return l_; }
  const std::vector<double>& nodes() const { return nodes_; }
  const Eigen::MatrixXd& stiffness() const { return K_; }  //!< nq × nq, zero θ row and column
  const Eigen::MatrixXd& damping() const { return D_; }    //!< nominal modal + Kelvin-Voigt, nq × nq
  const Eigen::MatrixXd& kelvin_voigt() const { return D_kv_; }
  double hub_inertia() const { return J_h_; }
  double link_inertia() const { return J_link_; }  //!< ∫ρx² + Σ m x² + M_pℓ² + I_p about the joint
  Eigen::Vector2d gravity() const { return g_; }
  //! The high-mode damping cutoff [rad/s] (TruthOptions::high_mode_cutoff).
  double high_mode_cutoff() const { return cutoff_; }

  //! Natural frequencies [rad/s] of the linearisation at rest: hub clamped (θ fixed) or free.
  std::vector<double> clamped_frequencies(int count) const;
  std::vector<double> free_frequencies(int count) const;

  //! M(q) (nq × nq).
  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q) const;
  //! q̈ for the joint torque `tau` on θ (friction and damping forces included by the caller in tau; the
  //! link's K a + D ȧ are applied here).
  void accelerations(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                     double tau, Eigen::Ref<Eigen::VectorXd> qdd) const;
  double kinetic_energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;
  //! Elastic ½aᵀKa plus gravitational −Σm g·p.
  double potential_energy(const Eigen::VectorXd& q) const;

  double tip_deflection(const Eigen::Ref<const Eigen::VectorXd>& q) const { return q(tip_index()); }
  //! w(x), w'(x), w''(x) by Hermite interpolation (the element to the right at a node).
  double deflection(double x, const Eigen::Ref<const Eigen::VectorXd>& q, int derivative = 0) const;
  //! u(x) = −½∫₀ˣ w'² (0 without foreshortening).
  double axial_displacement(double x, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  //! Absolute position of the point x: R(θ)(x + u, w).
  Eigen::Vector2d point_position(double x, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  //! Absolute tip acceleration along the deformed tip normal (−w', 1 + u')/|·|, kinematic only.
  double tip_normal_acceleration(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdd) const;

  //! Internal: M (when want_mass) and h = Σ m Jᵀ(a_vp − g) into the scratch buffers, returns U_gravity.
  double assemble(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                  bool want_mass) const;

 private:
  struct Point {  // a mass on element e at local ξ
    double xi, x, m;
    Eigen::Vector4d N, dN;
    Eigen::Matrix4d G;  // ∫_{x_e}^{x} N'N'ᵀ
  };
  int dof(int e, int k) const;
  int element_of(double x) const;
  void hermite(int e, double xi, Eigen::Vector4d& N, Eigen::Vector4d& dN, Eigen::Vector4d& ddN) const;
  void build_damping(const ArmSpec& arm, double structural_ratio, const TruthOptions& options);
  //! f += ∂U_4/∂q, U_4 = ½∫EI w''²w'²; returns U_4.
  double add_curvature_force(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> f) const;

  double l_ = 0.0, J_h_ = 0.0, I_p_ = 0.0, J_link_ = 0.0, cutoff_ = 0.0;
  int n_el_ = 0, nq_ = 0;
  bool foreshortening_ = true;
  Eigen::Vector2d g_ = Eigen::Vector2d::Zero();
  std::vector<double> nodes_, h_, rho_, ei_;
  std::vector<std::vector<Point>> points_;  // per element (Gauss points, point masses, payload)
  std::vector<Eigen::Matrix4d> G_elem_;     // ∫ over the element of N'N'ᵀ
  std::vector<double> elem_m_, elem_mxx_;   // Σm, Σmx² over an element's points
  std::vector<Eigen::Vector4d, Eigen::aligned_allocator<Eigen::Vector4d>> elem_mxN_;  // ΣmxN
  std::vector<Eigen::Matrix4d, Eigen::aligned_allocator<Eigen::Matrix4d>> elem_mNN_;  // ΣmNNᵀ
  Eigen::MatrixXd K_, D_, D_kv_;
  // scratch
  mutable Eigen::MatrixXd M_;
  mutable Eigen::VectorXd hv_, gb_, rhs_, f4_;
  mutable Eigen::LLT<Eigen::MatrixXd> llt_;
  mutable double tip_u_ = 0.0, tip_ax_ = 0.0, tip_ay_ = 0.0;  // u(ℓ) and the tip's velocity-product acceleration
  mutable Eigen::VectorXd tip_g_;                             // ∫₀^ℓ N'w' (the tip's axial row)
};

//! A recording made by the truth plant.
struct TruthRecording {
  //! What flexrecord writes: t, the input column, one column per sensor channel (measured).
  CsvTable table;
  //! Noise-free companions on the same rows: t, theta, theta_motor, dtheta, tip_deflection, tau_command,
  //! tau_applied (the actuator's output in force from t on), each sensor channel clean (same names),
  //! kinetic_energy, potential_energy (elastic + gravity + joint spring), dissipated_energy (∫ friction
  //! power + ȧᵀDȧ), input_work (∫ τ_applied × motor or joint rate). On two links the joint and link
  //! columns are numbered (theta1, theta2, dtheta1, dtheta2, tip_deflection1, tip_deflection2, tau_command1,
  //! …, tau_applied2; theta_motor is joint 1's).
  CsvTable truth;
  std::string input_column;                //!< the first input column
  std::vector<std::string> input_columns;  //!< one per joint: input.column, else tau1, tau2
  long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0, restarts = 0;
};

//! Simulates the scenario on the truth plant with `effects`: the scenario's open-loop input or trajectory
//! feedforward and/or its joint PD acting on the measured encoder. One link: TruthPlant; two links:
//! TwoLinkTruthPlant (truth_two_link.hpp), with one input column and one PD per joint, each joint's own
//! scenario friction, and the joint effects (friction, lag, dead zone, compliance, backlash) on joint 1; the
//! time_delay effect delays the commands of both joints. Throws InputError on what the truth cannot model
//! (three or more links, a massless link, …) and SolverError when CVODE fails.
TruthRecording record_truth(const Scenario& scenario, const TruthEffects& effects = {}, const TruthOptions& options = {});

}  // namespace flexlink
