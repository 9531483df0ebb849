#pragma once
/// \file truth_damping.hpp
/// The truth plants' modal damping (internal, shared by the one- and two-link truth): the scenario's ζ put
/// on the FEM modes of one link, D acting on its nodal coordinates.

#include <Eigen/Core>

#include "flexlink/model/arm.hpp"

namespace flexlink::detail {

//! Free-hub modes of a link block (θ first, then the nodes): the nodal rows of M v_j (v_j mass-normalised,
//! the rigid rotation dropped) and their frequencies.
struct FreeHubModes {
  Eigen::MatrixXd P;      //!< na × na
  Eigen::VectorXd omega;  //!< na [rad/s]
};
FreeHubModes free_hub_modes(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K);

//! The na × na nodal damping: the scenario's ζ on the FEM modes of its basis kind (free-hub modes, or the
//! clamped ones of M_aa, K_aa), its last ratio extended to the modes up to `cutoff`; above the cutoff
//! ζ_j = high_mode_damping·ω_j/ω_c on the free-hub modes.
Eigen::MatrixXd nodal_modal_damping(const ModesSpec& modes, const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                                    const FreeHubModes& free, double cutoff, double high_mode_damping);

}  // namespace flexlink::detail
