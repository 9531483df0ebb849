#include "ident/detail/replay_problem.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace flexlink::detail {

void replay_integrator(Scenario& s) {
  const JointSpec& j = s.arm.joints.at(0);
  // (the fitted Coulomb law's slope F_c/v_c, v_c = 0.01 rad/s, is far from stiff for these arms)
  const bool stiff = j.actuator.joint_stiffness > 0.0;
  s.simulate.integrator = stiff ? Integrator::CvodeBdf : Integrator::CvodeAdams;
  s.simulate.rtol = 1e-5;  // integration error stays two orders below realistic sensor noise
  s.simulate.atol = 1e-9;
  s.simulate.max_step = 0.0;
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / static_cast<double>(n) : 0.0;
}

void ReplayProblem::fill_into(const SimulationResult& r, std::size_t first, std::size_t last, Channels& out) const {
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

Channels ReplayProblem::run(const Scenario& model) {
  ++replays;
  Channels out(channels.size(), std::vector<double>(samples(), kNaN));
  auto fill = [&](const SimulationResult& r, std::size_t first, std::size_t last) { fill_into(r, first, last, out); };
  if (fast) {
    const Scenario replayed = replay_scenario(model, *rec, mode == ReplayMode::ClosedLoop ? mode : ReplayMode::OpenLoop);
    if (const auto lin = LinearReplay::make(replayed, *rec)) {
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
      const StartCorrector& corr = correctors[g];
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

void ReplayProblem::set_nominal_starts(const Scenario& nominal) {
  nominal_starts.clear();
  correctors.clear();
  Scenario linear = nominal;
  linear.arm.geometric_stiffening = false;
  linear.arm.inertia_approximation = InertiaApproximation::Exact;
  for (JointSpec& j : linear.arm.joints) {
    j.friction.coulomb = j.friction.stiction = 0.0;
    j.actuator.dead_zone = j.actuator.backlash = 0.0;
    j.actuator.dead_zone_negative = -1.0;
  }
  const auto lin = LinearReplay::make(replay_scenario(linear, *rec, ReplayMode::OpenLoop), *rec);
  if (!lin) return;
  correctors.resize(segments.size());
  for (std::size_t g = 0; g < segments.size(); ++g) {
    const auto [first, last] = segments[g];
    nominal_starts.push_back(
        lin->estimate_start(first, last, measured, state_weights(), state_window(first, last), &correctors[g]));
  }
}

std::vector<char> ReplayProblem::state_window(std::size_t first, std::size_t last) const {
  std::vector<char> use(samples(), 0);
  const std::size_t want = std::max<std::size_t>((last - first) / 4, 20);
  for (std::size_t k = first, got = 0; k < last && got < want; ++k)
    if (!heldout[k]) use[k] = 1, ++got;
  return use;
}

InitialSpec ReplayProblem::initial_from_state(const Eigen::VectorXd& x, int modes) {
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

void ReplayProblem::segment_start(Scenario& s, std::size_t first) const {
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
      if (!std::isfinite(y) || sen.gain == 0.0) continue;
      const double tk = rec->t[k] - rec->t[first], th = (y - sen.bias) / sen.gain;
      st += tk, sy += th, stt += tk * tk, sty += tk * th, ++cnt;
    }
    if (cnt < 2) continue;
    const double slope = (cnt * sty - st * sy) / (cnt * stt - st * st);
    s.initial.theta[static_cast<std::size_t>(sen.joint - 1)] = (sy - slope * st) / cnt;
    s.initial.theta_dot[static_cast<std::size_t>(sen.joint - 1)] = slope;
  }
}

double ReplayProblem::sse(const Channels& sim, std::size_t c, int set) const {
  double s = 0.0;
  for (std::size_t k = 0; k < samples(); ++k) {
    if (!in_set(k, set)) continue;
    if (!std::isfinite(measured[c][k])) continue;  // a missing sample
    const double r = measured[c][k] - sim[c][k];
    // a model that predicts no finite number where the sensor read one explains nothing (never "no residual")
    if (!std::isfinite(r)) return std::numeric_limits<double>::infinity();
    s += r * r;
  }
  return s;
}

Eigen::VectorXd ReplayProblem::train_residual(const Channels& sim) const {
  std::vector<double> r;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const double w = 1.0 / std::sqrt(variance(c, 0));
    for (std::size_t k = 0; k < samples(); ++k) {
      if (!in_set(k, 0)) continue;
      // a missing sample counts 0; a non-finite prediction of a measured one stays non-finite (its fit's cost is
      // then rejected), never 0
      r.push_back(std::isfinite(measured[c][k]) ? w * (measured[c][k] - sim[c][k]) : 0.0);
    }
  }
  return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
}

}  // namespace flexlink::detail
