#include "flexlink/ident/diagnosis.hpp"

#include <nlopt.h>

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <thread>

#include "flexlink/error.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/format.hpp"
#include "ident/detail/linear_replay.hpp"
#include "ident/detail/diagnosis_locate.hpp"
#include "ident/detail/replay_problem.hpp"

namespace flexlink {

const char* to_string(ReplayMode mode) {
  switch (mode) {
    case ReplayMode::Auto: return "auto";
    case ReplayMode::OpenLoop: return "open_loop";
    case ReplayMode::ClosedLoop: return "closed_loop";
    case ReplayMode::MultipleShooting: return "multiple_shooting";
  }
  return "?";
}

ReplayMode replay_mode(const std::string& text, const std::string& what) {
  for (ReplayMode m : {ReplayMode::Auto, ReplayMode::OpenLoop, ReplayMode::ClosedLoop, ReplayMode::MultipleShooting})
    if (text == to_string(m)) return m;
  throw InputError(what + ": '" + text + "' is not one of auto, open_loop, closed_loop, multiple_shooting");
}

std::string CandidateFit::name() const {
  std::string n;
  for (const Effect& e : effects) n += (n.empty() ? "" : "+") + e.name();
  return n;
}

namespace {

using detail::Channels;
using detail::kNaN;
using detail::RecordedInput;
using detail::replay_integrator;
using detail::mean_of;
using Problem = detail::ReplayProblem;
using detail::locate_spectra;
using detail::locate_windows;


// ---- parameters in search coordinates (log for the log-scale ones) -----------------------------------
double to_search(const EffectParameter& p, double v) { return p.log_scale ? std::log(v) : v; }
double from_search(const EffectParameter& p, double z) {
  return std::clamp(p.log_scale ? std::exp(z) : z, p.lower, p.upper);
}

struct Fitter {
  Problem& P;
  std::vector<Effect> effects;
  std::vector<const EffectParameter*> params;  // flattened
  double best_J = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  int evaluations = 0;

  Fitter(Problem& problem, std::vector<Effect> e) : P(problem), effects(std::move(e)) {
    for (const Effect& x : effects)
      for (const EffectParameter& p : x.params) params.push_back(&p);
  }
  std::vector<std::vector<double>> split(const std::vector<double>& x) const {
    std::vector<std::vector<double>> v;
    std::size_t i = 0;
    for (const Effect& e : effects) {
      v.emplace_back();
      for (const EffectParameter& p : e.params) v.back().push_back(from_search(p, x[i++]));
    }
    return v;
  }
  Scenario model(const std::vector<double>& x) const {
    Scenario s = P.nominal;
    const auto v = split(x);
    for (std::size_t i = 0; i < effects.size(); ++i) effects[i].apply(s, v[i]);
    return s;
  }
  Channels run(const std::vector<double>& x) { return P.run(model(x)); }
  double objective(const std::vector<double>& x) {
    ++evaluations;
    double J;
    try {
      J = P.normalised_sse(run(x), 0);
    } catch (const Error&) {
      J = 1e30;  // a parameter set the model cannot simulate (e.g. a failing integrator): reject it
    }
    if (!std::isfinite(J)) J = 1e30;
    if (J < best_J) best_J = J, best_x = x;
    return J;
  }
  static double nlopt_objective(unsigned n, const double* x, double*, void* data) {
    auto* f = static_cast<Fitter*>(data);
    return f->objective(std::vector<double>(x, x + n));
  }
  // The optimiser's first step in parameter i from z (search coordinates): a tenth of the interval, or half the
  // distance from 0, at most 0.45 of the interval (0.7 in log scale).
  double initial_step(std::size_t i, double z) const {
    if (params[i]->log_scale) return 0.7;
    const double range = to_search(*params[i], params[i]->upper) - to_search(*params[i], params[i]->lower);
    return std::min(std::max(0.1 * range, 0.5 * std::abs(z)), 0.45 * range);
  }
  void minimise(std::vector<double> x0, int max_eval) {
    const unsigned n = static_cast<unsigned>(params.size());
    nlopt_opt opt = nlopt_create(n == 1 ? NLOPT_LN_COBYLA : NLOPT_LN_BOBYQA, n);
    std::vector<double> lb(n), ub(n), step(n);
    for (unsigned i = 0; i < n; ++i) {
      lb[i] = to_search(*params[i], params[i]->lower);
      ub[i] = to_search(*params[i], params[i]->upper);
      x0[i] = std::clamp(x0[i], lb[i], ub[i]);
      step[i] = initial_step(i, x0[i]);
    }
    nlopt_set_lower_bounds(opt, lb.data());
    nlopt_set_upper_bounds(opt, ub.data());
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_min_objective(opt, nlopt_objective, this);
    nlopt_set_maxeval(opt, max_eval);
    nlopt_set_xtol_rel(opt, 1e-4);
    nlopt_set_ftol_rel(opt, 1e-7);
    double f = 0.0;
    nlopt_optimize(opt, x0.data(), &f);  // status: best point is tracked in objective() whatever it says
    nlopt_destroy(opt);
  }
};

// Normalised sensitivity of the training residual to each parameter of `effects` at their starting guess
// (forward differences over replays): the candidate's regressors seen through the model.
struct Screening {
  double explained = 0.0;       // share of the residual energy the best linear combination explains
  std::vector<double> x_start;  // the Gauss-Newton step from the guess, in search coordinates
};

Screening screen(Problem& P, const Effect& e, const Eigen::VectorXd& r0) {
  Screening out;
  const std::size_t np = e.params.size();
  Fitter f(P, {e});
  if (np == 0) {
    const Channels sim = f.run({});
    const Eigen::VectorXd r1 = P.train_residual(sim);
    out.explained = 1.0 - r1.squaredNorm() / std::max(r0.squaredNorm(), 1e-300);
    return out;
  }
  // Sensitivities where the effect is absent (its null values: the nominal model, or next to it at a
  // bound), by a forward step into the search interval.
  std::vector<double> x(np);
  for (std::size_t i = 0; i < np; ++i) x[i] = to_search(e.params[i], e.params[i].null);
  const Channels base = f.run(x);
  const Eigen::VectorXd rb = P.train_residual(base);
  Eigen::MatrixXd S(rb.size(), static_cast<Eigen::Index>(np));
  for (std::size_t i = 0; i < np; ++i) {
    std::vector<double> xp = x;
    const EffectParameter& p = e.params[i];
    const double lo = to_search(p, p.lower), hi = to_search(p, p.upper);
    double h = p.log_scale ? 0.3 : 0.01 * std::max(p.upper - p.lower, 1e-12);
    if (x[i] + h > hi) h = -h;  // null at the upper bound: step inwards
    xp[i] = std::clamp(x[i] + h, lo, hi);
    h = xp[i] - x[i];
    S.col(static_cast<Eigen::Index>(i)) = (rb - P.train_residual(f.run(xp))) / h;  // ∂(model)/∂z
  }
  const Eigen::VectorXd dz = S.colPivHouseholderQr().solve(rb);
  out.explained = std::clamp(1.0 - (rb - S * dz).squaredNorm() / std::max(r0.squaredNorm(), 1e-300), -1.0, 1.0);
  out.x_start.resize(np);
  for (std::size_t i = 0; i < np; ++i) {
    const double lo = to_search(e.params[i], e.params[i].lower), hi = to_search(e.params[i], e.params[i].upper);
    out.x_start[i] = std::clamp(x[i] + dz(static_cast<Eigen::Index>(i)), lo, hi);
  }
  return out;
}

// 1σ of the fitted parameters by a batch-means sandwich, A⁻¹ Ω A⁻¹ with A = JᵀJ of the normalised training
// residual r and Ω = Σ_b g_b g_bᵀ, g_b = Σ_{t ∈ batch b} J_tᵀ r_t the score summed over kBatches contiguous
// time batches (every channel's samples of the batch together). Residuals correlated in time — sensor noise is
// white, model-form error is not — then widen the interval by their correlation length, where the white-noise
// σ² A⁻¹ (its limit for white residuals) divides the residual's energy by N as if every sample were
// independent: on a real SRV02 recording that gave a Coulomb torque ± 0.17 %. Batch means rather than a
// kernel (Newey-West) estimate: it needs no bandwidth and stays valid for correlations up to the batch length;
// its price is an Ω with kBatches − 1 degrees of freedom, so the 95 % interval takes Student's t (2.09).
constexpr int kBatches = 20;
constexpr double kStudent95 = 2.093;  // t_{0.975} with kBatches − 1 = 19 degrees of freedom

struct Uncertainty {
  std::vector<std::vector<double>> sigma;                                 // 1σ per effect and parameter
  std::vector<std::vector<std::pair<double, double>>> interval;           // 95 %, within the search bounds
};

Uncertainty uncertainty(Fitter& f) {
  const std::size_t np = f.params.size();
  Uncertainty u;
  if (np == 0) {
    for (const Effect& e : f.effects) u.sigma.emplace_back(e.params.size(), 0.0), u.interval.emplace_back();
    return u;
  }
  const std::vector<double> x = f.best_x;
  const Eigen::VectorXd r = f.P.train_residual(f.run(x));
  Eigen::MatrixXd Jm(r.size(), static_cast<Eigen::Index>(np));
  const auto v0 = f.split(x);
  for (std::size_t i = 0; i < np; ++i) {
    std::vector<double> xp = x;
    const double h = f.params[i]->log_scale ? 1e-3 : 1e-3 * std::max(std::abs(x[i]), 1e-3 * (f.params[i]->upper - f.params[i]->lower));
    xp[i] += h;
    Jm.col(static_cast<Eigen::Index>(i)) = (f.P.train_residual(f.run(xp)) - r) / h;
  }
  // train_residual stacks the channels, each over the same training samples in time order
  const Eigen::Index nc = static_cast<Eigen::Index>(f.P.channels.size());
  const Eigen::Index nt = r.size() / nc;
  Eigen::MatrixXd Omega = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(np), static_cast<Eigen::Index>(np));
  for (int b = 0; b < kBatches; ++b) {
    const Eigen::Index lo = nt * b / kBatches, hi = nt * (b + 1) / kBatches;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(np));
    for (Eigen::Index c = 0; c < nc; ++c)
      g += Jm.middleRows(c * nt + lo, hi - lo).transpose() * r.segment(c * nt + lo, hi - lo);
    Omega += g * g.transpose();
  }
  const Eigen::MatrixXd Ainv = (Jm.transpose() * Jm).completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::MatrixXd cov = Ainv * Omega * Ainv;
  std::size_t i = 0;
  for (std::size_t e = 0; e < f.effects.size(); ++e) {
    u.sigma.emplace_back();
    u.interval.emplace_back();
    for (std::size_t k = 0; k < f.effects[e].params.size(); ++k, ++i) {
      const double sz = std::sqrt(std::max(0.0, cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i))));
      const EffectParameter& p = *f.params[i];
      u.sigma.back().push_back(p.log_scale ? v0[e][k] * sz : sz);  // d value = value · d log(value)
      // in search coordinates (log for the log-scale ones, so the interval stays positive)
      u.interval.back().emplace_back(from_search(p, x[i] - kStudent95 * sz), from_search(p, x[i] + kStudent95 * sz));
    }
  }
  return u;
}

double bic_delta(double J1, double J0, std::size_t N, std::size_t k) {
  const double n = static_cast<double>(N);
  return n * std::log(std::max(J1, 1e-300) / std::max(J0, 1e-300)) + static_cast<double>(k) * std::log(n);
}

// The smallest and largest finite value of a channel (lo > hi when there is none).
std::pair<double, double> finite_range(const std::vector<double>& v) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : v)
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  return {lo, hi};
}

// Why a fit is not a finding, or "": a parameter ended at a bound of its search other than the one where the
// effect is absent (the fit wanted to go further: the model form does not fit), or an effect's main (first)
// parameter has a 95 % interval that contains the value without the effect.
std::string not_a_finding(const CandidateFit& c) {
  for (std::size_t e = 0; e < c.effects.size(); ++e)
    for (std::size_t k = 0; k < c.effects[e].params.size(); ++k) {
      const EffectParameter& p = c.effects[e].params[k];
      if (c.at_bound[e][k])
        return p.name + " ended at a bound of its search (" + format_number(p.lower) + " to " + format_number(p.upper) +
               (p.unit.empty() ? "" : " " + p.unit) + "), so it is not a finding";
      const auto [lo, hi] = c.interval[e][k];
      if (k == 0 && lo <= p.null && p.null <= hi)
        return "its 95 % interval of " + p.name + " (" + format_number(lo) + " to " + format_number(hi) +
               ") contains the value without the effect (" + format_number(p.null) + "), so it is not a finding";
    }
  return "";
}
bool credible(const CandidateFit& c) { return not_a_finding(c).empty(); }

std::string evidence_text(const CandidateFit& f, const std::vector<ResidualWindow>& windows,
                          const std::vector<SpectralFinding>& spectral) {
  if (!f.failure.empty()) return "its replay failed, so it was rejected: " + f.failure;
  std::string caveat = not_a_finding(f);
  if (!caveat.empty()) caveat += "; ";
  std::string s = caveat + "its first-order sensitivity explains " + format_number(std::round(1000.0 * std::max(0.0, f.screening)) / 10.0) +
                  " % of the nominal training residual; the fit lowers the held-out NRMSE from " +
                  format_number(f.heldout_before) + " to " + format_number(f.heldout_after) + " (ΔBIC " +
                  format_number(std::round(f.delta_bic)) + ")";
  if (!windows.empty())
    s += "; the nominal residual is largest in " + format_number(windows[0].start) + "-" + format_number(windows[0].end) +
         " s (" + windows[0].what + ", " + format_number(std::round(100.0 * windows[0].share)) + " % of it)";
  for (const SpectralFinding& sp : spectral)
    if (sp.what.find("shifted") != std::string::npos || sp.what.find("extra") != std::string::npos ||
        sp.what.find("faster") != std::string::npos) {
      s += "; " + sp.channel + ": " + sp.what + " (" + format_number(sp.measured_hz) + " Hz measured)";
      break;
    }
  return s;
}

}  // namespace

Scenario replay_scenario(const Scenario& model, const Recording& rec, ReplayMode mode) {
  Scenario s = model;
  replay_integrator(s);
  s.simulate.duration = rec.t.back() - rec.t.front();
  s.simulate.output_rate = 1.0 / rec.sample_period;
  s.simulate.max_steps = 200000;
  s.output.energy = false;
  // The replay predicts what a sensor reads on average: a channel's rounding to its resolution is measurement
  // noise (variance q²/12), and kept in the model it would make the fit's cost a staircase in every parameter.
  for (SensorSpec& sen : s.sensors) sen.resolution = 0.0;
  if (mode == ReplayMode::ClosedLoop) {
    if (s.controller.kind == ControllerKind::None)
      throw InputError("replay closed_loop: the scenario has no controller to close the loop with");
    s.input = InputSpec{};
    // an added mode (unmodelled_mode) starts at rest: the initial deflections follow the mode count
    std::size_t modes = 0;
    for (const LinkSpec& l : s.arm.links) modes += static_cast<std::size_t>(l.modes.count);
    if (!s.initial.delta.empty()) s.initial.delta.resize(modes, 0.0);
    if (!s.initial.delta_dot.empty()) s.initial.delta_dot.resize(modes, 0.0);
    return s;
  }
  s.controller = ControllerSpec{};
  s.trajectory = TrajectorySpec{};
  s.input = InputSpec{};
  s.input.kind = InputKind::Function;
  auto shared = std::make_shared<const Recording>(rec);
  s.input.function = RecordedInput{shared, rec.t.front()};
  s.input.function_piecewise_constant = true;  // evaluated mid-segment, exactly as a zoh file input
  for (std::size_t k = 1; k < rec.t.size(); ++k) s.input.function_breakpoints.push_back(rec.t[k] - rec.t.front());
  // The arm starts at rest where the encoders say it is (calibration of the model's sensors removed).
  const int n = static_cast<int>(s.arm.links.size());
  s.initial = InitialSpec{};
  s.initial.theta.assign(n, 0.0);
  for (const SensorSpec& sen : s.sensors) {
    const int c = rec.channel(sen.name);
    if (sen.kind != SensorKind::JointAngle || c < 0 || sen.gain == 0.0) continue;
    double sum = 0.0;
    int cnt = 0;
    for (std::size_t k = 0; k < std::min<std::size_t>(5, rec.t.size()); ++k)
      if (std::isfinite(rec.channels[c][k])) sum += rec.channels[c][k], ++cnt;
    if (cnt) s.initial.theta[static_cast<std::size_t>(sen.joint - 1)] = (sum / cnt - sen.bias) / sen.gain;
  }
  return s;
}

namespace {
// The replays run on the uniform grid t_0 + k T (T the median spacing) and are compared with the recording sample by
// sample, so a gap (rows left out) or jitter in its times would shift every later sample against its model value.
void check_uniform(const Recording& r) {
  if (r.uniform) return;
  const double T = r.sample_period;  // the median step, and `uniform` within 1e-6 of it (load_recording)
  for (std::size_t k = 0; k + 1 < r.t.size(); ++k) {
    const double dt = r.t[k + 1] - r.t[k];
    if (std::abs(dt - T) > 1e-6 * T)
      throw InputError(r.path + ": row " + std::to_string(k + 3) + ", column 't': " + format_number(r.t[k + 1]) + " s follows " +
                       format_number(r.t[k]) + " s, a step of " + format_number(dt) + " s where the others are " + format_number(T) +
                       " s: the diagnosis needs uniform sampling; give the missing rows back (their sensor cells may be empty: missing samples)");
  }
}
}  // namespace

Diagnosis diagnose(const Scenario& nominal, const Recording& recording, const DiagnosisOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  if (nominal.arm.links.empty()) throw InputError("diagnose: the scenario has no links");
  check_uniform(recording);
  Problem P;
  P.nominal = nominal;
  P.fast = opt.exact_linear_replay;
  P.rec = std::make_shared<const Recording>(recording);
  const std::size_t N = P.samples();
  Diagnosis D;
  D.channels = recording.channel_names;
  P.channels = recording.channel_names;
  P.measured = recording.channels;
  D.missing = recording.missing;
  D.notes = recording.notes;

  // ---- replay mode --------------------------------------------------------------------------------
  ReplayMode mode = opt.replay;
  if (mode == ReplayMode::Auto) {
    if (nominal.controller.kind != ControllerKind::None) {
      mode = ReplayMode::ClosedLoop;
      D.replay_reason = "the scenario carries the controller, so the model closes its own loop (no drift)";
    } else {
      mode = ReplayMode::OpenLoop;
      D.replay_reason = "open loop under the recorded torque";
    }
  } else {
    D.replay_reason = std::string("selected by option (") + to_string(mode) + ")";
  }
  if (mode == ReplayMode::ClosedLoop) {  // the recorded torque is compared with the model's controller output
    for (std::size_t j = 0; j < recording.input_names.size(); ++j) {
      P.channels.push_back("tau" + std::to_string(j + 1));
      P.measured.push_back(recording.inputs[j]);
      D.missing.push_back(0);
    }
  }
  D.channels = P.channels;
  P.heldout.assign(N, 0);
  P.burn.assign(N, 0);
  const int nb = std::max(3, opt.blocks);
  for (std::size_t k = 0; k < N; ++k) {
    const int b = static_cast<int>(k * static_cast<std::size_t>(nb) / N);
    P.heldout[k] = b % 3 == 1;
  }
  auto set_segments = [&]() {
    P.segments.clear();
    const std::size_t len = std::max<std::size_t>(50, static_cast<std::size_t>(std::round(opt.segment_duration / recording.sample_period)));
    for (std::size_t a = 0; a < N; a += len) {
      const std::size_t b = std::min(N, a + len);
      if (b - a < 10) { P.segments.back().second = b; break; }
      P.segments.emplace_back(a, b);
      for (std::size_t k = a; k < a + (b - a) / 10; ++k) P.burn[k] = 1;
    }
  };
  auto variances = [&]() {
    P.var_train.assign(P.channels.size(), 0.0);
    P.var_held.assign(P.channels.size(), 0.0);
    P.var_all.assign(P.channels.size(), 0.0);
    P.n_train = 0;
    for (std::size_t c = 0; c < P.channels.size(); ++c) {
      for (int set = 0; set < 3; ++set) {
        double s = 0.0, s2 = 0.0, n = 0.0;
        for (std::size_t k = 0; k < N; ++k) {
          if (!P.in_set(k, set) || !std::isfinite(P.measured[c][k])) continue;
          s += P.measured[c][k], s2 += P.measured[c][k] * P.measured[c][k], n += 1.0;
          if (set == 0) ++P.n_train;
        }
        const double v = n > 0 ? s2 - s * s / n : 0.0;
        (set == 0 ? P.var_train : set == 1 ? P.var_held : P.var_all)[c] = v;
      }
    }
  };
  P.mode = mode;
  variances();
  for (std::size_t c = 0; c < P.channels.size(); ++c)
    if (const auto [lo, hi] = finite_range(P.measured[c]); !(hi > lo))
      throw InputError(recording.path + ": column '" + P.channels[c] +
                       "' is constant wherever it is recorded: nothing to compare the model with (remove the sensor from the scenario)");
  const auto t_nominal = std::chrono::steady_clock::now();
  Channels nominal_sim = P.run(nominal);
  const double nominal_replay_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_nominal).count();
  if (opt.replay == ReplayMode::Auto && mode == ReplayMode::OpenLoop) {
    double worst = 0.0;
    for (std::size_t c = 0; c < nominal.sensors.size() && c < P.channels.size(); ++c)
      if (nominal.sensors[c].kind == SensorKind::JointAngle) worst = std::max(worst, P.nrmse(nominal_sim, c, 2));
    if (worst > opt.divergence_nrmse) {
      mode = ReplayMode::MultipleShooting;
      D.replay_reason = "the open-loop replay drifted away (joint-angle NRMSE " + format_number(worst) + " > " +
                        format_number(opt.divergence_nrmse) + "), so the recording is replayed in segments of " +
                        format_number(opt.segment_duration) + " s, each started from the measured state";
    }
  }
  if (mode == ReplayMode::MultipleShooting) {
    P.mode = mode;
    set_segments();
    variances();
    P.set_nominal_starts(nominal);
    nominal_sim = P.run(nominal);
  }
  D.replay = mode;
  D.t.resize(N);
  for (std::size_t k = 0; k < N; ++k) D.t[k] = recording.t[k] - recording.t.front();
  D.measured = P.measured;
  D.nominal = nominal_sim;
  D.heldout = P.heldout;
  for (std::size_t c = 0; c < P.channels.size(); ++c) {
    D.channel_nrmse_before.push_back(P.nrmse(nominal_sim, c, 2));
    D.channel_heldout_before.push_back(P.nrmse(nominal_sim, c, 1));
  }
  const double J0 = P.normalised_sse(nominal_sim, 0);
  const double train0 = P.mean_nrmse(nominal_sim, 0), held0 = P.mean_nrmse(nominal_sim, 1);

  // ---- locate ---------------------------------------------------------------------------------------
  D.windows = locate_windows(P, nominal_sim);
  D.spectral = locate_spectra(P, nominal_sim);

  // ---- explain: screen and fit every candidate, in parallel -------------------------------------------
  std::vector<Effect> candidates = candidate_effects(nominal);
  for (Effect& e : candidates) {  // sensor bias bounds: ± the measured channel's range
    if (e.kind != EffectKind::SensorBias) continue;
    const int c = recording.channel(e.sensor);
    const auto [lo, hi] = finite_range(recording.channels[static_cast<std::size_t>(c)]);
    const double range = std::isfinite(hi - lo) && hi > lo ? hi - lo : 1.0;
    e.params[0].lower = -0.5 * range;
    e.params[0].upper = 0.5 * range;
  }
  if (mode != ReplayMode::OpenLoop)  // a pure delay of the recorded torque is meaningless in closed loop
    candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                    [&](const Effect& e) { return e.kind == EffectKind::TimeDelay && mode == ReplayMode::ClosedLoop; }),
                     candidates.end());
  const Eigen::VectorXd r0 = P.train_residual(nominal_sim);

  // Whether a model is replayed by the exact discretisation here (cheap), not by CVODE.
  auto replays_exactly = [&](const Scenario& model) {
    return P.fast && mode != ReplayMode::MultipleShooting &&
           detail::LinearReplay::make(replay_scenario(model, recording, mode), recording) != nullptr;
  };

  auto fit = [&](std::vector<Effect> effects, std::vector<double> start, double screening) {
    Fitter f(P, effects);
    const std::size_t np = f.params.size();
    std::vector<double> guess(np);
    for (std::size_t i = 0; i < np; ++i) guess[i] = to_search(*f.params[i], f.params[i]->guess);
    if (np == 0) {
      f.objective({});
    } else {
      if (start.size() == np) f.minimise(start, opt.max_evaluations);
      // a second start from the typical value when there was no first, or when the first fell well short of
      // what the screening promised (a non-convex fit) — in 1-D not when the typical value lies within the
      // first fit's initial step, which probed it already
      const bool probed = start.size() == 1 && std::abs(guess[0] - start[0]) <= f.initial_step(0, start[0]);
      if (start.size() != np || (screening >= 0.1 && f.best_J > J0 * (1.0 - 0.5 * screening) && !probed))
        f.minimise(guess, opt.max_evaluations);
      // Multi-start where a replay is cheap (the exact discretisation applies): a grid of 5 points per
      // parameter (4 per parameter in 2-D) across its search interval (log-spaced for the log-scale ones), one
      // replay each; local fits of 15 replays from the best grid points (2 in 1-D, 3 in 2-D), then a polish of
      // the best point found. (A local fit from every grid point, as before, found the same minima on the proof
      // recordings at twice the replays: most starts fall into the basin the screening's start already found.)
      if (np <= 2 && replays_exactly(f.model(guess))) {
        const int per = np == 1 ? 5 : 4;
        const int total = np == 1 ? per : per * per;
        std::vector<std::pair<double, std::vector<double>>> grid;
        for (int g = 0; g < total; ++g) {
          std::vector<double> x0(np);
          int rem = g;
          for (std::size_t i = 0; i < np; ++i) {
            const double lo = to_search(*f.params[i], f.params[i]->lower), hi = to_search(*f.params[i], f.params[i]->upper);
            x0[i] = lo + (hi - lo) * (0.5 + static_cast<double>(rem % per)) / per;
            rem /= per;
          }
          grid.emplace_back(f.objective(x0), x0);
        }
        std::stable_sort(grid.begin(), grid.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        const std::size_t starts = np == 1 ? 2 : 3;
        for (std::size_t g = 0; g < starts && g < grid.size(); ++g) f.minimise(grid[g].second, 15);
        f.minimise(f.best_x, opt.max_evaluations);  // polish the best
      }
      // gravity's sign is not known a priori: a start from the mirrored tilt, unless it lies within the first
      // step of a fit from the best tilt (|2 z| ≤ step), which has probed it already
      for (const Effect& e : effects)
        if (e.kind == EffectKind::Gravity && effects.size() == 1 && f.best_J > 0.5 * J0 &&
            2.0 * std::abs(f.best_x[0]) > f.initial_step(0, f.best_x[0])) {
          std::vector<double> mirror = f.best_x;
          mirror[0] = -mirror[0];
          f.minimise(mirror, opt.max_evaluations);
        }
    }
    CandidateFit c;
    c.effects = effects;
    c.screening = screening;
    c.values = f.split(f.best_x);
    const Channels sim = f.run(f.best_x);
    c.nrmse_before = train0;
    c.heldout_before = held0;
    c.nrmse_after = P.mean_nrmse(sim, 0);
    c.heldout_after = P.mean_nrmse(sim, 1);
    for (std::size_t ch = 0; ch < P.channels.size(); ++ch) {
      c.channel_nrmse_after.push_back(P.nrmse(sim, ch, 2));
      c.channel_heldout_after.push_back(P.nrmse(sim, ch, 1));
    }
    c.delta_bic = bic_delta(f.best_J, J0, P.n_train, np);
    const Uncertainty u = uncertainty(f);
    c.uncertainty = u.sigma;
    c.interval = u.interval;
    // a parameter that ended at a bound of its search, other than the one where the effect is absent
    std::size_t ip = 0;
    for (std::size_t e = 0; e < effects.size(); ++e) {
      c.at_bound.emplace_back();
      for (std::size_t k = 0; k < effects[e].params.size(); ++k, ++ip) {
        const EffectParameter& p = effects[e].params[k];
        const double lo = to_search(p, p.lower), hi = to_search(p, p.upper), z = f.best_x[ip];
        const double tol = 1e-3 * (hi - lo), zn = to_search(p, p.null);
        const bool low = z <= lo + tol && !(zn <= lo + tol), high = z >= hi - tol && !(zn >= hi - tol);
        c.at_bound.back().push_back(low || high);
      }
    }
    c.evaluations = f.evaluations;
    return c;
  };

  // A candidate whose replay fails (CVODE gives up on it): kept in the table, never significant.
  auto failed_fit = [&](std::vector<Effect> effects, const std::string& why) {
    CandidateFit c;
    c.effects = std::move(effects);
    for (const Effect& e : c.effects) {
      c.values.emplace_back(e.params.size(), kNaN);
      c.uncertainty.emplace_back(e.params.size(), kNaN);
      c.interval.emplace_back(e.params.size(), std::make_pair(kNaN, kNaN));
      c.at_bound.emplace_back(e.params.size(), 0);
    }
    c.nrmse_before = c.nrmse_after = train0;
    c.heldout_before = c.heldout_after = held0;
    c.channel_nrmse_after = D.channel_nrmse_before;
    c.channel_heldout_after = D.channel_heldout_before;
    c.failure = why;
    return c;
  };
  // Cheap candidates: replayed by the exact discretisation (at their typical values), the others by CVODE.
  std::vector<char> cheap(candidates.size(), 0);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    Scenario probe = nominal;
    std::vector<double> typical;
    for (const EffectParameter& p : candidates[i].params) typical.push_back(p.guess);
    candidates[i].apply(probe, typical);
    cheap[i] = replays_exactly(probe);
  }
  // Longest first (CVODE candidates, more parameters first), so that no thread is left with a long fit at the
  // end; each fit goes to its candidate's place, the order changes no result.
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (cheap[a] != cheap[b]) return cheap[b] > cheap[a];
    return !cheap[a] && candidates[a].params.size() > candidates[b].params.size();
  });
  std::vector<CandidateFit> fits(candidates.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  const int nt = std::max(1, opt.threads);
  // Progress: elapsed time and an estimate of the time left from the mean wall time of the finished fits of
  // each kind (cheap, CVODE), shared among the threads. Before a cheap fit has finished, one is taken as 70
  // replays (a 1-D fit with its grid) of the nominal's, when that was cheap too; else a kind not yet seen takes
  // the other's mean.
  const bool nominal_cheap = replays_exactly(nominal);
  double spent[2] = {0.0, 0.0};
  int done[2] = {0, 0}, total[2] = {0, 0};
  for (std::size_t i = 0; i < candidates.size(); ++i) ++total[cheap[i] ? 0 : 1];
  auto elapsed = [&]() { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };
  auto timing = [&](std::size_t i, double seconds) {  // under progress_mutex
    const int kind = cheap[i] ? 0 : 1;
    spent[kind] += seconds, ++done[kind];
    double left = 0.0;
    for (int k = 0; k < 2; ++k) {
      const int seen = done[k] ? k : 1 - k;
      double mean = done[seen] ? spent[seen] / done[seen] : 0.0;
      if (k == 0 && !done[0] && nominal_cheap) mean = 70.0 * nominal_replay_time;
      left += (total[k] - done[k]) * mean;
    }
    return " [" + std::to_string(done[0] + done[1]) + "/" + std::to_string(candidates.size()) + ", " +
           format_number(std::round(elapsed())) + " s, about " + format_number(std::round(left / nt)) + " s left]";
  };
  auto worker = [&]() {
    for (std::size_t n = next++; n < candidates.size(); n = next++) {
      const std::size_t i = order[n];
      const auto t_fit = std::chrono::steady_clock::now();
      try {
        const Screening sc = screen(P, candidates[i], r0);
        // cheap candidates (exact discretisation) are always fitted: a sensitivity at the null can vanish
        // (a gear spring at its rigid bound) while the effect is large
        if (sc.explained >= opt.min_screening || candidates[i].params.empty() || cheap[i]) {
          fits[i] = fit({candidates[i]}, sc.x_start, sc.explained);
        } else {  // its sensitivity explains next to nothing: not worth a fit
          CandidateFit& c = fits[i];
          c.effects = {candidates[i]};
          c.screening = sc.explained;
          c.values = {std::vector<double>(candidates[i].params.size())};
          for (std::size_t k = 0; k < candidates[i].params.size(); ++k)
            c.values[0][k] = from_search(candidates[i].params[k], sc.x_start[k]);
          c.uncertainty = {std::vector<double>(candidates[i].params.size(), kNaN)};
          c.interval = {std::vector<std::pair<double, double>>(candidates[i].params.size(), {kNaN, kNaN})};
          c.at_bound = {std::vector<char>(candidates[i].params.size(), 0)};
          c.nrmse_before = c.nrmse_after = train0;
          c.heldout_before = c.heldout_after = held0;
          c.channel_nrmse_after = D.channel_nrmse_before;
          c.channel_heldout_after = D.channel_heldout_before;
          c.evaluations = 1 + static_cast<int>(candidates[i].params.size());
        }
        std::lock_guard<std::mutex> lock(progress_mutex);
        const std::string when = timing(i, std::chrono::duration<double>(std::chrono::steady_clock::now() - t_fit).count());
        if (opt.progress)
          opt.progress("fitted " + candidates[i].name() + (candidates[i].sensor.empty() ? "" : "(" + candidates[i].sensor + ")") +
                       ": held-out NRMSE " + format_number(fits[i].heldout_before) + " -> " + format_number(fits[i].heldout_after) +
                       " (" + std::to_string(fits[i].evaluations) + " replays)" + when);
      } catch (const Error& e) {
        // a model the integrator cannot replay is a rejected candidate, not a failed diagnosis
        fits[i] = failed_fit({candidates[i]}, e.what());
        std::lock_guard<std::mutex> lock(progress_mutex);
        const std::string when = timing(i, std::chrono::duration<double>(std::chrono::steady_clock::now() - t_fit).count());
        if (opt.progress) opt.progress(candidates[i].name() + ": its replay failed (" + std::string(e.what()) + "), rejected" + when);
      } catch (...) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  {
    std::vector<std::thread> pool;
    for (int i = 1; i < nt; ++i) pool.emplace_back(worker);
    worker();
    for (std::thread& th : pool) th.join();
  }
  if (failure) std::rethrow_exception(failure);

  auto passes = [&](const CandidateFit& c, double held_ref) {
    return c.heldout_after <= (1.0 - opt.min_heldout_gain) * held_ref && c.delta_bic < -opt.bic_threshold && credible(c);
  };
  for (CandidateFit& c : fits) c.significant = passes(c, held0);
  std::sort(fits.begin(), fits.end(), [](const CandidateFit& a, const CandidateFit& b) {
    if (a.significant != b.significant) return a.significant;
    return a.heldout_after < b.heldout_after;
  });

  // ---- nested effects: stiction contains Coulomb friction (breakaway 0); the richer one must beat the
  // simpler by the significance rule, or the simpler is ranked first.
  auto index_of = [&](EffectKind k) {
    for (std::size_t i = 0; i < fits.size(); ++i)
      if (fits[i].effects.size() == 1 && fits[i].effects[0].kind == k) return static_cast<int>(i);
    return -1;
  };
  if (!fits.empty() && fits[0].significant && fits[0].effects[0].kind == EffectKind::Stiction) {
    const int c = index_of(EffectKind::CoulombFriction);
    if (c > 0 && fits[static_cast<std::size_t>(c)].significant) {
      const CandidateFit& simple = fits[static_cast<std::size_t>(c)];
      const bool richer = fits[0].heldout_after <= (1.0 - opt.min_heldout_gain) * simple.heldout_after &&
                          fits[0].delta_bic - simple.delta_bic < -opt.bic_threshold;
      if (!richer) fits[0].significant = false;  // it adds nothing significant to the Coulomb law it contains
    }
    std::stable_sort(fits.begin(), fits.end(), [](const CandidateFit& a, const CandidateFit& b) { return a.significant > b.significant; });
  }

  // ---- combinations: the best single effect with each of the next significant ones, when it leaves a
  // held-out residual well above the sensor noise (estimated from second differences of each measurement:
  // var(Δ²y) = 6σ² for white noise; the signal's own Δ² is negligible when it is well sampled)
  double floor_nrmse = 0.0;
  for (std::size_t c = 0; c < P.channels.size(); ++c) {
    double s2 = 0.0, n = 0.0;
    for (std::size_t k = 1; k + 1 < N; ++k) {
      const double d2 = P.measured[c][k + 1] - 2.0 * P.measured[c][k] + P.measured[c][k - 1];
      if (std::isfinite(d2)) s2 += d2 * d2, n += 1.0;
    }
    const double var_noise = n > 0 ? s2 / (6.0 * n) : 0.0;
    floor_nrmse += std::sqrt(var_noise * static_cast<double>(N) / P.variance(c, 2)) / static_cast<double>(P.channels.size());
  }
  D.noise_floor_nrmse = floor_nrmse;
  if (!fits.empty() && fits[0].significant && fits[0].heldout_after > 2.0 * floor_nrmse) {
    const CandidateFit& best = fits[0];
    std::vector<CandidateFit> pairs;
    for (std::size_t i = 1; i < fits.size() && pairs.size() < 3; ++i) {
      if (!fits[i].significant || fits[i].effects[0].kind == best.effects[0].kind) continue;
      const auto nested = [](EffectKind a, EffectKind b) {  // stiction contains Coulomb friction
        return (a == EffectKind::Stiction && b == EffectKind::CoulombFriction) || (b == EffectKind::Stiction && a == EffectKind::CoulombFriction);
      };
      if (nested(fits[i].effects[0].kind, best.effects[0].kind)) continue;
      std::vector<double> start;
      for (std::size_t e = 0; e < 2; ++e) {
        const CandidateFit& src = e == 0 ? best : fits[i];
        for (std::size_t k = 0; k < src.values[0].size(); ++k) start.push_back(to_search(src.effects[0].params[k], src.values[0][k]));
      }
      CandidateFit pair;
      try {
        pair = fit({best.effects[0], fits[i].effects[0]}, start, 0.0);
      } catch (const Error& e) {
        pair = failed_fit({best.effects[0], fits[i].effects[0]}, e.what());
      }
      // Against the single effect: held-out gain and ΔBIC relative to it.
      const double dbic = pair.delta_bic - best.delta_bic;
      pair.significant = pair.heldout_after <= (1.0 - opt.min_heldout_gain) * best.heldout_after && dbic < -opt.bic_threshold && credible(pair);
      if (opt.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        opt.progress("fitted " + pair.name() + ": held-out NRMSE " + format_number(pair.heldout_after) + " (" +
                     std::to_string(pair.evaluations) + " replays) [pair, " + format_number(std::round(elapsed())) + " s]");
      }
      pairs.push_back(pair);
    }
    for (CandidateFit& p : pairs) fits.push_back(p);
    std::sort(fits.begin(), fits.end(), [](const CandidateFit& a, const CandidateFit& b) {
      if (a.significant != b.significant) return a.significant;
      return a.heldout_after < b.heldout_after;
    });
  }
  for (CandidateFit& c : fits) c.evidence = evidence_text(c, D.windows, D.spectral);
  D.candidates = fits;

  // ---- verdict and the fitted model ---------------------------------------------------------------
  D.fitted_scenario = nominal;
  D.fitted = nominal_sim;
  if (!fits.empty() && fits[0].significant) {
    // a pair is only selected when it beat its single effect (its significance says so)
    D.selected.push_back(fits[0]);
    for (std::size_t e = 0; e < fits[0].effects.size(); ++e) fits[0].effects[e].apply(D.fitted_scenario, fits[0].values[e]);
    D.fitted = P.run(D.fitted_scenario);
    D.verdict = "missing: " + fits[0].name();
  } else {
    D.verdict = "nothing missing";
  }
  D.run_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return D;
}

}  // namespace flexlink
