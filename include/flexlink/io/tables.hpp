#pragma once
/// \file tables.hpp
/// The tables the apps print, as library calls (so C++ users get the same numbers).

#include <string>

#include "flexlink/dynamics/transfer.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/model/arm.hpp"
#include "flexlink/dynamics/plant.hpp"
#include "flexlink/modes/modal_basis.hpp"

namespace flexlink {

//! `link,mode,omega_rad_s,freq_hz` for every link's basis (inner links carry the rest of the arm,
//! straight, as their tip load).
CsvTable frequency_table(const ArmSpec& arm);

//! `mode,omega_rad_s,freq_hz` of the whole arm at configuration q: with the joints free the generalised
//! eigenvalues of (K, H(q)) after the n rigid-body zeros; with the joints clamped those of (K_δδ, H_δδ(q)).
//! Under gravity the arm is taken at its static deflection for q's joint angles (static_equilibrium(), (6.86))
//! with the gravity stiffness K + ∂g/∂q of (6.99) (natural_frequencies_squared()), and with the joints free the
//! n pendulum modes are listed too (all dofs rows, ascending; an unstable one has ω = −√|ω²|).
CsvTable arm_frequency_table(const Plant& plant, const Eigen::VectorXd& q, bool joints_clamped);

//! `mode,free_rad_s,contact_rad_s,free_hz,contact_hz`: the fast frequencies of Rocco-Book (14) at the scenario's
//! initial joint angles (q_f = 0), free (√eig(K H_ff)) and with the tip on the surfaces the scenario starts on
//! (√eig(K H_cff), coordinate_partition.hpp). InputError when the scenario has no surface marked in_contact.
CsvTable contact_frequency_table(const Scenario& scenario);

//! `x,phi1,phi2,…` sampled at `points` ≥ 2 equally spaced positions on [0, ℓ] (d-th derivative).
CsvTable shape_table(const ModalBasis& basis, int points, int derivative = 0);

//! CSV text `kind,re,im`: for each (prefix, G) one `<prefix>pole` row per pole, one `<prefix>zero` row per
//! zero and a `<prefix>gain` row (gain in `re`).
std::string transfer_csv(const std::vector<std::pair<std::string, TransferFunction>>& tfs);

//! `freq_hz,mag_db,phase_deg` of the distributed (exact Euler-Bernoulli) response of a one-link arm at
//! `points` log-spaced frequencies in [f0, f1] Hz; phase unwrapped from −180° (two integrators).
CsvTable bode_table(const ArmSpec& arm, const TransferOutput& output, double f0, double f1, int points);

}  // namespace flexlink
