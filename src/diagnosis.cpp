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
#include "flexlink/sim/simulate.hpp"
#include "format.hpp"
#include "hann_spectrum.hpp"
#include "linear_replay.hpp"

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

std::string CandidateFit::name() const {
  std::string n;
  for (const Effect& e : effects) n += (n.empty() ? "" : "+") + e.name();
  return n;
}

namespace {

using Channels = std::vector<std::vector<double>>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Integrator settings of every replay (and of fitted.yaml): Adams, or BDF with a gearbox spring (stiff).
void replay_integrator(Scenario& s) {
  const JointSpec& j = s.arm.joints.at(0);
  // (the fitted Coulomb law's slope F_c/v_c, v_c = 0.01 rad/s, is far from stiff for these arms)
  const bool stiff = j.actuator.joint_stiffness > 0.0;
  s.simulate.integrator = stiff ? Integrator::CvodeBdf : Integrator::CvodeAdams;
  s.simulate.rtol = 1e-5;  // integration error stays two orders below realistic sensor noise
  s.simulate.atol = 1e-9;
  s.simulate.max_step = 0.0;
}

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

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / static_cast<double>(n) : 0.0;
}

struct Problem {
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
  void fill_into(const SimulationResult& r, std::size_t first, std::size_t last, Channels& out) const {
    const double dt = rec->sample_period;
    const std::vector<double>& ts = r.table.column("t");
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const std::vector<double>& v = r.table.column(channels[c]);
      for (std::size_t k = first; k < last; ++k) {
        // simulation time of sample k; uniform recordings hit the output grid exactly
        const double tk = rec->t[k] - rec->t[first];
        const double pos = tk / dt;
        const std::size_t i = std::min(static_cast<std::size_t>(std::floor(pos + 1e-9)), ts.size() - 1);
        const double f = std::clamp(pos - static_cast<double>(i), 0.0, 1.0);
        out[c][k] = (i + 1 < v.size() && f > 1e-9) ? v[i] + f * (v[i + 1] - v[i]) : v[i];
      }
    }
  }

  // The model's channels at every recording sample.
  Channels run(const Scenario& model) {
    ++replays;
    Channels out(channels.size(), std::vector<double>(samples(), kNaN));
    auto fill = [&](const SimulationResult& r, std::size_t first, std::size_t last) { fill_into(r, first, last, out); };
    if (fast) {
      const Scenario replayed = replay_scenario(model, *rec, mode == ReplayMode::ClosedLoop ? mode : ReplayMode::OpenLoop);
      if (const auto lin = detail::LinearReplay::make(replayed, *rec)) {
        if (mode == ReplayMode::ClosedLoop) {
          const InitialSpec& i = replayed.initial;
          lin->run(0, samples(), i.theta, i.theta_dot, i.delta, i.delta_dot, out);
          return out;
        }
        if (mode == ReplayMode::OpenLoop) {
          lin->run(0, samples(), replayed.initial.theta, {}, {}, {}, out);
          return out;
        }
        // multiple shooting: each segment from its least-squares start state under this model (the old
        // estimate — measured θ, θ̇, deflections carried over — only when a segment has too few samples)
        std::vector<double> delta, delta_dot;
        for (const auto& [first, last] : segments) {
          const Eigen::VectorXd x0 = lin->estimate_start(first, last, measured, state_weights(), state_window(first, last));
          InitialSpec i;
          if (x0.size() == 0) {
            Scenario s = model;
            segment_start(s, first);
            i = s.initial;
            i.delta = delta, i.delta_dot = delta_dot;
          } else {
            i = initial_from_state(x0);
          }
          lin->run(first, last, i.theta, i.theta_dot, i.delta, i.delta_dot, out, &delta, &delta_dot);
        }
        return out;
      }
    }
    if (mode != ReplayMode::MultipleShooting) {
      fill(simulate(replay_scenario(model, *rec, mode)), 0, samples());
      return out;
    }
    std::vector<double> delta, delta_dot;  // the model's deflections at the end of the previous segment
    for (std::size_t g = 0; g < segments.size(); ++g) {
      const auto [first, last] = segments[g];
      Scenario s = replay_scenario(model, *rec, ReplayMode::OpenLoop);
      s.simulate.duration = rec->t[last - 1] - rec->t[first];
      if (!(s.simulate.duration > 0.0)) continue;
      s.input.function = RecordedInput{rec, rec->t[first]};
      s.input.function_breakpoints.clear();
      for (std::size_t k = first + 1; k < last; ++k) s.input.function_breakpoints.push_back(rec->t[k] - rec->t[first]);
      if (g < nominal_starts.size() && nominal_starts[g].size() > 0) {
        // the nominal's least-squares start state (a nonlinear candidate cannot be superposed), corrected by
        // one simplified Gauss-Newton step with the candidate's own replay of the state window
        Eigen::VectorXd x = nominal_starts[g];
        const detail::StartCorrector& corr = correctors[g];
        if (corr.step.cols() > 0 && corr.window_end > first + 1) {
          Scenario w = s;
          w.initial = initial_from_state(x, s.arm.links.back().modes.count);
          w.simulate.duration = rec->t[corr.window_end - 1] - rec->t[first];
          Channels win(channels.size(), std::vector<double>(samples(), kNaN));
          fill_into(simulate(w), first, corr.window_end, win);
          Eigen::VectorXd r(static_cast<Eigen::Index>(corr.rows.size()));
          bool finite = true;
          for (std::size_t i = 0; i < corr.rows.size(); ++i) {
            const auto [c, k] = corr.rows[i];
            r(static_cast<Eigen::Index>(i)) = corr.sqrt_weight[i] * (measured[c][k] - win[c][k]);
            finite = finite && std::isfinite(r(static_cast<Eigen::Index>(i)));
          }
          if (finite) x += corr.step * r;
        }
        s.initial = initial_from_state(x, s.arm.links.back().modes.count);
      } else {
        segment_start(s, first);
        s.initial.delta = delta;
        s.initial.delta_dot = delta_dot;
      }
      const SimulationResult r = simulate(s);
      fill(r, first, last);
      delta.clear(), delta_dot.clear();
      for (std::size_t c = 0; c < r.table.names.size(); ++c) {
        const std::string& nm = r.table.names[c];
        if (nm.rfind("delta", 0) == 0) delta.push_back(r.table.columns[c].back());
        if (nm.rfind("ddelta", 0) == 0) delta_dot.push_back(r.table.columns[c].back());
      }
    }
    return out;
  }

  // Multiple shooting: the nominal's least-squares segment states, for the CVODE candidates.
  std::vector<Eigen::VectorXd> nominal_starts;
  std::vector<detail::StartCorrector> correctors;  // per segment, from the nominal's estimate
  // A nonlinear nominal gives its states through its linear part (Coulomb law, stiction, dead zone, backlash
  // and stiffening left out): an estimate of the segment state only, the replays keep the whole model.
  void set_nominal_starts(const Scenario& nominal) {
    nominal_starts.clear();
    correctors.clear();
    Scenario linear = nominal;
    linear.arm.geometric_stiffening = false;
    linear.arm.inertia_approximation = InertiaApproximation::Exact;
    for (JointSpec& j : linear.arm.joints) {
      j.friction.coulomb = j.friction.stiction = 0.0;
      j.actuator.dead_zone = j.actuator.backlash = 0.0;
    }
    const auto lin = detail::LinearReplay::make(replay_scenario(linear, *rec, ReplayMode::OpenLoop), *rec);
    if (!lin) return;
    correctors.resize(segments.size());
    for (std::size_t g = 0; g < segments.size(); ++g) {
      const auto [first, last] = segments[g];
      nominal_starts.push_back(
          lin->estimate_start(first, last, measured, state_weights(), state_window(first, last), &correctors[g]));
    }
  }
  // The segment state is fitted on the segment's first training samples, a quarter of its length (start-up
  // samples included, held-out ones never): long enough to observe the rigid motion and the first mode,
  // short enough that what the model lacks (friction, say) has not yet bent the estimate — over the whole
  // segment the missing physics would be absorbed into the start states.
  std::vector<char> state_window(std::size_t first, std::size_t last) const {
    std::vector<char> use(samples(), 0);
    const std::size_t want = std::max<std::size_t>((last - first) / 4, 20);
    for (std::size_t k = first, got = 0; k < last && got < want; ++k)
      if (!heldout[k]) use[k] = 1, ++got;
    return use;
  }
  std::vector<double> state_weights() const {  // the fit's 1/Var_c (training set)
    std::vector<double> w;
    for (std::size_t c = 0; c < channels.size(); ++c) w.push_back(1.0 / variance(c, 0));
    return w;
  }
  // (θ, δ, θ̇, δ̇) of a one-link model as an InitialSpec with `modes` deflections (0: as many as x has).
  static InitialSpec initial_from_state(const Eigen::VectorXd& x, int modes = 0) {
    const int nq = static_cast<int>(x.size() / 2);
    InitialSpec i;
    i.theta = {x(0)};
    i.theta_dot = {x(nq)};
    const int ne = modes > 0 ? modes : nq - 1;
    for (int j = 0; j < ne; ++j) {
      i.delta.push_back(j < nq - 1 ? x(1 + j) : 0.0);
      i.delta_dot.push_back(j < nq - 1 ? x(nq + 1 + j) : 0.0);
    }
    return i;
  }

  // Multiple shooting: the segment's initial state from the measurements at its start — joint angle and
  // rate by a least-squares line through the first 15 encoder samples (sensor calibration of the model
  // removed); the deflections carried over from the model at the end of the previous segment (at rest
  // for the first); the first 10 % of each segment is left out of the fit.
  void segment_start(Scenario& s, std::size_t first) const {
    const int n = static_cast<int>(s.arm.links.size());
    s.initial = InitialSpec{};
    s.initial.theta.assign(n, 0.0);
    s.initial.theta_dot.assign(n, 0.0);
    for (std::size_t c = 0; c < s.sensors.size(); ++c) {
      const SensorSpec& sen = s.sensors[c];
      if (sen.kind != SensorKind::JointAngle) continue;
      const int m = rec->channel(sen.name);
      if (m < 0) continue;
      double st = 0, sy = 0, stt = 0, sty = 0;
      int cnt = 0;
      for (std::size_t k = first; k < std::min(first + 15, samples()); ++k) {
        const double y = rec->channels[static_cast<std::size_t>(m)][k];
        if (!std::isfinite(y)) continue;
        const double tk = rec->t[k] - rec->t[first], th = (y - sen.bias) / sen.gain;
        st += tk, sy += th, stt += tk * tk, sty += tk * th, ++cnt;
      }
      if (cnt < 2) continue;
      const double slope = (cnt * sty - st * sy) / (cnt * stt - st * st);
      s.initial.theta[static_cast<std::size_t>(sen.joint - 1)] = (sy - slope * st) / cnt;
      s.initial.theta_dot[static_cast<std::size_t>(sen.joint - 1)] = slope;
    }
  }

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
  double sse(const Channels& sim, std::size_t c, int set) const {
    double s = 0.0;
    for (std::size_t k = 0; k < samples(); ++k) {
      if (!in_set(k, set)) continue;
      const double r = measured[c][k] - sim[c][k];
      if (std::isfinite(r)) s += r * r;
    }
    return s;
  }
  double nrmse(const Channels& sim, std::size_t c, int set) const { return std::sqrt(sse(sim, c, set) / variance(c, set)); }
  double mean_nrmse(const Channels& sim, int set) const {
    double s = 0.0;
    for (std::size_t c = 0; c < channels.size(); ++c) s += nrmse(sim, c, set);
    return s / static_cast<double>(channels.size());
  }
  // Normalised residual vector over the training samples (for sensitivities).
  Eigen::VectorXd train_residual(const Channels& sim) const {
    std::vector<double> r;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const double w = 1.0 / std::sqrt(variance(c, 0));
      for (std::size_t k = 0; k < samples(); ++k) {
        if (!in_set(k, 0)) continue;
        const double e = measured[c][k] - sim[c][k];
        r.push_back(std::isfinite(e) ? w * e : 0.0);
      }
    }
    return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  }
};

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
  void minimise(std::vector<double> x0, int max_eval) {
    const unsigned n = static_cast<unsigned>(params.size());
    nlopt_opt opt = nlopt_create(n == 1 ? NLOPT_LN_COBYLA : NLOPT_LN_BOBYQA, n);
    std::vector<double> lb(n), ub(n), step(n);
    for (unsigned i = 0; i < n; ++i) {
      lb[i] = to_search(*params[i], params[i]->log_scale ? params[i]->lower : params[i]->lower);
      ub[i] = to_search(*params[i], params[i]->upper);
      x0[i] = std::clamp(x0[i], lb[i], ub[i]);
      step[i] = params[i]->log_scale ? 0.7 : std::max(0.1 * (ub[i] - lb[i]), 0.5 * std::abs(x0[i]));
      step[i] = std::min(step[i], 0.45 * (ub[i] - lb[i]));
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

// 1σ of the fitted parameters from JᵀJ of the normalised training residual (white-noise assumption:
// correlated residuals make this optimistic).
std::vector<std::vector<double>> uncertainty(Fitter& f, double J, std::size_t N) {
  const std::size_t np = f.params.size();
  std::vector<std::vector<double>> u;
  if (np == 0) {
    for (const Effect& e : f.effects) u.emplace_back(e.params.size(), 0.0);
    return u;
  }
  const std::vector<double> x = f.best_x;
  const Eigen::VectorXd r = f.P.train_residual(f.run(x));
  Eigen::MatrixXd Jm(r.size(), static_cast<Eigen::Index>(np));
  std::vector<double> dv(np);
  const auto v0 = f.split(x);
  for (std::size_t i = 0; i < np; ++i) {
    std::vector<double> xp = x;
    const double h = f.params[i]->log_scale ? 1e-3 : 1e-3 * std::max(std::abs(x[i]), 1e-3 * (f.params[i]->upper - f.params[i]->lower));
    xp[i] += h;
    Jm.col(static_cast<Eigen::Index>(i)) = (f.P.train_residual(f.run(xp)) - r) / h;
    dv[i] = h;
  }
  const double sigma2 = J / std::max<double>(1.0, static_cast<double>(N) - static_cast<double>(np));
  const Eigen::MatrixXd cov = (Jm.transpose() * Jm).completeOrthogonalDecomposition().pseudoInverse() * sigma2;
  std::size_t i = 0;
  for (std::size_t e = 0; e < f.effects.size(); ++e) {
    u.emplace_back();
    for (std::size_t k = 0; k < f.effects[e].params.size(); ++k, ++i) {
      const double sz = std::sqrt(std::max(0.0, cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i))));
      u.back().push_back(f.params[i]->log_scale ? v0[e][k] * sz : sz);  // d value = value · d log(value)
    }
  }
  return u;
}

// ---- locate: windows and spectra -----------------------------------------------------------------------
std::vector<ResidualWindow> locate_windows(const Problem& P, const Channels& sim) {
  const std::size_t N = P.samples();
  const double T = P.rec->t.back() - P.rec->t.front();
  const int nw = std::clamp(static_cast<int>(std::round(T / 0.5)), 4, 40);
  std::vector<ResidualWindow> w(static_cast<std::size_t>(nw));
  std::vector<double> energy(static_cast<std::size_t>(nw), 0.0);
  double total = 0.0;
  for (std::size_t c = 0; c < P.channels.size(); ++c) {
    const double v = P.variance(c, 2);
    for (std::size_t k = 0; k < N; ++k) {
      const double r = P.measured[c][k] - sim[c][k];
      if (!std::isfinite(r)) continue;
      const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(nw) - 1, k * static_cast<std::size_t>(nw) / N);
      energy[i] += r * r / v;
      total += r * r / v;
    }
  }
  // What the arm does in each window, from the measured joint angle (first joint_angle channel).
  int angle = -1;
  for (std::size_t c = 0; c < P.nominal.sensors.size(); ++c)
    if (P.nominal.sensors[c].kind == SensorKind::JointAngle) { angle = P.rec->channel(P.nominal.sensors[c].name); break; }
  std::vector<double> rate(N, 0.0);
  double peak_rate = 0.0;
  if (angle >= 0) {
    const auto& th = P.rec->channels[static_cast<std::size_t>(angle)];
    const std::size_t h = std::max<std::size_t>(1, static_cast<std::size_t>(std::round(0.01 / P.rec->sample_period)));
    for (std::size_t k = h; k + h < N; ++k) {
      const double d = (th[k + h] - th[k - h]) / (P.rec->t[k + h] - P.rec->t[k - h]);
      rate[k] = std::isfinite(d) ? d : 0.0;
      peak_rate = std::max(peak_rate, std::abs(rate[k]));
    }
  }
  for (int i = 0; i < nw; ++i) {
    const std::size_t a = static_cast<std::size_t>(i) * N / static_cast<std::size_t>(nw);
    const std::size_t b = static_cast<std::size_t>(i + 1) * N / static_cast<std::size_t>(nw);
    ResidualWindow& x = w[static_cast<std::size_t>(i)];
    x.start = P.rec->t[a] - P.rec->t.front();
    x.end = P.rec->t[b - 1] - P.rec->t.front();
    x.share = total > 0.0 ? energy[static_cast<std::size_t>(i)] / total : 0.0;
    double mx = 0.0;
    bool reversal = false;
    for (std::size_t k = a; k < b; ++k) {
      mx = std::max(mx, std::abs(rate[k]));
      if (k > a && rate[k] * rate[k - 1] < 0.0 && std::abs(rate[k]) > 0.02 * peak_rate) reversal = true;
    }
    x.what = angle < 0 ? "—" : mx < 0.05 * peak_rate ? "rest" : reversal ? "motion reversal" : mx > 0.5 * peak_rate ? "fast slew" : "moving";
  }
  std::sort(w.begin(), w.end(), [](const ResidualWindow& a, const ResidualWindow& b) { return a.share > b.share; });
  return w;
}

// Resonance peaks of a signal (above 0.5 Hz): local maxima of the Hann-windowed amplitude spectrum within
// 20 % of the largest, with their half-power bandwidths.
struct Peak { double hz, width, height; };
std::vector<Peak> peaks(const std::vector<double>& y_in, double dt) {
  const std::size_t N = y_in.size();
  const std::vector<double> a = detail::hann_fft_magnitude(y_in, mean_of(y_in));
  const double df = 1.0 / (static_cast<double>(N) * dt);
  double top = 0.0;
  const std::size_t k0 = static_cast<std::size_t>(std::ceil(0.5 / df)) + 1;
  for (std::size_t k = k0; k < a.size(); ++k) top = std::max(top, a[k]);
  std::vector<Peak> out;
  for (std::size_t k = std::max<std::size_t>(k0, 2); k + 2 < a.size(); ++k) {
    if (!(a[k] > a[k - 1] && a[k] >= a[k + 1] && a[k] > a[k - 2] && a[k] >= a[k + 2] && a[k] > 0.2 * top)) continue;
    // parabolic interpolation of the peak in log amplitude
    const double l = std::log(a[k - 1]), c = std::log(a[k]), r = std::log(a[k + 1]);
    const double d = 0.5 * (l - r) / (l - 2.0 * c + r);
    std::size_t lo = k, hi = k;
    while (lo > 0 && a[lo] > a[k] / std::sqrt(2.0)) --lo;
    while (hi + 1 < a.size() && a[hi] > a[k] / std::sqrt(2.0)) ++hi;
    out.push_back({(static_cast<double>(k) + d) * df, static_cast<double>(hi - lo) * df, a[k]});
  }
  return out;
}

std::vector<SpectralFinding> locate_spectra(const Problem& P, const Channels& sim) {
  std::vector<SpectralFinding> out;
  for (std::size_t c = 0; c < P.channels.size(); ++c) {
    if (P.channels[c].rfind("tau", 0) == 0) continue;
    const std::vector<Peak> pm = peaks(P.measured[c], P.rec->sample_period);
    const std::vector<Peak> ps = peaks(sim[c], P.rec->sample_period);
    for (const Peak& m : pm) {
      const Peak* best = nullptr;
      for (const Peak& s : ps)
        if (!best || std::abs(s.hz - m.hz) < std::abs(best->hz - m.hz)) best = &s;
      SpectralFinding f;
      f.channel = P.channels[c];
      f.measured_hz = m.hz;
      f.measured_decay = m.width;
      if (best && std::abs(best->hz - m.hz) < 0.25 * m.hz) {
        f.model_hz = best->hz;
        f.model_decay = best->width;
        const double shift = (m.hz - best->hz) / best->hz;
        f.what = std::abs(shift) > 0.01 ? "resonance shifted by " + detail::num(100.0 * shift) + " %"
                                        : "resonance where the model has it";
        if (m.width > 1.5 * best->width + 1e-9) f.what += "; decays faster than the model";
      } else {
        f.what = "extra resonance: no model peak within 25 %";
      }
      out.push_back(f);
    }
  }
  return out;
}

double bic_delta(double J1, double J0, std::size_t N, std::size_t k) {
  const double n = static_cast<double>(N);
  return n * std::log(std::max(J1, 1e-300) / std::max(J0, 1e-300)) + static_cast<double>(k) * std::log(n);
}

std::string evidence_text(const CandidateFit& f, const std::vector<ResidualWindow>& windows,
                          const std::vector<SpectralFinding>& spectral) {
  std::string s = "its first-order sensitivity explains " + detail::num(std::round(1000.0 * std::max(0.0, f.screening)) / 10.0) +
                  " % of the nominal training residual; the fit lowers the held-out NRMSE from " +
                  detail::num(f.heldout_before) + " to " + detail::num(f.heldout_after) + " (ΔBIC " +
                  detail::num(std::round(f.delta_bic)) + ")";
  if (!windows.empty())
    s += "; the nominal residual is largest in " + detail::num(windows[0].start) + "-" + detail::num(windows[0].end) +
         " s (" + windows[0].what + ", " + detail::num(std::round(100.0 * windows[0].share)) + " % of it)";
  for (const SpectralFinding& sp : spectral)
    if (sp.what.find("shifted") != std::string::npos || sp.what.find("extra") != std::string::npos ||
        sp.what.find("faster") != std::string::npos) {
      s += "; " + sp.channel + ": " + sp.what + " (" + detail::num(sp.measured_hz) + " Hz measured)";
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
    if (sen.kind != SensorKind::JointAngle || c < 0) continue;
    double sum = 0.0;
    int cnt = 0;
    for (std::size_t k = 0; k < std::min<std::size_t>(5, rec.t.size()); ++k)
      if (std::isfinite(rec.channels[c][k])) sum += rec.channels[c][k], ++cnt;
    if (cnt) s.initial.theta[static_cast<std::size_t>(sen.joint - 1)] = (sum / cnt - sen.bias) / sen.gain;
  }
  return s;
}

Diagnosis diagnose(const Scenario& nominal, const Recording& recording, const DiagnosisOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  if (nominal.arm.links.empty()) throw InputError("diagnose: the scenario has no links");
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
  Channels nominal_sim = P.run(nominal);
  if (opt.replay == ReplayMode::Auto && mode == ReplayMode::OpenLoop) {
    double worst = 0.0;
    for (std::size_t c = 0; c < nominal.sensors.size() && c < P.channels.size(); ++c)
      if (nominal.sensors[c].kind == SensorKind::JointAngle) worst = std::max(worst, P.nrmse(nominal_sim, c, 2));
    if (worst > opt.divergence_nrmse) {
      mode = ReplayMode::MultipleShooting;
      D.replay_reason = "the open-loop replay drifted away (joint-angle NRMSE " + detail::num(worst) + " > " +
                        detail::num(opt.divergence_nrmse) + "), so the recording is replayed in segments of " +
                        detail::num(opt.segment_duration) + " s, each started from the measured state";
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
  for (std::size_t c = 0; c < P.channels.size(); ++c) D.channel_nrmse_before.push_back(P.nrmse(nominal_sim, c, 2));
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
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : recording.channels[static_cast<std::size_t>(c)])
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    const double range = std::isfinite(hi - lo) && hi > lo ? hi - lo : 1.0;
    e.params[0].lower = -0.5 * range;
    e.params[0].upper = 0.5 * range;
  }
  if (mode != ReplayMode::OpenLoop)  // a pure delay of the recorded torque is meaningless in closed loop
    candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                    [&](const Effect& e) { return e.kind == EffectKind::TimeDelay && mode == ReplayMode::ClosedLoop; }),
                     candidates.end());
  const Eigen::VectorXd r0 = P.train_residual(nominal_sim);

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
      // what the screening promised (a non-convex fit)
      if (start.size() != np || (screening >= 0.1 && f.best_J > J0 * (1.0 - 0.5 * screening)))
        f.minimise(guess, opt.max_evaluations);
      // Multi-start where a replay is cheap (the exact discretisation applies): a grid of 5 points per
      // parameter (4 per parameter in 2-D) across its search interval (log-spaced for the log-scale ones), 15 replays each.
      if (np <= 2 && P.fast && P.mode != ReplayMode::MultipleShooting &&
          detail::LinearReplay::make(replay_scenario(f.model(guess), *P.rec, P.mode), *P.rec)) {
        const int per = np == 1 ? 5 : 4;
        const int total = np == 1 ? per : per * per;
        for (int g = 0; g < total; ++g) {
          std::vector<double> x0(np);
          int rem = g;
          for (std::size_t i = 0; i < np; ++i) {
            const double lo = to_search(*f.params[i], f.params[i]->lower), hi = to_search(*f.params[i], f.params[i]->upper);
            x0[i] = lo + (hi - lo) * (0.5 + static_cast<double>(rem % per)) / per;
            rem /= per;
          }
          f.minimise(x0, 15);
        }
        f.minimise(f.best_x, opt.max_evaluations);  // polish the best
      }
      // gravity's sign is not known a priori
      for (const Effect& e : effects)
        if (e.kind == EffectKind::Gravity && effects.size() == 1 && f.best_J > 0.5 * J0) {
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
    for (std::size_t ch = 0; ch < P.channels.size(); ++ch) c.channel_nrmse_after.push_back(P.nrmse(sim, ch, 2));
    c.delta_bic = bic_delta(f.best_J, J0, P.n_train, np);
    c.uncertainty = uncertainty(f, f.best_J, P.n_train);
    c.evaluations = f.evaluations;
    return c;
  };

  std::vector<CandidateFit> fits(candidates.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  auto worker = [&]() {
    for (std::size_t i = next++; i < candidates.size(); i = next++) {
      try {
        const Screening sc = screen(P, candidates[i], r0);
        // cheap candidates (exact discretisation) are always fitted: a sensitivity at the null can vanish
        // (a gear spring at its rigid bound) while the effect is large
        Scenario probe = nominal;
        std::vector<double> typical;
        for (const EffectParameter& p : candidates[i].params) typical.push_back(p.guess);
        candidates[i].apply(probe, typical);
        const bool cheap = P.fast && mode != ReplayMode::MultipleShooting &&
                           detail::LinearReplay::make(replay_scenario(probe, recording, mode), recording) != nullptr;
        if (sc.explained >= opt.min_screening || candidates[i].params.empty() || cheap) {
          fits[i] = fit({candidates[i]}, sc.x_start, sc.explained);
        } else {  // its sensitivity explains next to nothing: not worth a fit
          CandidateFit& c = fits[i];
          c.effects = {candidates[i]};
          c.screening = sc.explained;
          c.values = {std::vector<double>(candidates[i].params.size())};
          for (std::size_t k = 0; k < candidates[i].params.size(); ++k)
            c.values[0][k] = from_search(candidates[i].params[k], sc.x_start[k]);
          c.uncertainty = {std::vector<double>(candidates[i].params.size(), kNaN)};
          c.nrmse_before = c.nrmse_after = train0;
          c.heldout_before = c.heldout_after = held0;
          c.channel_nrmse_after = D.channel_nrmse_before;
          c.evaluations = 1 + static_cast<int>(candidates[i].params.size());
        }
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (opt.progress)
          opt.progress("fitted " + candidates[i].name() + (candidates[i].sensor.empty() ? "" : "(" + candidates[i].sensor + ")") +
                       ": held-out NRMSE " + detail::num(fits[i].heldout_before) + " -> " + detail::num(fits[i].heldout_after) +
                       " (" + std::to_string(fits[i].evaluations) + " replays)");
      } catch (...) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  const int nt = std::max(1, opt.threads);
  {
    std::vector<std::thread> pool;
    for (int i = 1; i < nt; ++i) pool.emplace_back(worker);
    worker();
    for (std::thread& th : pool) th.join();
  }
  if (failure) std::rethrow_exception(failure);

  auto passes = [&](const CandidateFit& c, double held_ref) {
    return c.heldout_after <= (1.0 - opt.min_heldout_gain) * held_ref && c.delta_bic < -opt.bic_threshold;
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
      CandidateFit pair = fit({best.effects[0], fits[i].effects[0]}, start, 0.0);
      // Against the single effect: held-out gain and ΔBIC relative to it.
      const double dbic = pair.delta_bic - best.delta_bic;
      pair.significant = pair.heldout_after <= (1.0 - opt.min_heldout_gain) * best.heldout_after && dbic < -opt.bic_threshold;
      if (opt.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        opt.progress("fitted " + pair.name() + ": held-out NRMSE " + detail::num(pair.heldout_after));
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
