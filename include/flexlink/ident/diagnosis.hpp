#pragma once
/// \file diagnosis.hpp
/// flexdiag's four steps (DESIGN.md "Diagnosis"): replay the nominal model under the recorded input,
/// locate where the residuals concentrate (time windows, spectra, candidate sensitivities), explain them
/// by fitting each physics extension of effects.hpp over the replayed simulation (NLopt BOBYQA, bounded,
/// started from the located evidence), and select by held-out validation and an information criterion.
///
/// Fit and validation: the recording is cut into `blocks` equal time blocks; blocks 1, 4, 7, … (every
/// third, from the second) are held out — the replay runs through them but they never enter a fit. The
/// fit minimises Σ_c SSE_c / Var_c over the training samples (each channel normalised by the variance of
/// its measurement). NRMSE_c = √(SSE_c / Σ(y_c − ȳ_c)²); the scores below are the mean over channels.
///
/// Significance rule: an effect is kept when its held-out NRMSE is at least `min_heldout_gain` (20 %)
/// below the nominal's AND its training fit passes the information criterion ΔBIC = N ln(RSS₁/RSS₀) +
/// k ln N < −`bic_threshold` (N training samples over all channels, k its parameters). A pair is kept
/// over the best single effect by the same rule applied against that single effect. No effect kept:
/// verdict "nothing missing".

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "flexlink/ident/effects.hpp"
#include "flexlink/ident/recording.hpp"
#include "flexlink/io/scenario.hpp"

namespace flexlink {

//! How the model is driven over the recording.
enum class ReplayMode {
  Auto,              ///< closed loop when the scenario has a controller; else open loop, or multiple shooting when that diverges
  OpenLoop,          ///< one simulation from the recording's start under the recorded torque
  ClosedLoop,        ///< the scenario's controller closes the loop (the recorded torque becomes a compared channel)
  MultipleShooting,  ///< segments under the recorded torque, each started from the state measured at its start
};
const char* to_string(ReplayMode mode);
//! The mode to_string() names; InputError "WHAT: 'TEXT' is not one of auto, open_loop, closed_loop, multiple_shooting".
ReplayMode replay_mode(const std::string& text, const std::string& what);

struct DiagnosisOptions {
  ReplayMode replay = ReplayMode::Auto;
  int threads = 2;                  //!< candidates fitted in parallel
  int blocks = 10;                  //!< time blocks for held-out validation
  double min_heldout_gain = 0.20;   //!< relative held-out NRMSE reduction an effect must reach
  double bic_threshold = 10.0;      //!< ΔBIC must be below −bic_threshold
  int max_evaluations = 30;         //!< replays per fit start
  double min_screening = 0.02;      //!< candidates whose first-order sensitivity explains less of the residual are not fitted
  double segment_duration = 2.0;    //!< [s] multiple-shooting segment length
  double divergence_nrmse = 1.0;    //!< open-loop joint-angle NRMSE (worse than the measurement's mean) above which Auto switches to multiple shooting
  //! Replay models whose dynamics are linear (one link; viscous friction, damping, payload, EI, lag, delay,
  //! a gearbox spring without backlash, sensor calibration, more modes) by their exact zero-order-hold
  //! discretisation instead of CVODE: the same answer within the integrator's tolerance, ~100× faster.
  bool exact_linear_replay = true;
  std::function<void(const std::string&)> progress;  //!< one line per fitted candidate (flexdiag: stderr)
};

//! A time window where the nominal residual concentrates.
struct ResidualWindow {
  double start = 0.0, end = 0.0;  //!< [s] recording time
  double share = 0.0;             //!< its share of the residual energy (all channels, normalised)
  std::string what;               //!< "rest", "fast slew", "motion reversal", "moving"
};

//! A resonance of a channel's measured spectrum compared with the nominal model's.
struct SpectralFinding {
  std::string channel;
  double measured_hz = 0.0, model_hz = 0.0;  //!< model_hz 0: no model peak near it (an extra resonance)
  double measured_decay = 0.0, model_decay = 0.0;  //!< half-power bandwidth [Hz] (proportional to ζ f)
  std::string what;
};

//! One fitted candidate (one effect, or a pair).
struct CandidateFit {
  std::vector<Effect> effects;                //!< one, or two for a combination
  std::vector<std::vector<double>> values;    //!< fitted parameters per effect
  //! 1σ per parameter: a batch-means sandwich over 20 time batches, so that residuals correlated in time
  //! (model-form error) widen it (diagnosis.cpp, uncertainty())
  std::vector<std::vector<double>> uncertainty;
  //! 95 % interval per parameter (Student's t with 19 degrees of freedom), clipped to the search bounds
  std::vector<std::vector<std::pair<double, double>>> interval;
  //! per parameter: the fit ended at a bound of its search interval (a bound is not a finding)
  std::vector<std::vector<char>> at_bound;
  double screening = 0.0;       //!< share of the nominal training residual its first-order sensitivity explains
  double nrmse_before = 0.0, nrmse_after = 0.0;        //!< training blocks
  double heldout_before = 0.0, heldout_after = 0.0;    //!< held-out blocks
  std::vector<double> channel_nrmse_after;             //!< per channel, all samples
  std::vector<double> channel_heldout_after;           //!< per channel, held-out blocks
  double delta_bic = 0.0;
  bool significant = false;
  int evaluations = 0;
  std::string evidence;  //!< plain words
  std::string failure;   //!< why its replay failed (then it is rejected); empty when it was fitted
  std::string name() const;  //!< "coulomb_friction" or "coulomb_friction+payload_mass"
};

struct Diagnosis {
  ReplayMode replay = ReplayMode::OpenLoop;
  std::string replay_reason;
  std::vector<std::string> channels;           //!< compared channels (sensors; + the torque in closed loop)
  std::vector<double> t;                       //!< recording time from its start [s]
  std::vector<std::vector<double>> measured;   //!< per channel
  std::vector<std::vector<double>> nominal;    //!< nominal replay per channel
  std::vector<std::vector<double>> fitted;     //!< replay of the selected model (= nominal without a verdict)
  std::vector<char> heldout;                   //!< per sample: in a held-out block
  std::vector<double> channel_nrmse_before;    //!< per channel, all samples
  std::vector<double> channel_heldout_before;  //!< per channel, held-out blocks
  std::vector<std::size_t> missing;            //!< missing samples per channel
  std::vector<ResidualWindow> windows;         //!< strongest first
  std::vector<SpectralFinding> spectral;
  std::vector<CandidateFit> candidates;        //!< every fit, ranked by held-out NRMSE after
  std::vector<CandidateFit> selected;          //!< kept (0 or 1 entry: a single effect or a pair)
  std::string verdict;                         //!< "nothing missing" or "missing: NAME[+NAME]"
  //! NRMSE that white sensor noise alone would leave (from second differences of the measurements); pairs
  //! of effects are tried only when the best single one leaves more than twice this.
  double noise_floor_nrmse = 0.0;
  std::vector<std::string> notes;  //!< the recording's (Recording::notes): what was set aside before the fit
  Scenario fitted_scenario;                    //!< nominal + the selected effects, replaying the recording
  double run_time = 0.0;                       //!< [s] wall clock
};

//! Runs the diagnosis of `recording` against `nominal`. InputError naming the row for a recording whose sample
//! times are not uniform (a gap, jitter): the replays run on a uniform grid and are compared sample by sample.
Diagnosis diagnose(const Scenario& nominal, const Recording& recording, const DiagnosisOptions& options = {});

//! The scenario that replays `recording` through `model` as the diagnosis does (mode OpenLoop or ClosedLoop;
//! recorded input as a zero-order-hold function of time, the diagnosis' integrator settings).
Scenario replay_scenario(const Scenario& model, const Recording& recording, ReplayMode mode);

}  // namespace flexlink
