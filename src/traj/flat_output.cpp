#include "flexlink/traj/flat_output.hpp"

#include <cmath>
#include <complex>
#include <sstream>

#include "flexlink/error.hpp"

namespace flexlink {
namespace {

// Coefficients (ascending powers of s) of Π_j (1 + 2ζ_j s/ω_j + s²/ω_j²) over j ≠ skip.
std::vector<double> damped_product(const FlatOutputModel& m, int skip = -1) {
  std::vector<double> p{1.0};
  for (int j = 0; j < static_cast<int>(m.omega.size()); ++j) {
    if (j == skip) continue;
    const double w = m.omega[j], z = m.zeta.empty() ? 0.0 : m.zeta[j];
    const double f[3] = {1.0, 2.0 * z / w, 1.0 / (w * w)};
    std::vector<double> next(p.size() + 2, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int k = 0; k < 3; ++k) next[i + k] += p[i] * f[k];
    p = std::move(next);
  }
  return p;
}

std::complex<double> polyval(const std::vector<double>& p, std::complex<double> s) {
  std::complex<double> v = 0.0;
  for (std::size_t k = p.size(); k-- > 0;) v = v * s + p[k];
  return v;
}

void check_model(const FlatOutputModel& m) {
  if (!(m.J > 0.0)) throw InputError("flat output: total inertia J must be > 0");
  if (m.omega.empty() || m.omega.size() != m.hub_slope.size())
    throw InputError("flat output: needs at least one mode with its φ'(0)");
  for (std::size_t i = 0; i < m.omega.size(); ++i) {
    if (!(m.omega[i] > 0.0)) throw InputError("flat output: ω_" + std::to_string(i + 1) + " must be > 0");
    if (m.hub_slope[i] == 0.0) throw InputError("flat output: φ'_" + std::to_string(i + 1) + "(0) = 0 (mode not controllable)");
    for (std::size_t j = 0; j < i; ++j)
      if (std::abs(m.omega[i] - m.omega[j]) <= 1e-12 * m.omega[i])
        throw InputError("flat output: ω_i must be distinct (8)");
  }
  if (!m.zeta.empty() && m.zeta.size() != m.omega.size())
    throw InputError("flat output: " + std::to_string(m.zeta.size()) + " damping ratios for " +
                     std::to_string(m.omega.size()) + " modes");
  for (std::size_t i = 0; i < m.zeta.size(); ++i)
    if (!(m.zeta[i] >= 0.0 && m.zeta[i] < 1.0))
      throw InputError("flat output: damping ratio ζ_" + std::to_string(i + 1) + " must be in [0, 1)");
  if (!(m.viscous >= 0.0) || !std::isfinite(m.viscous)) throw InputError("flat output: viscous friction b must be ≥ 0");
}

void require_undamped(const FlatOutputModel& m, const char* what) {
  if (m.damped()) throw Error(std::string(what) + " is the undamped form; use flat_output_definition() for ζ ≠ 0");
}

Bernstein scaled(const Bernstein& b, double k) {
  std::vector<double> c = b.coefficients();
  for (double& x : c) x *= k;
  return Bernstein(std::move(c));
}

}  // namespace

bool FlatOutputModel::damped() const {
  for (double z : zeta)
    if (z != 0.0) return true;
  return false;
}

FlatOutputModel flat_output_model(const BeamModes& modes, std::vector<double> zeta, double viscous) {
  const BeamParameters& p = modes.parameters();
  if (p.base != BeamBase::Hub || p.tip != BeamTip::Loaded)
    throw InputError("flat output: needs unconstrained modes (hub inertia, loaded tip), seed 003 (5)-(6)");
  FlatOutputModel m;
  const double l = p.length;
  m.J = p.hub_inertia + p.tip_inertia + p.tip_mass * l * l + 2.0 * p.tip_first_moment * l +
        p.linear_density * l * l * l / 3.0;
  for (int i = 0; i < modes.size(); ++i) {
    m.omega.push_back(modes.omega(i));
    m.hub_slope.push_back(modes.hub_slope(i));
  }
  m.zeta = std::move(zeta);
  m.viscous = viscous;
  check_model(m);
  return m;
}

std::vector<double> flat_output_coefficients(const FlatOutputModel& m) {
  check_model(m);
  require_undamped(m, "flat_output_coefficients (8)");
  const std::size_t n = m.omega.size();
  std::vector<double> c(n);
  for (std::size_t i = 0; i < n; ++i) {
    double prod = 1.0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double wj2 = m.omega[j] * m.omega[j];
      prod *= wj2 / (wj2 - m.omega[i] * m.omega[i]);
    }
    c[i] = -prod / (m.J * m.hub_slope[i]);
  }
  return c;
}

Eigen::MatrixXd flat_output_map(const FlatOutputModel& m) {
  require_undamped(m, "flat_output_map (10)");
  const std::vector<double> c = flat_output_coefficients(m);
  const int n = static_cast<int>(c.size());
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n + 1, n + 1);
  Q(0, 0) = 1.0;
  for (int r = 0; r <= n; ++r)
    for (int i = 0; i < n; ++i) Q(r, i + 1) = (r % 2 ? -1.0 : 1.0) * c[i] * std::pow(m.omega[i], 2 * r);
  return Q;
}

FlatOutputDefinition flat_output_definition(const FlatOutputModel& m) {
  check_model(m);
  const int n = static_cast<int>(m.omega.size());
  const std::vector<double> P = damped_product(m);
  FlatOutputDefinition def;
  def.a = -P[1];
  // R(s) = (1 − (1 + a s) P(s)) / s²: the constant and linear terms cancel by the choice of a
  std::vector<double> R(P.size() - 1, 0.0);
  for (std::size_t k = 2; k <= P.size(); ++k) {
    const double Nk = -(k < P.size() ? P[k] : 0.0) - def.a * P[k - 1];
    R[k - 2] = Nk;
  }
  for (int i = 0; i < n; ++i) {
    const double w = m.omega[i], z = m.zeta.empty() ? 0.0 : m.zeta[i];
    const std::complex<double> si(-z * w, w * std::sqrt(1.0 - z * z));
    const std::complex<double> v =
        polyval(R, si) * (w * w) / (m.J * m.hub_slope[i] * polyval(damped_product(m, i), si));
    def.d.push_back(v.imag() / si.imag());
    def.c.push_back(v.real() - def.d.back() * si.real());
  }
  return def;
}

FlatOutputPlan::FlatOutputPlan(const FlatOutputModel& model, std::vector<Piece> pieces, double y_start)
    : model_(model), pieces_(std::move(pieces)) {
  check_model(model_);
  if (pieces_.empty()) throw Error("flat-output plan without pieces");
  const int n = static_cast<int>(model_.omega.size());
  P_ = damped_product(model_);
  for (int k = 0; k < n; ++k) P_but_.push_back(damped_product(model_, k));
  double y = y_start, yd = 0.0;
  for (const Piece& p : pieces_) {
    std::vector<Bernstein> d{p.acc};
    for (int k = 1; k <= 2 * n + 1; ++k) d.push_back(d.back().derivative());
    dacc_.push_back(std::move(d));
    vel_.push_back(p.acc.integral());
    pos_.push_back(vel_.back().integral());
    y0_.push_back(y);
    yd0_.push_back(yd);
    y += p.h * yd + p.h * p.h * pos_.back()(1.0);
    yd += p.h * vel_.back()(1.0);
  }
}

double FlatOutputPlan::duration() const { return pieces_.back().t0 + pieces_.back().h; }

int FlatOutputPlan::locate(double t, double& s) const {
  t = std::min(std::max(t, 0.0), duration());
  int k = 0;
  while (k + 1 < static_cast<int>(pieces_.size()) && t > pieces_[k].t0 + pieces_[k].h) ++k;
  s = std::min(1.0, std::max(0.0, (t - pieces_[k].t0) / pieces_[k].h));
  return k;
}

double FlatOutputPlan::y(double t, int k) const {
  double s;
  const int p = locate(t, s);
  const double h = pieces_[p].h;
  if (k == 0) return y0_[p] + h * yd0_[p] * s + h * h * pos_[p](s);
  if (k == 1) return yd0_[p] + h * vel_[p](s);
  if (k - 2 >= static_cast<int>(dacc_[p].size())) throw Error("flat output: derivative order too high");
  return std::pow(h, -(k - 2)) * dacc_[p][k - 2](s);
}

double FlatOutputPlan::derivatives(double t, const std::vector<double>& w, int order) const {
  double s;
  const int p = locate(t, s);
  const double h = pieces_[p].h, inv_h = 1.0 / h;
  double sum = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (w[k] == 0.0) continue;  // the odd terms of an undamped model
    const int r = static_cast<int>(k) + order;
    if (r == 0) sum += w[k] * (y0_[p] + h * yd0_[p] * s + h * h * pos_[p](s));
    else if (r == 1) sum += w[k] * (yd0_[p] + h * vel_[p](s));
    else sum += w[k] * std::pow(inv_h, r - 2) * dacc_[p][r - 2](s);
  }
  return sum;
}

double FlatOutputPlan::torque(double t) const {
  const double tau = model_.J * derivatives(t, P_, 2);
  return model_.viscous == 0.0 ? tau : tau + model_.viscous * hub_rate(t);
}

double FlatOutputPlan::delta(double t, int i, bool rate) const {
  const double w2 = model_.omega[i] * model_.omega[i];
  return model_.hub_slope[i] * model_.J / w2 * derivatives(t, P_but_[i], rate ? 3 : 2);
}

double FlatOutputPlan::theta(double t, bool rate) const { return derivatives(t, P_, rate ? 1 : 0); }

double FlatOutputPlan::hub_angle(double t) const {
  double th = theta(t);
  for (std::size_t i = 0; i < model_.omega.size(); ++i) th += model_.hub_slope[i] * delta(t, static_cast<int>(i));
  return th;
}

double FlatOutputPlan::hub_rate(double t) const {
  if (t > duration()) return 0.0;
  double rate = theta(t, true);
  for (std::size_t i = 0; i < model_.omega.size(); ++i)
    rate += model_.hub_slope[i] * delta(t, static_cast<int>(i), true);
  return rate;
}

std::vector<double> FlatOutputPlan::breakpoints() const {
  std::vector<double> b;
  for (const Piece& p : pieces_) b.push_back(p.t0);
  b.push_back(duration());
  return b;
}

double FlatOutputPlan::peak_torque(int samples) const {
  double peak = 0.0;
  for (const Piece& p : pieces_)
    for (int k = 0; k <= samples; ++k) peak = std::max(peak, std::abs(torque(p.t0 + p.h * k / samples)));
  return peak;
}

FlatOutputPlan polynomial_plan(const FlatOutputModel& m, double displacement, double T) {
  check_model(m);
  if (!std::isfinite(displacement) || displacement == 0.0) throw InputError("trajectory.displacement: must be non-zero");
  if (!(T > 0.0) || !std::isfinite(T)) throw InputError("trajectory.duration: must be > 0");
  const int ne = static_cast<int>(m.omega.size());
  const Bernstein S = Bernstein::smoothstep(2 * ne + 2);  // degree 4 n_e + 5
  FlatOutputPlan::Piece p;
  p.t0 = 0.0;
  p.h = T;
  p.acc = scaled(S.derivative().derivative(), displacement / (T * T));
  return FlatOutputPlan(m, {p});
}

namespace {

void check_fractions(const SmoothBangBangFractions& f) {
  if (!(f.start > 0.0) || !(f.mid > 0.0) || !(f.start + 0.5 * f.mid < 0.5)) {
    std::ostringstream o;
    o << "trajectory fractions: need T_S > 0, T_M > 0 and T_S + T_M/2 < 0.5, got T_S = " << f.start << ", T_M = " << f.mid;
    throw InputError(o.str());
  }
}

// The five phases A-E of seed 003 sect. 4 for acceleration level a = τ/J and duration T.
FlatOutputPlan five_phases(const FlatOutputModel& m, double a, double T, const SmoothBangBangFractions& f) {
  const int ne = static_cast<int>(m.omega.size());
  const Bernstein S = Bernstein::smoothstep(2 * ne + 1);  // ÿ: degree 4 n_e + 3, so y: 4 n_e + 5
  const double tAB = f.start * T, tBC = 0.5 * T * (1.0 - f.mid), tCD = 0.5 * T * (1.0 + f.mid), tDE = T - tAB;
  std::vector<FlatOutputPlan::Piece> p(5);
  p[0] = {0.0, tAB, S.affine(0.0, a)};
  p[1] = {tAB, tBC - tAB, Bernstein({a})};
  p[2] = {tBC, tCD - tBC, S.affine(a, -a)};
  p[3] = {tCD, tDE - tCD, Bernstein({-a})};
  p[4] = {tDE, T - tDE, S.affine(-a, 0.0)};
  return FlatOutputPlan(m, std::move(p));
}

}  // namespace

FlatOutputPlan smooth_bang_bang_for_duration(const FlatOutputModel& m, double displacement, double T,
                                             const SmoothBangBangFractions& f) {
  check_model(m);
  check_fractions(f);
  if (!std::isfinite(displacement) || displacement == 0.0) throw InputError("trajectory.displacement: must be non-zero");
  if (!(T > 0.0) || !std::isfinite(T)) throw InputError("trajectory.duration: must be > 0");
  // Stage 1 with τ_max = 1, stage 2 with τ_max = Δθ/Δθ* (the output is stretched vertically).
  const double reached = five_phases(m, 1.0 / m.J, T, f).y(T);
  return five_phases(m, displacement / reached / m.J, T, f);
}

FlatOutputPlan smooth_bang_bang_for_torque(const FlatOutputModel& m, double displacement, double tau_max,
                                           const SmoothBangBangFractions& f) {
  check_model(m);
  check_fractions(f);
  if (!std::isfinite(displacement) || displacement == 0.0) throw InputError("trajectory.displacement: must be non-zero");
  if (!(tau_max > 0.0) || !std::isfinite(tau_max)) throw InputError("trajectory.tau_max: must be > 0");
  // Stage 1 with T = 1, stage 2 with T = √(Δθ/Δθ*) (the torque is stretched horizontally): exact when the
  // torque of phases B and D is J a, i.e. without friction (modal damping does not change it).
  const double a = std::copysign(tau_max, displacement) / m.J;
  const double reached = five_phases(m, a, 1.0, f).y(1.0);
  const double T0 = std::sqrt(displacement / reached);
  if (m.viscous == 0.0) return five_phases(m, a, T0, f);
  // b θ̇_h adds to the level: the shortest T whose peak |τ| is τ_max, by bisection from the frictionless T0.
  auto excess = [&](double T) { return smooth_bang_bang_for_duration(m, displacement, T, f).peak_torque() - tau_max; };
  double lo = T0, hi = T0;
  for (int k = 0; excess(hi) > 0.0; ++k) {
    if (k == 60) throw InputError("trajectory.tau_max: not reachable against the viscous friction");
    lo = hi;
    hi *= 1.5;
  }
  while (hi - lo > 1e-13 * hi) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) > 0.0 ? lo : hi) = mid;
  }
  return smooth_bang_bang_for_duration(m, displacement, hi, f);
}

double bang_bang_level(const FlatOutputPlan& plan) {
  if (plan.pieces().size() != 5) throw Error("bang_bang_level: not a smooth bang-bang plan");
  const auto& b = plan.pieces()[1];
  return std::abs(plan.torque(b.t0 + 0.5 * b.h));
}

}  // namespace flexlink
