#pragma once
/// \file arm.hpp
/// The physical description of a planar flexible arm, as a user or a scenario gives it: plain structs in
/// SI units, no behaviour. Models (modal bases, dynamics) are built from an ArmSpec and never change it.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "flexlink/model/motor.hpp"

namespace flexlink {

//! Which family of shape functions discretises a link's deflection w(x,t) = Σ φ_j(x) δ_j(t) (6.54).
enum class BasisKind {
  Constrained,    ///< clamped at the hub (hub inertia → ∞), tip payload kept: (6.12)-(6.21)
  Unconstrained,  ///< hub inertia and tip payload in the boundary conditions: (6.22)-(6.34), seed 003 sect. 2
  PinnedPinned,   ///< w(0) = w(ℓ) = 0 in the chord frame, sin(jπx/ℓ) for a uniform link (Rocco-Book sect. 5)
  PinnedFree,     ///< w(0) = 0, hub free to rotate (no hub inertia in the shapes), tip payload kept
  Polynomial,     ///< admissible polynomials (geometric conditions only), Rayleigh-Ritz orthonormalised
  Fem,            ///< Hermite-cubic finite elements, non-uniform sections allowed, reduced to the lowest modes
  Lumped,         ///< Feliu's massless beam with point masses (seed 002 (1)-(15))
};

//! Rigid hub at the base of a link: (6.63).
struct HubSpec {
  double mass = 0.0;     //!< m_h [kg]
  double inertia = 0.0;  //!< I_h (J_0 for the first link) [kg m^2]
};

//! Modal discretisation of one link.
struct ModesSpec {
  BasisKind basis = BasisKind::Unconstrained;
  int count = 1;                       //!< number of modes n_e
  std::vector<double> damping_ratio;   //!< ζ_j per mode (size count); modal damping D = diag(2 ζ_j ω_j)
};

//! A piece [start, end) of a non-uniform link with constant properties (FEM basis).
struct LinkSection {
  double start = 0.0;              //!< [m] from the joint
  double end = 0.0;                //!< [m]
  double linear_density = 0.0;     //!< ρ [kg/m]
  double flexural_rigidity = 0.0;  //!< EI [N m^2]
};

//! A point mass on the link (lumped basis; rotary inertia neglected as in seed 002).
struct PointMass {
  double position = 0.0;  //!< x [m] from the joint, in (0, ℓ]
  double mass = 0.0;      //!< [kg]
};

//! One Euler-Bernoulli link. Uniform (Assumption 6.1) unless `sections` is given; `point_masses`
//! carry the mass of a lumped link (whose beam is then massless when linear_density is 0).
struct LinkSpec {
  double length = 0.0;             //!< ℓ [m]
  double linear_density = 0.0;     //!< ρ [kg/m] (uniform part)
  double flexural_rigidity = 0.0;  //!< EI [N m^2] (uniform part)
  HubSpec hub;
  ModesSpec modes;
  std::vector<LinkSection> sections;   //!< piecewise-constant ρ(x), EI(x) covering [0, ℓ]; empty = uniform
  std::vector<PointMass> point_masses; //!< lumped masses (basis: lumped)
  int elements = 0;                    //!< FEM elements (0 = default 24)
  int functions = 0;                   //!< polynomial functions (0 = default count + 4)
};

//! Rigid payload at the tip of the last link: (6.65).
struct PayloadSpec {
  double mass = 0.0;     //!< m_p (M_p) [kg]
  double inertia = 0.0;  //!< I_p (J_p) about its centre, which sits at the tip [kg m^2]
};

//! Joint friction torque τ_f = −b θ̇ − (F_c + F_s e^{−(θ̇/v_s)²}) tanh(θ̇ / v_c): viscous plus a smoothed
//! Coulomb law with a Stribeck breakaway excess F_s (stiction) that fades above v_s.
struct JointFrictionSpec {
  double viscous = 0.0;              //!< b [N m s/rad]
  double coulomb = 0.0;              //!< F_c [N m]
  double coulomb_velocity = 1e-3;    //!< v_c [rad/s], the smoothing velocity of the tanh law
  double stiction = 0.0;             //!< F_s [N m], breakaway torque in excess of F_c
  double stribeck_velocity = 0.05;   //!< v_s [rad/s], where the excess has fallen to 1/e
};

//! The nonlinear (Coulomb + stiction) part of the joint friction torque at joint rate `rate` (sign: acts
//! against the motion); the viscous part −b θ̇ is linear and handled with the damping.
inline double nonlinear_friction_torque(const JointFrictionSpec& f, double rate) {
  if (f.coulomb <= 0.0 && f.stiction <= 0.0) return 0.0;
  double level = f.coulomb;
  if (f.stiction > 0.0) level += f.stiction * std::exp(-(rate / f.stribeck_velocity) * (rate / f.stribeck_velocity));
  return -level * std::tanh(rate / f.coulomb_velocity);
}

//! The drive between the commanded torque u_c and the joint, in the order the command passes through it:
//! pure delay, first-order lag, dead zone, then (with joint_stiffness > 0) a gearbox spring with backlash to
//! a motor inertia. All off by default (the torque reaches the joint unchanged).
struct ActuatorSpec {
  double delay = 0.0;            //!< d [s]: u_1(t) = u_c(t − d) (open-loop inputs only)
  double lag = 0.0;              //!< T_a [s]: T_a τ̇_a = u_1 − τ_a; 0 = no lag
  double dead_zone = 0.0;        //!< w [N m]: u_2 = sign(τ_a) max(|τ_a| − w, 0); with a motor, the amplifier's dead band on its command [A or V]
  double dead_zone_negative = -1.0;  //!< ≥ 0: the band's width below zero (an asymmetric band: dead_zone is then the width above); < 0: symmetric
  double dead_zone_below() const { return dead_zone_negative >= 0.0 ? dead_zone_negative : dead_zone; }
  double joint_stiffness = 0.0;  //!< k [N m/rad]: 0 = rigid joint; else J_m θ̈_m = u_2 − k b(θ_m − θ) + τ_f(θ̇_m)
  double motor_inertia = 0.0;    //!< J_m [kg m^2], required with joint_stiffness
  double backlash = 0.0;         //!< total gap [rad] of the dead band b(·) of the gearbox spring
  bool active() const { return delay > 0.0 || lag > 0.0 || dead_zone > 0.0 || dead_zone_negative > 0.0 || joint_stiffness > 0.0; }
};

struct JointSpec {
  JointFrictionSpec friction;
  ActuatorSpec actuator;
  MotorSpec motor;  //!< a DC motor and gearbox (active() when its torque constant is set)
};

//! Property 6.4 approximations of the kinetic energy of a MultilinkPlant. Each one replaces H(q) by an
//! approximation H̃ and takes c from H̃ by the same Christoffel formula (6.78), so the model stays a
//! Lagrangian system (Ḣ̃ − 2C̃ skew, T̃ + U conserved in free motion); U (elastic and gravity) is not
//! approximated. The constants of (b) and (c) are those of the straight, undeformed arm q = 0. (b) and (c)
//! freeze couplings that the varying blocks keep (the translation of joint j + 1 by link j's deflection
//! against link j + 1's rotation, ∝ cos θ_{j+1}), so on arms of two or more links H̃ is positive definite only
//! near the straight arm (|θ_j| ≲ 0.2-0.4 rad, j ≥ 2, for the two-link test arms; less for long chains);
//! forward_dynamics throws InputError naming q beyond. (a) is positive definite wherever H is.
enum class InertiaApproximation {
  Exact,              ///< H(q) exact for the kinematics (the default)
  Undeformed,         ///< (a) T evaluated at δ = 0: H̃(θ) = H(θ, 0). Drops every δ dependence of H: the
                      ///<     α̇²δᵀϱδ terms (centrifugal softening, the Coriolis 2α̇δᵀϱδ̇), the deflections of
                      ///<     the inner links in the positions and angles of the outer ones, the tip-payload
                      ///<     lever w(ℓ); c_δ loses its quadratic dependence on δ̇
  ConstantDeltaDelta, ///< (b) (a) and H̃_δδ = H_δδ(0, 0): also drops the θ dependence of the flexible block
                      ///<     (the relative link orientations in the cross-link modal couplings); c_θ loses
                      ///<     its quadratic dependence on δ̇, c_δ is quadratic in θ̇ only
  ConstantCoupling,   ///< (c) (b) and H̃_θδ = H_θδ(0, 0): also drops the θ dependence of the rigid-flexible
                      ///<     coupling, so c_δ ≡ 0 and c_θ = C_θθ(θ, θ̇)θ̇ (only H̃_θθ(θ) varies)
};

//! A planar n-link arm: links from the base outwards, one joint (actuated) per link.
struct ArmSpec {
  std::vector<LinkSpec> links;
  std::vector<JointSpec> joints;  //!< same size as links
  PayloadSpec payload;
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();  //!< g_0 in the plane of motion [m/s^2]
  //! Geometric stiffening (beyond Assumption 6.3), MultilinkPlant only: each link keeps the second-order
  //! axial foreshortening u_i(x) = −½∫₀ˣ w_i'² dξ, so its point x sits at (x + u_i(x), w_i(x)) in the link
  //! frame and so does the next joint r_{i+1} (x = ℓ_i). Kinetic and gravitational energy are exact for
  //! this kinematics (terms up to fourth order in δ), and the elastic energy has the centreline's exact
  //! curvature to the same order, ½δᵀKδ + ½∫EI w''²w'²: centrifugal stiffening (and its softening
  //! counterpart under compression or gravity along a link) then appears in H, c and g as functions of the
  //! rates and accelerations, the large-deflection hardening in the elastic force. Within 0.22 % of a
  //! geometrically exact beam at a 12 % tip swing (README "Large motions"). Costs O(n_e⁴) per link and evaluation.
  //! Off (the default): the small-deflection model (6.55)-(6.57), equal to OneLinkPlant for one link.
  //! make_plant() builds a OneLinkPlant for a one-link arm, which ignores this flag: build a
  //! MultilinkPlant directly.
  bool geometric_stiffening = false;
  //! Property 6.4 approximation of the kinetic energy (MultilinkPlant only, see geometric_stiffening about
  //! make_plant(); Exact by default). With (a)-(c) the kinetic energy no longer depends on δ, so geometric
  //! stiffening then acts only through the positions (gravity) and not through T.
  InertiaApproximation inertia_approximation = InertiaApproximation::Exact;
};

//! The arm the plants are built on: each joint's motor rotor, reflected through its gear (N² J_r), added to the hub
//! inertia of its link (the rotor turns with the hub) and its rotor_inertia set to 0, so folding twice changes
//! nothing. The identity without motors.
ArmSpec with_rotor_inertia(const ArmSpec& arm);

//! Lower-case name of a basis as the scenario spells it ("unconstrained", ...).
const char* to_string(BasisKind kind);

}  // namespace flexlink
