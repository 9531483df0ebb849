// Input shaping (Singer-Seering 1990) of rigid torque commands for a one-link arm.
#include "flexlink/traj/input_shaping.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "flexlink/error.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {

using cd = std::complex<double>;

void check_mode(const DampedMode& m) {
  if (!(m.omega > 0.0) || !std::isfinite(m.omega))
    throw InputError("input shaping: mode frequency ω must be > 0, got " + format_number(m.omega));
  if (!(m.zeta >= 0.0) || !(m.zeta < 1.0))
    throw InputError("input shaping: damping ratio ζ must be in [0, 1), got " + format_number(m.zeta));
}

// C and S of the percentage vibration for impulses (A, t) at frequency ω with the design ζ.
void cs(const std::vector<Impulse>& imp, double omega, double zeta, double& C, double& S) {
  const double wd = omega * std::sqrt(1.0 - zeta * zeta);
  C = S = 0.0;
  for (const Impulse& i : imp) {
    const double e = i.amplitude * std::exp(zeta * omega * i.time);
    C += e * std::cos(wd * i.time);
    S += e * std::sin(wd * i.time);
  }
}

// The damped EI conditions for ω = 1 and unknowns x = (A1, A3, t2, ω_lo, ω_hi), t3 = T_d:
// V(1) = V_tol, C = S = 0 at ω_lo and at ω_hi (the hump between the two zeros).
Eigen::Matrix<double, 5, 1> ei_conditions(const Eigen::Matrix<double, 5, 1>& x, double zeta, double V) {
  const double Td = 2.0 * M_PI / std::sqrt(1.0 - zeta * zeta);
  const std::vector<Impulse> imp{{0.0, x(0)}, {x(2), 1.0 - x(0) - x(1)}, {Td, x(1)}};
  Eigen::Matrix<double, 5, 1> f;
  double C, S;
  cs(imp, 1.0, zeta, C, S);
  f(0) = std::exp(-zeta * Td) * std::hypot(C, S) - V;
  cs(imp, x(3), zeta, C, S);
  f(1) = C, f(2) = S;
  cs(imp, x(4), zeta, C, S);
  f(3) = C, f(4) = S;
  return f;
}

}  // namespace

std::string to_string(ShaperKind k) {
  switch (k) {
    case ShaperKind::ZV: return "zv";
    case ShaperKind::ZVD: return "zvd";
    case ShaperKind::EI: return "ei";
  }
  return "?";
}

std::string to_string(RigidCommandKind k) { return k == RigidCommandKind::BangBang ? "bang_bang" : "trapezoid"; }

InputShaper::InputShaper() : impulses_{{0.0, 1.0}} {}

InputShaper::InputShaper(std::vector<Impulse> imp) {
  if (imp.empty()) throw InputError("input shaper: needs at least one impulse");
  std::sort(imp.begin(), imp.end(), [](const Impulse& a, const Impulse& b) { return a.time < b.time; });
  const double span = std::max(imp.back().time - imp.front().time, 1e-300);
  double sum = 0.0;
  for (const Impulse& i : imp) {
    if (!std::isfinite(i.time) || !std::isfinite(i.amplitude)) throw InputError("input shaper: impulse not finite");
    // convolution puts impulses of several modes at the same time up to round-off: one impulse there
    if (!impulses_.empty() && i.time - impulses_.back().time <= 1e-12 * span)
      impulses_.back().amplitude += i.amplitude;
    else
      impulses_.push_back(i);
    sum += i.amplitude;
  }
  if (std::abs(impulses_.front().time) > 1e-12 * span) throw InputError("input shaper: the first impulse must be at t = 0");
  impulses_.front().time = 0.0;
  if (std::abs(sum - 1.0) > 1e-12) throw InputError("input shaper: amplitudes must sum to 1, got " + format_number(sum));
}

double InputShaper::residual(const DampedMode& m) const {
  check_mode(m);
  double C, S;
  cs(impulses_, m.omega, m.zeta, C, S);
  return std::exp(-m.zeta * m.omega * duration()) * std::hypot(C, S);
}

InputShaper zv_shaper(const DampedMode& m) {
  check_mode(m);
  const double r = std::sqrt(1.0 - m.zeta * m.zeta), K = std::exp(-m.zeta * M_PI / r), half = M_PI / (m.omega * r);
  return InputShaper({{0.0, 1.0 / (1.0 + K)}, {half, K / (1.0 + K)}});
}

InputShaper zvd_shaper(const DampedMode& m) {
  check_mode(m);
  const double r = std::sqrt(1.0 - m.zeta * m.zeta), K = std::exp(-m.zeta * M_PI / r), half = M_PI / (m.omega * r);
  const double d = (1.0 + K) * (1.0 + K);
  return InputShaper({{0.0, 1.0 / d}, {half, 2.0 * K / d}, {2.0 * half, K * K / d}});
}

InputShaper ei_shaper(const DampedMode& m, double V) {
  check_mode(m);
  if (!(V > 0.0) || !(V < 1.0)) throw InputError("trajectory.tolerance: the EI vibration tolerance must be in (0, 1), got " + format_number(V));
  // Undamped closed form (ω = 1): V(ω) = |A_2 + 2 A_1 cos(ωT/2)| vanishes where cos(ωπ) = −(1 − V)/(1 + V).
  const double a = std::acos((1.0 - V) / (1.0 + V)) / M_PI;
  Eigen::Matrix<double, 5, 1> x;
  x << 0.25 * (1.0 + V), 0.25 * (1.0 + V), M_PI, 1.0 - a, 1.0 + a;
  if (m.zeta > 0.0) {
    // continuation in ζ (steps of 0.001: coarser steps lose the branch beyond ζV ≈ 0.05) with Newton
    // (central-difference Jacobian) from the previous step's solution
    const int steps = std::max(1, static_cast<int>(std::ceil(m.zeta / 0.001)));
    for (int k = 1; k <= steps; ++k) {
      const double z = m.zeta * k / steps;
      const double td_old = 2.0 * M_PI / std::sqrt(1.0 - std::pow(m.zeta * (k - 1) / steps, 2));
      x(2) *= (2.0 * M_PI / std::sqrt(1.0 - z * z)) / td_old;  // keep t_2/T_d
      bool converged = false;
      for (int it = 0; it < 60 && !converged; ++it) {
        const Eigen::Matrix<double, 5, 1> f = ei_conditions(x, z, V);
        Eigen::Matrix<double, 5, 5> Jac;
        for (int j = 0; j < 5; ++j) {
          const double h = 1e-6 * std::max(1.0, std::abs(x(j)));
          Eigen::Matrix<double, 5, 1> xp = x, xm = x;
          xp(j) += h, xm(j) -= h;
          Jac.col(j) = (ei_conditions(xp, z, V) - ei_conditions(xm, z, V)) / (2.0 * h);
        }
        const Eigen::Matrix<double, 5, 1> dx = Jac.fullPivLu().solve(-f);
        x += dx;
        converged = dx.cwiseAbs().maxCoeff() < 1e-14 * (1.0 + x.cwiseAbs().maxCoeff());
      }
      // a stalled Newton (dx small, conditions not met) means the two-zero EI does not exist here
      if (!converged || !x.allFinite() || !(x(3) < 1.0 && x(4) > 1.0) ||
          ei_conditions(x, z, V).cwiseAbs().maxCoeff() > 1e-11)
        throw InputError("trajectory.tolerance: no three-impulse EI shaper for ζ = " + format_number(m.zeta) + " and V = " + format_number(V) +
                         " (the EI conditions fail at ζ = " + format_number(z) + "; checked for ζ ≤ 0.3, V ≤ 0.15): use a smaller "
                         "tolerance or zvd");
    }
  }
  const double Td = 2.0 * M_PI / std::sqrt(1.0 - m.zeta * m.zeta);
  const double A1 = x(0), A3 = x(1), A2 = 1.0 - A1 - A3;
  if (!(A1 > 0.0 && A2 > 0.0 && A3 > 0.0 && x(2) > 0.0 && x(2) < Td))
    throw InputError("trajectory.tolerance: no positive three-impulse EI shaper for ζ = " + format_number(m.zeta) + " and V = " +
                     format_number(V) + ": use a smaller tolerance or zvd");
  return InputShaper({{0.0, A1}, {x(2) / m.omega, A2}, {Td / m.omega, A3}});
}

InputShaper make_shaper(ShaperKind kind, const DampedMode& m, double V) {
  switch (kind) {
    case ShaperKind::ZV: return zv_shaper(m);
    case ShaperKind::ZVD: return zvd_shaper(m);
    case ShaperKind::EI: return ei_shaper(m, V);
  }
  throw InputError("trajectory.shaper: unknown shaper");
}

InputShaper convolve(const InputShaper& a, const InputShaper& b) {
  std::vector<Impulse> out;
  for (const Impulse& i : a.impulses())
    for (const Impulse& j : b.impulses()) out.push_back({i.time + j.time, i.amplitude * j.amplitude});
  // renormalise the round-off of the products so that the sum check holds exactly
  double sum = 0.0;
  for (const Impulse& i : out) sum += i.amplitude;
  for (Impulse& i : out) i.amplitude /= sum;
  return InputShaper(std::move(out));
}

InputShaper multi_mode_shaper(ShaperKind kind, const std::vector<DampedMode>& modes, double V) {
  if (modes.empty()) throw InputError("trajectory.modes: input shaping needs at least one mode");
  InputShaper s;
  for (const DampedMode& m : modes) s = convolve(s, make_shaper(kind, m, V));
  return s;
}

// ---- rigid command ---------------------------------------------------------------------------------

RigidCommand::RigidCommand(RigidCommandKind kind, double J, double disp, double T, double ramp)
    : kind_(kind), J_(J), displacement_(disp), T_(T) {
  if (!(J > 0.0) || !std::isfinite(J)) throw InputError("input shaping: total inertia J must be > 0, got " + format_number(J));
  if (disp == 0.0 || !std::isfinite(disp)) throw InputError("trajectory.displacement: must be non-zero and finite");
  if (!(T > 0.0) || !std::isfinite(T)) throw InputError("trajectory.duration: must be > 0, got " + format_number(T));
  const double h = 0.5 * T;
  if (kind == RigidCommandKind::BangBang) {
    level_ = disp * J / (h * h);  // Δθ = (T/2)·τ_0 (T/2)/J
    segments_ = {{0.0, h, level_, level_}, {h, T, -level_, -level_}};
  } else {
    // two ramps per half: they must fit, ramp ≤ 1/2 (1/2 is a triangle)
    if (!(ramp > 0.0) || !(ramp <= 0.5)) throw InputError("input shaping: trapezoid ramp fraction must be in (0, 0.5], got " + format_number(ramp));
    level_ = disp * J / (h * h * (1.0 - ramp));  // area of the half trapezoid τ_0 h (1 − ramp)
    const double r = ramp * h;
    const std::vector<TorqueSegment> all{{0.0, r, 0.0, level_},         {r, h - r, level_, level_},
                                         {h - r, h, level_, 0.0},       {h, h + r, 0.0, -level_},
                                         {h + r, T - r, -level_, -level_}, {T - r, T, -level_, 0.0}};
    for (const TorqueSegment& s : all)
      if (s.t1 > s.t0) segments_.push_back(s);  // the flat top vanishes for ramp = 1/2
  }
}

double RigidCommand::torque(double t) const {
  if (!(t >= 0.0) || t >= T_) return 0.0;
  for (const TorqueSegment& s : segments_)
    if (t < s.t1) return s.tau0 + (s.tau1 - s.tau0) * (t - s.t0) / (s.t1 - s.t0);
  return 0.0;
}

// ---- shaped plan -----------------------------------------------------------------------------------

InputShapedPlan::InputShapedPlan(RigidCommand command, InputShaper shaper)
    : command_(std::move(command)), shaper_(std::move(shaper)) {
  std::vector<double> b;
  for (const Impulse& i : shaper_.impulses()) {
    for (const TorqueSegment& s : command_.segments()) b.push_back(i.time + s.t0);
    b.push_back(i.time + command_.duration());
  }
  std::sort(b.begin(), b.end());
  const double tol = 1e-12 * duration();
  std::vector<double> u;
  for (double t : b)
    if (u.empty() || t - u.back() > tol) u.push_back(t);
  // τ_s is linear between consecutive breakpoints: value and slope from the midpoint, each impulse's piece
  for (std::size_t k = 0; k + 1 < u.size(); ++k) {
    const double a = u[k], c = u[k + 1], mid = 0.5 * (a + c);
    double value = 0.0, slope = 0.0;
    for (const Impulse& i : shaper_.impulses()) {
      const double tl = mid - i.time;
      if (tl < 0.0 || tl >= command_.duration()) continue;
      for (const TorqueSegment& s : command_.segments()) {
        if (tl < s.t1) {
          const double sl = (s.tau1 - s.tau0) / (s.t1 - s.t0);
          value += i.amplitude * (s.tau0 + sl * (tl - s.t0));
          slope += i.amplitude * sl;
          break;
        }
      }
    }
    segments_.push_back({a, c, value - slope * (mid - a), value + slope * (c - mid)});
  }
  // rigid response J θ̈ = τ_s, exactly per linear piece
  double th = 0.0, rate = 0.0;
  const double J = command_.inertia();
  for (const TorqueSegment& s : segments_) {
    theta0_.push_back(th);
    rate0_.push_back(rate);
    const double h = s.t1 - s.t0, beta = (s.tau1 - s.tau0) / h;
    th += rate * h + (s.tau0 * h * h / 2.0 + beta * h * h * h / 6.0) / J;
    rate += (s.tau0 * h + beta * h * h / 2.0) / J;
  }
  theta0_.push_back(th);
  rate0_.push_back(rate);
}

double InputShapedPlan::duration() const { return command_.duration() + shaper_.duration(); }

double InputShapedPlan::torque(double t) const {
  double tau = 0.0;
  for (const Impulse& i : shaper_.impulses()) tau += i.amplitude * command_.torque(t - i.time);
  return tau;
}

std::vector<double> InputShapedPlan::breakpoints() const {
  std::vector<double> b;
  for (const TorqueSegment& s : segments_) b.push_back(s.t0);
  b.push_back(segments_.back().t1);
  return b;
}

int InputShapedPlan::locate(double t) const {
  // last segment whose start is ≤ t (segments are few: a few hundred at most)
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                                   [](double x, const TorqueSegment& s) { return x < s.t0; });
  return static_cast<int>(it - segments_.begin()) - 1;
}

double InputShapedPlan::hub_angle(double t) const {
  if (t <= 0.0) return 0.0;
  if (t >= segments_.back().t1) return theta0_.back();
  const int k = locate(t);
  const TorqueSegment& s = segments_[k];
  const double u = t - s.t0, beta = (s.tau1 - s.tau0) / (s.t1 - s.t0);
  return theta0_[k] + rate0_[k] * u + (s.tau0 * u * u / 2.0 + beta * u * u * u / 6.0) / command_.inertia();
}

double InputShapedPlan::hub_rate(double t) const {
  if (t <= 0.0 || t >= segments_.back().t1) return 0.0;
  const int k = locate(t);
  const TorqueSegment& s = segments_[k];
  const double u = t - s.t0, beta = (s.tau1 - s.tau0) / (s.t1 - s.t0);
  return rate0_[k] + (s.tau0 * u + beta * u * u / 2.0) / command_.inertia();
}

double InputShapedPlan::peak_torque() const {
  double p = 0.0;
  for (const TorqueSegment& s : segments_) p = std::max({p, std::abs(s.tau0), std::abs(s.tau1)});
  return p;
}

// ---- modal model and exact residuals ----------------------------------------------------------------

ModalModel modal_model(const OneLinkPlant& plant) {
  const LinearLinkModel& lm = plant.linear_model();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(lm.K, lm.M);
  if (es.info() != Eigen::Success) throw Error("input shaping: eigenproblem K φ = ω² M φ failed");
  ModalModel mm;
  mm.inertia = lm.M(0, 0);
  const double scale = es.eigenvalues().cwiseAbs().maxCoeff();
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    const double w2 = es.eigenvalues()(i);
    if (w2 <= 1e-10 * scale) continue;  // the rigid mode
    const Eigen::VectorXd phi = es.eigenvectors().col(i);  // φᵀMφ = 1
    const double w = std::sqrt(w2);
    mm.modes.push_back({w, phi.dot(lm.D * phi) / (2.0 * w)});
    mm.gain.push_back(phi.dot(lm.B));
  }
  return mm;
}

std::pair<double, double> modal_response(const std::vector<TorqueSegment>& torque, const DampedMode& m,
                                         double gain, double t) {
  check_mode(m);
  // η = (g/ω_d) Im(e^{λt} ∫ e^{−λs} τ(s) ds), η̇ = (g/ω_d) Im(λ e^{λt} ∫ …), λ = −ζω + iω_d
  const double wd = m.omega * std::sqrt(1.0 - m.zeta * m.zeta);
  const cd lam(-m.zeta * m.omega, wd);
  cd acc = 0.0;  // e^{λt} ∫_0^t e^{−λs} τ ds, accumulated piece by piece without overflow
  for (const TorqueSegment& s : torque) {
    const double b = std::min(s.t1, t);
    if (b <= s.t0) continue;
    const double h = b - s.t0, beta = (s.tau1 - s.tau0) / (s.t1 - s.t0);
    const cd E = std::exp(-lam * h);
    const cd i0 = (1.0 - E) / lam, i1 = (1.0 - E * (1.0 + lam * h)) / (lam * lam);  // ∫_0^h e^{−λu}, ∫ u e^{−λu}
    acc += std::exp(lam * (t - s.t0)) * (s.tau0 * i0 + beta * i1);
  }
  return {gain / wd * acc.imag(), gain / wd * (lam * acc).imag()};
}

double residual_amplitude(const std::vector<TorqueSegment>& torque, const DampedMode& m, double gain) {
  if (torque.empty()) return 0.0;
  const auto [eta, rate] = modal_response(torque, m, gain, torque.back().t1);
  const double wd = m.omega * std::sqrt(1.0 - m.zeta * m.zeta);
  return std::hypot(eta, (rate + m.zeta * m.omega * eta) / wd);
}

}  // namespace flexlink
