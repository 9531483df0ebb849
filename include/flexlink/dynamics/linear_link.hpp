#pragma once
/// \file linear_link.hpp
/// Finite-dimensional linear models of one flexible link in q = (θ, δ) with θ the hub angle:
///   M q̈ + D q̇ + K q = B u,
/// built in closed form from the modes (not from quadrature), so that the multilink Lagrangian can be
/// checked against them. Unconstrained modes give (6.47) (hub-angle form of (6.46)); constrained modes
/// give (6.52) with the payload-generalised coupling ν_i = EI ψ_i''(0)/ζ_i² (6.53 times ρ, derived by
/// integrating x·(6.15) by parts with the loaded-tip conditions).

#include <Eigen/Core>
#include <vector>

#include "flexlink/dynamics/linear_system.hpp"
#include "flexlink/modes/beam_modes.hpp"

namespace flexlink {

struct LinearLinkModel {
  Eigen::MatrixXd M;  //!< inertia (n_e+1 × n_e+1): (6.47) or (6.52)
  Eigen::MatrixXd D;  //!< damping: joint viscous b on θ̇, modal 2ζ_iω_i on δ̇_i
  Eigen::MatrixXd K;  //!< stiffness diag(0, ω_i²) (unit-mass modes: K = diag{ω_i²} of (6.46))
  Eigen::VectorXd B;  //!< input map (1, 0, …, 0)ᵀ: the torque acts on the hub equation only
  double J = 0.0;     //!< total inertia about the joint J = J_0 + ρℓ³/3 + M_p ℓ² + J_p [kg m²]
};

//! (6.47) for unconstrained modes, (6.52) for constrained ones. `damping_ratio` has one ζ_i per mode
//! (empty = undamped); `joint_viscous` is b [N m s/rad].
LinearLinkModel linear_link_model(const BeamModes& modes, const std::vector<double>& damping_ratio = {},
                                  double joint_viscous = 0.0);

//! (6.48)-(6.50) for unconstrained modes in x = (α, v, α̇, v̇), output the hub angle θ = α + Σ k_i v_i
//! (6.43). Two entries of the printed (6.50) are corrected: A(3,1) is 0, not −1/I_t (α̈ = u/I_t has no
//! restoring term, (6.44)), and cᵀ = (1, kᵀ, 0, 0), not (1, 0, 0, 0), since the hub angle is (6.43).
LinearSystem hub_state_space(const BeamModes& unconstrained_modes, const std::vector<double>& damping_ratio = {});

}  // namespace flexlink
