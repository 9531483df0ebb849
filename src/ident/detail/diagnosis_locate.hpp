#pragma once
/// \file diagnosis_locate.hpp
/// Step 2 of the diagnosis (internal): where the nominal replay and the recording disagree — time windows
/// with their share of the residual and what the arm does in them, and resonance peaks of the residual
/// spectra that moved, appeared or changed width.

#include <vector>

#include "flexlink/ident/diagnosis.hpp"
#include "ident/detail/replay_problem.hpp"

namespace flexlink::detail {

//! The time windows that hold most of the residual `measured − sim`, ranked by their share.
std::vector<ResidualWindow> locate_windows(const ReplayProblem& P, const Channels& sim);

//! Resonances of the measured and replayed channels (Hann-windowed spectra) that do not agree.
std::vector<SpectralFinding> locate_spectra(const ReplayProblem& P, const Channels& sim);

}  // namespace flexlink::detail
