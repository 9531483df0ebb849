#pragma once
/// \file replay_problem.hpp
/// The diagnosis' replay of a model against a recording (internal): the recording's channels, the held-out
/// and start-up masks, the replay in open loop, closed loop or multiple shooting (exact discretisation for
/// linear models, CVODE otherwise; least-squares segment states), and the error measures of a replay.

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/io/run.hpp"
#include "ident/detail/linear_replay.hpp"

namespace flexlink::detail {

using Channels = std::vector<std::vector<double>>;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Integrator settings of every replay (and of fitted.yaml): Adams, or BDF with a gearbox spring (stiff).
void replay_integrator(Scenario& s);

// Zero-order hold of the recorded torques, with the semantics of a file input (InputSignal, zoh).
struct RecordedInput {
  std::shared_ptr<const Recording> rec;
  double shift = 0.0;  // simulation time 0 is recording time `shift`
  void operator()(double t, Eigen::Ref<Eigen::VectorXd> u) const {
    u.setZero();
    const std::vector<double>& ts = rec->t;
    const double tr = t + shift;
    if (tr < ts.front()) return;
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), tr) - ts.begin()) - 1;
    for (Eigen::Index j = 0; j < u.size(); ++j) u(j) = rec->inputs[static_cast<std::size_t>(j)][k];
  }
};

//! Mean of the finite values.
double mean_of(const std::vector<double>& v);

//! One recording, its masks and sets, and the replays of candidate models against it.
struct ReplayProblem {
  Scenario nominal;
  std::shared_ptr<const Recording> rec;
  ReplayMode mode = ReplayMode::OpenLoop;
  std::vector<std::string> channels;  // sensor columns (+ "tau1" in closed loop)
  Channels measured;
  std::vector<char> heldout, burn;    // per sample: held out; excluded (multiple-shooting start-up)
  std::vector<double> var_train, var_held, var_all;  // Σ (y − ȳ)² per channel over each set
  std::vector<std::pair<std::size_t, std::size_t>> segments;  // [first, last) sample of each segment
  std::size_t n_train = 0;
  std::atomic<int> replays{0};
  bool fast = true;  // exact discretisation for linear models (DiagnosisOptions::exact_linear_replay)

  std::size_t samples() const { return rec->t.size(); }

  // A simulation started at sample `first` into out[c][first..last).
  void fill_into(const SimulationResult& r, std::size_t first, std::size_t last, Channels& out) const;

  // The model's channels at every recording sample.
  Channels run(const Scenario& model);

  // Multiple shooting: the nominal's least-squares segment states, for the CVODE candidates.
  std::vector<Eigen::VectorXd> nominal_starts;
  std::vector<StartCorrector> correctors;  // per segment, from the nominal's estimate
  // A nonlinear nominal gives its states through its linear part (Coulomb law, stiction, dead zone, backlash
  // and stiffening left out): an estimate of the segment state only, the replays keep the whole model.
  void set_nominal_starts(const Scenario& nominal);
  // The segment state is fitted on the segment's first training samples, a quarter of its length (start-up
  // samples included, held-out ones never): long enough to observe the rigid motion and the first mode,
  // short enough that what the model lacks (friction, say) has not yet bent the estimate — over the whole
  // segment the missing physics would be absorbed into the start states.
  std::vector<char> state_window(std::size_t first, std::size_t last) const;
  std::vector<double> state_weights() const {  // the fit's 1/Var_c (training set)
    std::vector<double> w;
    for (std::size_t c = 0; c < channels.size(); ++c) w.push_back(1.0 / variance(c, 0));
    return w;
  }
  // (θ, δ, θ̇, δ̇) of a one-link model as an InitialSpec with `modes` deflections (0: as many as x has).
  static InitialSpec initial_from_state(const Eigen::VectorXd& x, int modes = 0);

  // Multiple shooting: the segment's initial state from the measurements at its start — joint angle and
  // rate by a least-squares line through the first 15 encoder samples (sensor calibration of the model
  // removed); the deflections carried over from the model at the end of the previous segment (at rest
  // for the first); the first 10 % of each segment is left out of the fit.
  void segment_start(Scenario& s, std::size_t first) const;

  // Σ_c SSE_c / Var_c over the samples of `set` (0 train, 1 held out, 2 all).
  double normalised_sse(const Channels& sim, int set) const {
    double J = 0.0;
    for (std::size_t c = 0; c < channels.size(); ++c) J += sse(sim, c, set) / variance(c, set);
    return J;
  }
  double variance(std::size_t c, int set) const {
    const double v = set == 0 ? var_train[c] : set == 1 ? var_held[c] : var_all[c];
    return v > 0.0 ? v : 1.0;
  }
  bool in_set(std::size_t k, int set) const {
    if (burn[k]) return false;
    return set == 2 || (set == 1) == static_cast<bool>(heldout[k]);
  }
  double sse(const Channels& sim, std::size_t c, int set) const;
  double nrmse(const Channels& sim, std::size_t c, int set) const { return std::sqrt(sse(sim, c, set) / variance(c, set)); }
  double mean_nrmse(const Channels& sim, int set) const {
    double s = 0.0;
    for (std::size_t c = 0; c < channels.size(); ++c) s += nrmse(sim, c, set);
    return s / static_cast<double>(channels.size());
  }
  // Normalised residual vector over the training samples (for sensitivities).
  Eigen::VectorXd train_residual(const Channels& sim) const;
};

}  // namespace flexlink::detail
