#pragma once
/// \file nominal.hpp
/// The nominal motion of the inversion feedforward (seed 000 (6.117)-(6.119)): the flexible dynamics integrated
/// along θ_d(t) — here by simulating the model under the full-state Inversion law from a state on the reference,
/// which keeps θ ≡ θ_d and so integrates exactly (6.117) — sampled for InversionFeedforward.

#include <memory>

#include "flexlink/control/inversion.hpp"
#include "flexlink/sim/options.hpp"

namespace flexlink {

//! θ_d, θ̇_d from `reference`, δ_d and u_d by CVODE (`options`' tolerances) over [0, duration] at `rate` [Hz] —
//! sample k's u_d is the nominal torque at t_k + T/2, the mean over its hold interval to O(T²) —,
//! starting at θ_d(0), θ̇_d(0) with the links at their static deflection there (undeformed without gravity; any
//! start converges, Lemma 6.1), and S = (C H⁻¹Bᵀ)⁻¹ at each sample ((6.120): H_θθ − H_θδH_δδ⁻¹H_θδᵀ for hub-frame
//! bases). InputError for a non-positive duration or rate.
std::shared_ptr<const InversionNominal> inversion_nominal(const Plant& plant, const JointReference& reference, double duration,
                                                          double rate, const SimulationOptions& options = {});

}  // namespace flexlink
