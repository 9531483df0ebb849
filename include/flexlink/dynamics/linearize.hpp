#pragma once
/// \file linearize.hpp
/// Linearisation of the arm about an equilibrium (seed 000 sect. 6.3.2, (6.99)-(6.102)) and the natural
/// frequencies of the arm at a configuration, gravity stiffness included.
///
/// At an equilibrium q_d (q̇ = 0, u = u_d) of H q̈ + c + g + D q̇ + K q = Bᵀ(u + τ_f(q̇)) (6.77), c is quadratic
/// in q̇ and the bracket vanishes, so to first order in Δq = q − q_d, Δu = u − u_d (6.99):
///   H(q_d) Δq̈ + D̄ Δq̇ + (K + ∂g/∂q(q_d)) Δq = Bᵀ Δu,
/// D̄ = D + Σ_j (F_c,j + F_s,j)/v_c,j B_jB_jᵀ (the slope at rest of the smoothed Coulomb/stiction law: large for a
/// small v_c — set friction to zero for a textbook model). (6.99) writes K for the δδ block of the stiffness; here
/// it is K_δδ + ∂g_δ/∂δ, which is non-zero for the inner links' tip slopes and with geometric stiffening. The
/// signs Δq = q_d − q, Δu = u_d − u of the seed flip both sides and give the same A, B. The drive of
/// JointSpec::actuator (delay, lag, dead zone, joint spring) is not part of the plant and is not linearised.

#include <Eigen/Core>
#include <vector>

#include "flexlink/dynamics/plant.hpp"

namespace flexlink {

//! ∂g/∂q at q (dofs × dofs, symmetric): MultilinkPlant::gravity_jacobian, or the closed form of the one-link
//! model's gravity (OneLinkPlant); InputError for another Plant.
Eigen::MatrixXd gravity_jacobian(const Plant& plant, const Eigen::VectorXd& q);

//! The equilibrium with the joint coordinates θ held: q_d = (θ, δ_d) with the static deflection solving the
//! flexible equations after the joint torque u_d = g_θ(q_d) is eliminated, K δ_d + g_δ(θ, δ_d) = B_δᵀ g_θ(θ, δ_d)
//! ((6.86) for hub-frame bases, where B_δ = 0), by Newton's method on ∂g/∂q (to 1e-14 relative).
Eigen::VectorXd static_equilibrium(const Plant& plant, const Eigen::VectorXd& theta);

//! The joint torques u_d = g_θ(q_d) that hold the arm at hub angles θ_d (what the joint encoders read,
//! Plant::joint_angle) at its static deflection: the flexible equations K δ_d + g_δ(q_d) = B_δᵀ g_θ(q_d) of
//! static_equilibrium() (the same Newton solver) with the hub angles held instead of the coordinates θ — for
//! hub-frame bases (B_δ = 0, hub angle = θ) exactly (6.86). q_d is returned in `q_eq` when given. The joint PD's
//! gravity compensation.
Eigen::VectorXd equilibrium_gravity_torque(const Plant& plant, const std::vector<double>& hub_angles,
                                           Eigen::VectorXd* q_eq = nullptr);

//! The linear model about an equilibrium.
struct Linearization {
  Eigen::VectorXd q_d;  //!< the equilibrium configuration (dofs)
  Eigen::VectorXd u_d;  //!< the joint torques holding it, u_d = g_θ(q_d) (6.99) (joints)
  Eigen::MatrixXd H;    //!< H(q_d)
  Eigen::MatrixXd K;    //!< K + ∂g/∂q(q_d), the stiffness of (6.99) with gravity (+ ∂²U_4/∂q² with geometric stiffening)
  Eigen::MatrixXd D;    //!< D̄: damping, joint viscous friction and the Coulomb slope at rest
  Eigen::MatrixXd Bt;   //!< Bᵀ (dofs × joints)
  //! ẋ = A x + B Δu with x = (Δq, Δq̇): A = [0 I; −H⁻¹K −H⁻¹D], B = [0; H⁻¹Bᵀ].
  Eigen::MatrixXd A, B;
  //! (6.100)-(6.102): x = (Δq, H(q_d)Δq̇) (positions and momenta), M = H⁻¹(q_d) (6.101):
  //! A_p = [0 M; −K −D M], B_p = [0; Bᵀ] (the seed's D has no joint rows, so its θ momentum rows read 0 0).
  Eigen::MatrixXd A_momentum, B_momentum;
};

//! Linearises `plant` about q_d, which must be an equilibrium: the flexible rows of Bᵀu_d − g(q_d) − K q_d
//! must vanish to `tolerance` relative to |g| + |K q_d| (InputError naming the residual otherwise; see
//! static_equilibrium()). Works for MultilinkPlant and OneLinkPlant (InputError for another Plant).
Linearization linearize(const Plant& plant, const Eigen::VectorXd& q_d, double tolerance = 1e-8);

//! ω² of the undamped linearisation at q (the K and H of linearize(), no D): with the joints free (Δu = 0, the
//! holding torque u_d kept) the dofs generalised eigenvalues of (K + ∂g/∂q, H), joints() of which are the
//! pendulum modes (exactly 0 without gravity; negative where the arm would fall); with the joints clamped the
//! dofs − joints eigenvalues of the δδ blocks. Ascending. q need not be an equilibrium (the stiffness is taken
//! at q as given); pass static_equilibrium() for the loaded arm.
Eigen::VectorXd natural_frequencies_squared(const Plant& plant, const Eigen::VectorXd& q, bool joints_clamped);

}  // namespace flexlink
